#!/usr/bin/env bash
# CTest fixture ros_js_setup: installs the npm packages of the independent MCAP/CDR check
# into the build tree (SRC = tests/ros/js, DST = <build>/ros-js), once per lock file.
# Without npm/node the check is skipped (test_js_interop says so); a failing install fails.
set -euo pipefail
src=$1 dst=$2
if ! command -v npm >/dev/null 2>&1 || ! command -v node >/dev/null 2>&1; then
  echo "ros_js_setup: npm or node unavailable: test_js_interop will be skipped"
  exit 0
fi
mkdir -p "$dst"
cp "$src/package.json" "$src/package-lock.json" "$src/check.mjs" "$dst/"
if [ -f "$dst/node_modules/.sylva-lock" ] && cmp -s "$src/package-lock.json" "$dst/node_modules/.sylva-lock"; then
  echo "ros_js_setup: node_modules up to date in $dst"
  exit 0
fi
cd "$dst"
npm ci --no-audit --no-fund --ignore-scripts --loglevel=error
cp package-lock.json node_modules/.sylva-lock
echo "ros_js_setup: installed $(ls node_modules/@mcap node_modules/@foxglove | tr '\n' ' ') into $dst"
