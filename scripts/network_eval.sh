#!/usr/bin/env bash
# Acceptance figures of a traversability model (issue 20, models/MODEL.md): sylva classify on the
# fresh-seed test sequences of scripts/network_data.sh, on KITTI 00 frames 0-2 (SemanticKITTI ->
# sylva classes by data/classes/semantickitti.yaml) and on the real RELLIS-3D frame with its camera
# labels projected onto the scan by sylva fuse (partial labels: the camera's field of view only).
# Usage: scripts/network_eval.sh MODEL DATA OUT [SYLVA]   -> Markdown table on stdout
set -euo pipefail
MODEL=${1:?usage: network_eval.sh MODEL DATA OUT [SYLVA]}
DATA=${2:?}; OUT=${3:?}; SYLVA=${4:-build/sylva}
SHARED=${SHARED_DATA:-../shared/data}
mkdir -p "$OUT"
for d in "$DATA"/test/*/; do
  n=$(basename "$d")
  "$SYLVA" --quiet classify "$d" --model "$MODEL" --out "$OUT/$n" --frames 40 >/dev/null
done
"$SYLVA" --quiet classify "$SHARED/kitti00" --model "$MODEL" --out "$OUT/kitti00" --frames 3 >/dev/null
R=$SHARED/rellis3d
if [ ! -f "$OUT/fuse-rellis/fused.ply" ]; then
  "$SYLVA" --quiet fuse "$R/frame000104-1581624663_170.ply" --image "$R/frame000104-1581624663_149.jpg" \
    --labels "$R/frame000104-1581624663_149.png" --class-map data/classes/rellis3d.yaml \
    --intrinsics "$R/camera_info.txt" --distortion=-0.134313,-0.025905,0.002181,0.00084,0 \
    --extrinsic "$R/transforms.yaml" --invert-extrinsic --out "$OUT/fuse-rellis" >/dev/null
fi
"$SYLVA" --quiet classify "$OUT/fuse-rellis/fused.ply" --model "$MODEL" --out "$OUT/rellis" >/dev/null
python3 - "$OUT" <<'PY'
import json, os, sys
out = sys.argv[1]
print("| input | ground | shrub | stem | canopy | mIoU | trav. acc. | non-trav. recall | ECE |")
print("|---|---|---|---|---|---|---|---|---|")
for n in sorted(os.listdir(out)):
    f = os.path.join(out, n, "report.json")
    if not os.path.exists(f) or n.startswith("fuse"): continue
    c = json.load(open(f)).get("classification", {})
    v = lambda x: "-" if x is None else "%.1f" % x
    iou = c.get("iou", {})
    print("| %s | %s | %s | %s | %s | **%s** | %s | %s | %s |" % (n, *(v(iou.get(k)) for k in ("ground", "shrub", "stem", "canopy")),
          v(c.get("miou")), v(c.get("traversability_accuracy")), v(c.get("non_traversable_recall")),
          "-" if c.get("ece") is None else "%.3f" % c["ece"]))
PY
