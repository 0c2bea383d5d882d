#!/usr/bin/env bash
# Builds laserbt and runs `laserbt demo`: the daemon on the simulated bench with a scripted user
# doing the paper's bread and bottle tasks end to end, then the reaching task of the paper's
# comparison. Writes to the output folder (default demo-out/):
#   bread_run.jsonl, bottle_run.jsonl   the daemon's run logs (JSON lines, every 0.1 s)
#   bread_plot.png/.svg, bottle_plot.*  the logs as the paper's figures (tools/plot_run.py)
#   camera_strip.png                    camera frames with the detected laser spot drawn
#   summary.json                        every step's outcome and the reaching figures
# Arguments: [--out DIR]. Exit status: laserbt demo's (0 when both tasks succeeded).
set -euo pipefail
cd "$(dirname "$0")/.."
out=demo-out
if [ "${1:-}" = "--out" ] && [ -n "${2:-}" ]; then out=$2; fi
bash tools/build.sh
exec build/bin/laserbt demo --out "$out"
