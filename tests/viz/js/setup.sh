#!/usr/bin/env bash
# CTest fixture viz_js_setup: installs playwright-core (the browser driver of test_viz_browser) into
# the build tree (SRC = tests/viz/js, DST = <build>/viz-js), once per lock file. Without npm/node
# the browser test is skipped (it says so); a failing install fails.
set -euo pipefail
src=$1 dst=$2
if ! command -v npm >/dev/null 2>&1 || ! command -v node >/dev/null 2>&1; then
  echo "viz_js_setup: npm or node unavailable: test_viz_browser will be skipped"
  exit 0
fi
mkdir -p "$dst"
cp "$src/package.json" "$src/package-lock.json" "$src/browser.mjs" "$dst/"
if [ -f "$dst/node_modules/.sylva-lock" ] && cmp -s "$src/package-lock.json" "$dst/node_modules/.sylva-lock"; then
  echo "viz_js_setup: node_modules up to date in $dst"
  exit 0
fi
cd "$dst"
npm ci --no-audit --no-fund --ignore-scripts --loglevel=error
cp package-lock.json node_modules/.sylva-lock
echo "viz_js_setup: installed playwright-core into $dst"
