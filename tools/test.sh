#!/usr/bin/env bash
# The whole test suite: installs what is missing, builds, runs every GoogleTest suite through
# ctest in build/, then runs the engine's suites (behaviour trees, scripts, the loader fuzz
# corpus) and the suites of the hand-vectorised perception code (label simd) again built with
# AddressSanitizer + UBSan in build-asan/.
#   --sanitize   run every suite under the sanitizers instead (slower to build)
#   --no-asan    skip that sanitizer pass
set -euo pipefail
cd "$(dirname "$0")/.."
jobs=$(nproc)
mode=normal
for arg in "$@"; do
  case "$arg" in
    --sanitize) mode=sanitize ;;
    --no-asan) mode=no-asan ;;
    *) echo "tools/test.sh: unknown option '$arg'" >&2; exit 2 ;;
  esac
done
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1

if [ "$mode" = sanitize ]; then
  LASERBT_BUILD_DIR=build-asan bash tools/build.sh -DLASERBT_SANITIZE=ON
  ctest --test-dir build-asan --output-on-failure -j"$jobs" --timeout 600
  exit 0
fi

LASERBT_BUILD_DIR=build bash tools/build.sh
ctest --test-dir build --output-on-failure -j"$jobs" --timeout 300

if [ "$mode" = normal ]; then
  echo "== engine and vector-code suites under AddressSanitizer + UBSan =="
  cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DLASERBT_SANITIZE=ON >/dev/null
  engine_targets=$(sed -n 's/^laserbt_bt_test(\([a-z_]*\)).*/\1/p' tests/bt_nodes/CMakeLists.txt)
  cmake --build build-asan -j"$jobs" --target bt_script_test xml_loader_fuzz_replay $engine_targets \
    perception_crop_cnn_test perception_half_res_maps_test perception_mask_regions_test \
    perception_spot_proposals_test
  ctest --test-dir build-asan --output-on-failure -j"$jobs" --timeout 300 -L 'engine|simd'
fi
