#!/usr/bin/env bash
# Builds laserbt and runs its demo. Arguments go to `laserbt demo` (e.g. --out DIR).
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/build.sh
exec build/bin/laserbt demo "$@"
