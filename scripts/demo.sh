#!/usr/bin/env bash
# make demo: simulates a short under-canopy backpack sequence, shows what it holds,
# then shows what sylva reads from the real recordings in ../shared/data.
# (The full pipeline -- odometry, traversability, maps -- joins here as it lands.)
set -euo pipefail
SYLVA=${1:-build/sylva}
DATA=${2:-../shared/data}
OUT=demo-out
mkdir -p "$OUT"
echo "== 1. simulate a forest: backpack with a Hesai XT32, 100 scans (10 s), camera on =="
"$SYLVA" simulate --preset backpack-forest --frames 100 --seed 1 --camera --out "$OUT/backpack-forest"
"$SYLVA" info "$OUT/backpack-forest"
echo
if [ ! -d "$DATA" ]; then
  echo "sylva demo: real data folder $DATA not found; skipping the real-data part"
  exit 0
fi
echo "== 2. real recordings: a forest plot (airborne LAS) =="
"$SYLVA" info "$DATA/forest/lidR_MixedConifer.las"
echo
echo "== 3. a KITTI scan with its SemanticKITTI labels =="
"$SYLVA" info "$DATA/kitti00/velodyne/000000.bin"
echo
echo "== 4. a RELLIS-3D Ouster scan with per-point time and ring =="
"$SYLVA" info "$DATA/rellis3d/frame000104-1581624663_170.ply"
"$SYLVA" convert "$DATA/rellis3d/frame000104-1581624663_170.ply" "$OUT/rellis_000104.pcd"
echo
echo "sylva demo: outputs in $OUT/ (simulated sequence: $OUT/backpack-forest, see docs/formats.md)"
