#!/usr/bin/env bash
# Build step (target sylva_web): the viewer page of `sylva view` into the build tree (SRC = web/,
# DST = <build>/viewer) and three.js from npm there (npm ci against the committed package-lock.json),
# once per lock file. Without npm, or offline, the page is copied and `sylva view` says what is missing.
set -euo pipefail
src=$1 dst=$2
mkdir -p "$dst"
cp "$src/index.html" "$src/main.js" "$src/package.json" "$src/package-lock.json" "$dst/"
if [ -f "$dst/node_modules/.sylva-lock" ] && cmp -s "$src/package-lock.json" "$dst/node_modules/.sylva-lock"; then
  exit 0
fi
if ! command -v npm >/dev/null 2>&1; then
  echo "sylva_web: warning: npm not found; sylva view needs three.js in $dst/node_modules (npm ci there)" >&2
  exit 0
fi
cd "$dst"
if npm ci --no-audit --no-fund --ignore-scripts --loglevel=error; then
  cp package-lock.json node_modules/.sylva-lock
  echo "sylva_web: three.js $(node -p 'require("./node_modules/three/package.json").version' 2>/dev/null) installed into $dst"
else
  echo "sylva_web: warning: npm ci failed; sylva view needs three.js in $dst/node_modules" >&2
fi
