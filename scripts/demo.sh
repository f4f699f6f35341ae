#!/usr/bin/env bash
# make demo: simulates an under-canopy backpack sequence, runs the full system on it (sylva run:
# odometry, traversability network, VDB map, grid), prints where the outputs are and the headline
# figures, then shows what sylva reads from the real recordings in ../shared/data.
set -euo pipefail
SYLVA=${1:-build/sylva}
DATA=${2:-../shared/data}
OUT=demo-out
mkdir -p "$OUT"
FRAMES=${DEMO_FRAMES:-150}
echo "== 1. simulate a forest: backpack with a Hesai XT32, $FRAMES scans ($((FRAMES / 10)) s) =="
"$SYLVA" simulate --preset backpack-forest --frames "$FRAMES" --seed 1 --out "$OUT/backpack-forest"
"$SYLVA" info "$OUT/backpack-forest"
echo
echo "== 2. the full system (D4.4 Fig. 2): sylva run with the shipped traversability network =="
"$SYLVA" --quiet run "$OUT/backpack-forest" --out "$OUT/run"
echo "   outputs: $OUT/run/trajectory.tum $OUT/run/map.vdb $OUT/run/map.ply $OUT/run/traversability.png $OUT/run/report.json $OUT/run/report.html $OUT/run/figures/"
command -v python3 >/dev/null && python3 - "$OUT/run/report.json" <<'PY' || true
import json, sys
r = json.load(open(sys.argv[1]))
t = r["timing_ms"]
print("   headline: %.1f Hz end to end over %d frames; ms/frame mean (p95): " % (r["hz"], r["frames"]) +
      ", ".join("%s %.0f (%.0f)" % (k, t[k]["mean"], t[k]["p95"]) for k in ("odometry", "classification", "mapping", "grid") if k in t))
m = r.get("map", {})
if "voxel_traversability_accuracy" in m:
    print("   voxel traversability accuracy %.3f (target 0.95), %d occupied voxels, %.0f MB map, %.0f MB peak RSS"
          % (m["voxel_traversability_accuracy"], m["voxels_occupied"], m["memory_mb"], r["peak_rss_mb"]))
if "odometry" in r:
    print("   odometry ATE %.3f m over %.1f m" % (r["odometry"]["ate_rmse_m"], r["odometry"]["path_length_m"]))
PY
echo
if [ ! -d "$DATA" ]; then
  echo "sylva demo: real data folder $DATA not found; skipping the real-data part"
  exit 0
fi
echo "== 3. real recordings: a forest plot (airborne LAS) =="
"$SYLVA" info "$DATA/forest/lidR_MixedConifer.las"
echo
echo "== 4. a KITTI scan with its SemanticKITTI labels =="
"$SYLVA" info "$DATA/kitti00/velodyne/000000.bin"
echo
echo "== 5. a RELLIS-3D Ouster scan with per-point time and ring =="
"$SYLVA" info "$DATA/rellis3d/frame000104-1581624663_170.ply"
"$SYLVA" convert "$DATA/rellis3d/frame000104-1581624663_170.ply" "$OUT/rellis_000104.pcd"
echo
echo "== 6. the traversability network on that real scan (scores per point in $OUT/rellis/scores/) =="
"$SYLVA" --quiet classify "$DATA/rellis3d/frame000104-1581624663_170.ply" --out "$OUT/rellis"
echo
echo "sylva demo: outputs in $OUT/ (simulated sequence: $OUT/backpack-forest, full system: $OUT/run, see docs/formats.md)"
