#!/usr/bin/env bash
# Runs libFuzzer targets of a SYLVA_FUZZ build: run_fuzz.sh BUILD_DIR SECONDS [TARGET...]
# (default: every fuzz_* there). Corpora grow in BUILD_DIR/fuzz/corpus/<target> (seeded from
# BUILD_DIR/fuzz/seeds); SMOKE=1 uses a throwaway corpus instead. Prints one line per target:
# executions, coverage (cov = edges, ft = features), corpus size, time. Fails on any finding
# (crash, sanitizer report, leak, timeout > 10 s per input, > 2 GB RSS).
set -u
build=$1 seconds=$2
shift 2
[ "${SMOKE:-0}" = 1 ] && [ -n "${FUZZ_SMOKE_SECONDS:-}" ] && seconds=$FUZZ_SMOKE_SECONDS
targets=("$@")
if [ ${#targets[@]} -eq 0 ]; then
  for f in "$build"/fuzz/fuzz_*; do [ -x "$f" ] && targets+=("$(basename "$f" | sed 's/^fuzz_//')"); done
fi
export UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1
logs=$build/fuzz/logs artifacts=$build/fuzz/artifacts
mkdir -p "$logs" "$artifacts"
status=0
for t in "${targets[@]}"; do
  seeds=$build/fuzz/seeds/$t
  mkdir -p "$seeds"
  if [ "${SMOKE:-0}" = 1 ]; then corpus=$(mktemp -d); else corpus=$build/fuzz/corpus/$t; mkdir -p "$corpus"; fi
  log=$logs/$t.log
  start=$(date +%s.%N)
  # fuzz/regressions/<target>: inputs that once failed (kept in git), replayed first every run.
  regressions=$(dirname "$0")/regressions/$t
  [ -d "$regressions" ] || regressions=
  "$build/fuzz/fuzz_$t" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
    -artifact_prefix="$artifacts/$t-" "$corpus" "$seeds" $regressions >"$log" 2>&1
  rc=$?
  wall=$(echo "$(date +%s.%N) - $start" | bc)
  execs=$(grep -o 'stat::number_of_executed_units: [0-9]*' "$log" | awk '{print $2}')
  last=$(grep -E '^#[0-9]+' "$log" | tail -1)
  cov=$(echo "$last" | grep -o 'cov: [0-9]*' | awk '{print $2}')
  ft=$(echo "$last" | grep -o 'ft: [0-9]*' | awk '{print $2}')
  corp=$(echo "$last" | grep -o 'corp: [0-9]*' | awk '{print $2}')
  printf 'fuzz_%s: %s executions, cov %s, ft %s, corpus %s, %.0f s, %s\n' "$t" "${execs:-?}" "${cov:-?}" "${ft:-?}" \
    "${corp:-?}" "$wall" "$([ $rc = 0 ] && echo ok || echo "FAILED (rc $rc, see $log)")"
  if [ $rc != 0 ]; then
    status=1
    grep -m3 -E 'ERROR|SUMMARY|non-sylva|runtime error|Test unit written' "$log" | sed 's/^/  /'
  fi
  [ "${SMOKE:-0}" = 1 ] && rm -rf "$corpus"
done
exit $status
