#!/usr/bin/env bash
# Issue 24's corridor bench: a straight road sunk between uniform banks (sim preset ugv-corridor),
# where translation along the road is unobservable. Prints one line per mode: frames flagged
# degenerate and the drift after 100 frames (first pose aligned), with the IMU and LiDAR only.
# usage: scripts/bench_corridor.sh BUILD_DIR [SEED]
set -euo pipefail
build=${1:?usage: bench_corridor.sh BUILD_DIR [SEED]}
seed=${2:-421}
seq="$build/bench-data/corridor-$seed"
[ -f "$seq/sequence.yaml" ] || "$build/sylva" simulate --preset ugv-corridor --seed "$seed" --frames 100 --out "$seq" >/dev/null
for mode in imu lidar_only; do
  flag=""; [ "$mode" = lidar_only ] && flag="--no-imu"
  line=$("$build/bench/sylva_bench_odometry" "$seq" $flag --frames 100 | grep '^summary:')
  deg=$(sed -E 's/.* ([0-9]+) degenerate.*/\1/' <<<"$line")
  drift=$(sed -E 's/.*drift ([0-9.]+) m.*/\1/' <<<"$line")
  ms=$(sed -E 's/.* ([0-9.]+) ms\/frame.*/\1/' <<<"$line")
  echo "corridor seed=$seed mode=$mode frames=100 degenerate=$deg drift_m=$drift ms_per_frame=$ms"
done
