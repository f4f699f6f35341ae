#!/usr/bin/env bash
# make demo: until the forest simulator lands (issue 3) this shows what sylva reads
# from the real recordings in ../shared/data, and writes converted copies to demo-out/.
set -euo pipefail
SYLVA=${1:-build/sylva}
DATA=${2:-../shared/data}
OUT=demo-out
if [ ! -d "$DATA" ]; then
  echo "sylva demo: the real data folder $DATA is missing" >&2
  exit 1
fi
mkdir -p "$OUT"
echo "== a forest plot (airborne LAS) =="
"$SYLVA" info "$DATA/forest/lidR_MixedConifer.las"
echo
echo "== a KITTI scan with its SemanticKITTI labels =="
"$SYLVA" info "$DATA/kitti00/velodyne/000000.bin"
echo
echo "== a RELLIS-3D Ouster scan with per-point time and ring =="
"$SYLVA" info "$DATA/rellis3d/frame000104-1581624663_170.ply"
"$SYLVA" convert "$DATA/rellis3d/frame000104-1581624663_170.ply" "$OUT/rellis_000104.pcd"
"$SYLVA" convert "$DATA/forest/TreeLS_pine_plot.las" "$OUT/pine_plot.ply"
echo
echo "sylva demo: wrote $OUT/rellis_000104.pcd and $OUT/pine_plot.ply"
