#!/usr/bin/env bash
# Installs missing packages, configures and builds laserbt into build/ (or $LASERBT_BUILD_DIR).
# Extra arguments go to the CMake configure step, e.g. -DLASERBT_SANITIZE=ON.
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/install-deps.sh
build_dir=${LASERBT_BUILD_DIR:-build}
cmake -S . -B "$build_dir" -DCMAKE_BUILD_TYPE=${LASERBT_BUILD_TYPE:-RelWithDebInfo} "$@" >/dev/null
cmake --build "$build_dir" -j"$(nproc)"
