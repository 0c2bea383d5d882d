#!/usr/bin/env bash
# Installs the Debian packages that tools/train_learned_detector.py needs (PyTorch, OpenCV and
# NumPy for Python 3), only those that are missing. CI does not train, so these are kept out of
# the default set of tools/install-deps.sh on purpose.
set -euo pipefail
exec bash "$(dirname "$0")/install-deps.sh" --only training python3-torch python3-opencv python3-numpy
