#!/usr/bin/env bash
# Training, validation and fresh-seed test sequences of the traversability network (issue 20,
# models/MODEL.md): every preset, every LiDAR model, mounting heights 0.4-2.0 m and tilts.
# Usage: scripts/network_data.sh OUT [SYLVA]   (OUT/train, OUT/val, OUT/test)
set -euo pipefail
OUT=${1:?usage: network_data.sh OUT [SYLVA]}
SYLVA=${2:-build/sylva}
sim() { local dir=$1; shift; [ -f "$dir/sequence.yaml" ] || "$SYLVA" --quiet simulate --out "$dir" "$@"; }
F=${TRAIN_FRAMES:-60}
for p in backpack-forest ugv-trail harvester ugv-meadow; do
  for s in 1 2; do sim "$OUT/train/$p-$s" --preset "$p" --frames "$F" --seed "$s"; done
  sim "$OUT/val/$p-3" --preset "$p" --frames 20 --seed 3
done
# LiDAR models and mountings on the trail (the robot and world of ugv-trail).
s=5
for l in vlp16 os1-64-2048 os1-128 xt32 mid360; do
  sim "$OUT/train/ugv-trail-$l-$s" --preset ugv-trail --frames "$F" --seed $s --lidar $l; s=$((s + 1))
done
sim "$OUT/train/ugv-trail-h0.4-10" --preset ugv-trail --frames "$F" --seed 10 --mount-height 0.4
sim "$OUT/train/ugv-trail-h2.0-p-6-11" --preset ugv-trail --frames "$F" --seed 11 --mount-height 2.0 --mount-pitch 6
sim "$OUT/train/ugv-trail-h1.4-p4-12" --preset ugv-trail --frames "$F" --seed 12 --mount-height 1.4 --mount-pitch -4 --self-returns 1
sim "$OUT/train/ugv-meadow-os1-64-h0.8-13" --preset ugv-meadow --frames "$F" --seed 13 --lidar os1-64 --mount-height 0.8
sim "$OUT/train/backpack-forest-vlp16-14" --preset backpack-forest --frames "$F" --seed 14 --lidar vlp16
sim "$OUT/val/ugv-trail-vlp16-h1.8-15" --preset ugv-trail --frames 20 --seed 15 --lidar vlp16 --mount-height 1.8
# Fresh seeds, never trained or validated on (acceptance: 40 frames each).
T=${TEST_SEED:-41}
for p in backpack-forest ugv-trail harvester ugv-meadow; do sim "$OUT/test/$p-$T" --preset "$p" --frames 40 --seed $T; done
for l in vlp16 os1-64 os1-64-2048 os1-128 xt32 mid360; do
  sim "$OUT/test/ugv-trail-$l-$((T + 1))" --preset ugv-trail --frames 40 --seed $((T + 1)) --lidar $l
done
for h in 0.5 1.0 2.0; do sim "$OUT/test/ugv-trail-h$h-$((T + 2))" --preset ugv-trail --frames 40 --seed $((T + 2)) --mount-height $h; done
