#!/usr/bin/env bash
# Installs every Debian 12 package sylva's build, tests, demo and benchmarks need.
# Idempotent: when everything is present it only runs dpkg-query and exits (about a second).
# `apt-get update` runs only when something is missing. Needs root (or sudo) to install.
set -euo pipefail

PACKAGES=(
  # toolchain (python3: the function-length check in make test)
  build-essential cmake ninja-build ccache pkg-config git python3
  # the sanitizer + libFuzzer build of make test / make fuzz (issue 12)
  clang libclang-rt-14-dev
  # core math, parallelism
  libeigen3-dev libtbb-dev
  # mapping: OpenVDB (+ Boost iostreams, Blosc, Imath it links)
  libopenvdb-dev libboost-iostreams-dev libblosc-dev
  # learning: libtorch CPU with OpenBLAS (without libopenblas0-pthread libtorch falls back
  # to reference BLAS: ~15x slower matmul, see shared/docs/performance-notes.md)
  libtorch-dev libopenblas0-pthread libopenblas-pthread-dev
  # simulator ray casting
  libembree-dev
  # camera
  libopencv-dev
  # config, CLI
  nlohmann-json3-dev libyaml-cpp-dev libcli11-dev
  # recordings: rosbag2 sqlite3 + MCAP compression, images
  libsqlite3-dev libzstd-dev liblz4-dev libpng-dev zlib1g-dev
  # tests and benchmarks
  libgtest-dev libgmock-dev libbenchmark-dev liboctomap-dev
  # the Python package (issue 25): pybind11 bindings, NumPy, pytest, for Debian's /usr/bin/python3;
  # venv + pip + setuptools + wheel for `pip install --no-build-isolation ./python` into a venv
  pybind11-dev python3-pybind11 python3-dev python3-numpy python3-pytest
  python3-venv python3-pip python3-setuptools python3-wheel
  # the viewer's end-to-end browser test (issue 11, test_viz_browser; node/npm are the machine's)
  chromium
)

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q '^install ok installed$'; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  exit 0
fi

SUDO=""
if [ "$(id -u)" -ne 0 ]; then
  if command -v sudo >/dev/null 2>&1; then SUDO=sudo; else
    echo "sylva: error: missing packages (${missing[*]}) and not root; run: sudo $0" >&2
    exit 1
  fi
fi

echo "install-deps: installing ${#missing[@]} package(s): ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
