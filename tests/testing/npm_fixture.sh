#!/usr/bin/env bash
# CTest fixture of an npm-driven test (ros_js_setup: the independent MCAP/CDR check; viz_js_setup:
# playwright-core for test_viz_browser): copies SRC's package.json, package-lock.json and FILE...
# into the build tree (DST) and runs npm ci there, once per lock file. Without npm/node it exits 0
# and the test skips (it says so); a failing install fails.
# Usage: npm_fixture.sh FIXTURE SRC DST FILE...
set -euo pipefail
name=$1 src=$2 dst=$3
shift 3
if ! command -v npm >/dev/null 2>&1 || ! command -v node >/dev/null 2>&1; then
  echo "$name: npm or node unavailable: the tests that need it will be skipped"
  exit 0
fi
mkdir -p "$dst"
cp "$src/package.json" "$src/package-lock.json" "${@/#/$src/}" "$dst/"
if [ -f "$dst/node_modules/.sylva-lock" ] && cmp -s "$src/package-lock.json" "$dst/node_modules/.sylva-lock"; then
  echo "$name: node_modules up to date in $dst"
  exit 0
fi
cd "$dst"
npm ci --no-audit --no-fund --ignore-scripts --loglevel=error
cp package-lock.json node_modules/.sylva-lock
echo "$name: installed $(ls node_modules | grep -v '^\.' | tr '\n' ' ')into $dst"
