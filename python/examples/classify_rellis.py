"""Traversability scores of the RELLIS-3D scan (../shared/data/rellis3d/000104.bin) with the shipped
model, plotted top-down with matplotlib where it is installed (rellis_scores.png).

    PYTHONPATH=build/python /usr/bin/python3 python/examples/classify_rellis.py
"""

import pathlib

import numpy as np

import sylva

REPO = pathlib.Path(__file__).resolve().parents[2]
scan = REPO.parent / "shared" / "data" / "rellis3d" / "000104.bin"

points, fields = sylva.read(scan, dtype=np.float64)
points = points[np.linalg.norm(points, axis=1) > 0.1]  # the OS1's no-return points sit at the origin
clf = sylva.Classifier.load(str(REPO / "models" / "traversability.pt"))
scores, labels = clf.classify(points)
ok = np.isfinite(scores)
names = {0: "ground", 1: "shrub", 2: "stem", 3: "canopy"}
print(f"{len(points)} points, {ok.sum()} scored; mean score {np.nanmean(scores):.2f}")
for k, name in names.items():
    print(f"  {name:7s} {np.count_nonzero(labels == k):6d} points")

try:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
except ImportError:
    print("matplotlib is not installed (apt-get install python3-matplotlib): no plot")
else:
    fig, ax = plt.subplots(figsize=(7, 7))
    sc = ax.scatter(points[ok, 0], points[ok, 1], c=scores[ok], s=0.3, cmap="RdYlGn", vmin=0, vmax=1)
    ax.set_aspect("equal")
    ax.set_xlim(-25, 25), ax.set_ylim(-25, 25)
    ax.set_xlabel("x (m)"), ax.set_ylabel("y (m)")
    ax.set_title("RELLIS-3D 000104: traversability score")
    fig.colorbar(sc, ax=ax, shrink=0.8)
    fig.savefig("rellis_scores.png", dpi=120)
    print("wrote rellis_scores.png")
