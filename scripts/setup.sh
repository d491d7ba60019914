#!/usr/bin/env bash
# Installs the Debian packages saunter needs (only those missing), then configures and builds into
# build/ (reused by later runs). Run as root on Debian 12.
set -euo pipefail
cd "$(dirname "$0")/.."

packages=(cmake g++ make pkg-config python3
  libeigen3-dev libsundials-dev libnlopt-dev libnlopt-cxx-dev libsuitesparse-dev libcli11-dev
  libtomlplusplus-dev nlohmann-json3-dev libboost-dev libpng-dev libgtest-dev libbenchmark-dev libtbb-dev
  libxsimd-dev
  libcmark-gfm-dev libcmark-gfm-extensions-dev gnuplot-nox
  libopenmpi-dev openmpi-bin
  chromium python3-pil
  pybind11-dev python3-dev python3-numpy python3-pytest python3-matplotlib python3-pandas python3-nbclient python3-ipykernel
  python3-venv python3-pip python3-build python3-mypy)
# libcmark-gfm: the study's report.html; chromium and python3-pil: the browser test of that page; the
# last two lines: the Python module, its tests, the plotting docs' snippets, the notebook, the wheel
# and its stubs.
bash scripts/install-missing.sh "${packages[@]}"

if [ ! -f build/CMakeCache.txt ]; then
  cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
fi
cmake --build build -j "$(nproc)"
