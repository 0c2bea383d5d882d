#!/usr/bin/env bash
# Builds laserbt and shows what it does so far, end to end on the simulated bench:
#   1. renders labelled camera frames of the reference table (laser spot, distractors, depth),
#   2. finds the spot in them with the classical detector and prints its accuracy,
#   3. plans collision-free top-grasp motions to pointed targets and prints planning figures,
#   4. dry-runs an assisted routine (hold for cutting) as a behaviour tree on simulated time.
# Arguments: [--out DIR] (default demo-out/).
set -euo pipefail
cd "$(dirname "$0")/.."
out=demo-out
if [ "${1:-}" = "--out" ] && [ -n "${2:-}" ]; then out=$2; fi
bash tools/build.sh
bin=build/bin/laserbt
mkdir -p "$out"

echo "== 1. camera frames of the simulated table (seed 11) -> $out/frames"
"$bin" render --out "$out/frames" --frames 60 --seed 11 --set hard | tail -n 3

echo "== 2. laser-spot detection on those frames"
"$bin" eval-detector --dataset "$out/frames" | tail -n 12

echo "== 3. collision-free planning to pointed targets"
"$bin" bench planning | tail -n 12

echo "== 4. the 'hold for cutting' routine, dry run"
"$bin" exec trees/examples/routine_dry_run.xml --set hold_ms=1500 > "$out/routine.log"
tail -n 2 "$out/routine.log"
echo "demo outputs in $out/"
