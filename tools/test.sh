#!/usr/bin/env bash
# The whole test suite: installs what is missing, builds, runs every GoogleTest suite through
# ctest. With --sanitize, the same in build-asan/ with AddressSanitizer and UBSan.
set -euo pipefail
cd "$(dirname "$0")/.."
if [ "${1:-}" = "--sanitize" ]; then
  shift
  export LASERBT_BUILD_DIR=build-asan
  bash tools/build.sh -DLASERBT_SANITIZE=ON "$@"
  export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
else
  export LASERBT_BUILD_DIR=build
  bash tools/build.sh "$@"
fi
ctest --test-dir "$LASERBT_BUILD_DIR" --output-on-failure -j"$(nproc)" --timeout 300
