#!/usr/bin/env bash
# Runs `laserbt eval-detector` once with several detectors on the same labelled folders (every
# image is read once and given to each detector in turn) and prints one Markdown table row per
# detector, plus the JSON result in OUT.json when given.
#   tools/eval_detectors.sh LASERBT DATASET "classical learned combined" [OUT.json]
# DATASET may be several folders separated by spaces in one quoted argument, e.g.
# "/tmp/heldout /tmp/no_spot": the metrics are pooled over all of them, in that order.
# Timing is per frame on one core: the run is pinned to one CPU and OpenCV to one thread.
set -euo pipefail
laserbt=$1
datasets=$2
detectors=$3
out=${4:-/dev/null}
args=()
for d in $datasets; do args+=(--dataset "$d"); done
for d in $detectors; do args+=(--detector "$d"); done
cpu=$(( $(nproc) - 1 ))
line=$(OPENCV_FOR_THREADS_NUM=1 taskset -c "$cpu" "$laserbt" eval-detector "${args[@]}" --json |
         tail -n 1)
echo "$line" > "$out"
/usr/bin/python3 -c '
import json, sys
j = json.loads(sys.argv[1])
runs = j["detectors"] if "detectors" in j else [j]
print("| detector | recall | precision | false-positive rate | median / p95 px error | ms per frame |")
print("| --- | --- | --- | --- | --- | --- |")
for r in runs:
    print("| %s | %.3f | %.3f | %.4f | %.2f / %.2f | %.2f |" % (r["detector"], r["recall"],
          r["precision"], r["false_positive_rate"], r["median_px_error"], r["p95_px_error"],
          r["ms_per_frame"]))' "$line"
