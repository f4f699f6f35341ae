"""A semantic grid from a simulated sequence: sylva.simulate, the odometry's poses, the re-deskewed
scans with the simulator's classes, and the grid's layers (merged map to grid_merged.png where
matplotlib is installed).

    PYTHONPATH=build/python /usr/bin/python3 python/examples/grid_simulated.py [FRAMES]
"""

import sys
import tempfile

import numpy as np

import sylva

frames = int(sys.argv[1]) if len(sys.argv) > 1 else 30
with tempfile.TemporaryDirectory() as tmp:
    print(sylva.simulate(tmp + "/trail", preset="ugv-trail", frames=frames, seed=7))
    src = sylva.open(tmp + "/trail")
    cfg = sylva.Config()
    cfg.grid.min_range = max(cfg.grid.min_range, src.info["lidar_min_range"])
    odo = sylva.Odometry(cfg, source=src)
    grid = sylva.SemanticGrid(cfg, robot_height=src.info["robot_height"])
    for frame in src:
        reg = odo.register(frame)
        world, origin, index = sylva.deskew(frame, reg, min_range=src.info["lidar_min_range"])
        grid.integrate(world, origin, labels=frame.fields["label"][index])
        grid.update(reg.pose[:3, 3])
    layers = grid.layers()
    known = np.isfinite(layers["ground"])
    print(f"{grid.size} x {grid.size} cells of {grid.resolution} m; {known.mean():.0%} with ground; "
          f"{int(np.nansum(layers['obstacle']))} obstacle cells")
    print("layers:", ", ".join(sorted(layers)))

try:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
except ImportError:
    print("matplotlib is not installed: no plot")
else:
    extent = np.r_[grid.origin[0], grid.origin[0] + grid.size, grid.origin[1], grid.origin[1] + grid.size] * grid.resolution
    fig, axes = plt.subplots(1, 2, figsize=(11, 5))
    for ax, name in zip(axes, ["merged", "obstacle"]):
        im = ax.imshow(layers[name], origin="lower", extent=extent)
        ax.set_title(name)
        fig.colorbar(im, ax=ax, shrink=0.8)
    fig.savefig("grid_merged.png", dpi=110)
    print("wrote grid_merged.png")
