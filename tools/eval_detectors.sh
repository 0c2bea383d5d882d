#!/usr/bin/env bash
# Runs `laserbt eval-detector` for several detectors on the same labelled folder and prints one
# Markdown table row per detector (side by side), plus the JSON lines in OUT.jsonl when given.
#   tools/eval_detectors.sh LASERBT DATASET "classical learned combined" [OUT.jsonl]
# Timing is per frame on one core: the run is pinned to one CPU and OpenCV to one thread.
set -euo pipefail
laserbt=$1
dataset=$2
detectors=$3
out=${4:-/dev/null}
: > "$out"
echo "| detector | recall | precision | false-positive rate | median / p95 px error | ms per frame |"
echo "| --- | --- | --- | --- | --- | --- |"
cpu=$(( $(nproc) - 1 ))
for d in $detectors; do
  line=$(OPENCV_FOR_THREADS_NUM=1 taskset -c "$cpu" "$laserbt" eval-detector --dataset "$dataset" \
           --detector "$d" --json | tail -n 1)
  echo "$line" >> "$out"
  /usr/bin/python3 -c '
import json, sys
j = json.loads(sys.argv[1])
print("| %s | %.3f | %.3f | %.4f | %.2f / %.2f | %.2f |" % (sys.argv[2], j["recall"],
      j["precision"], j["false_positive_rate"], j["median_px_error"], j["p95_px_error"],
      j["ms_per_frame"]))' "$line" "$d"
done
