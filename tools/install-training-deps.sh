#!/usr/bin/env bash
# Installs the Debian packages that tools/train_learned_detector.py needs (PyTorch, OpenCV and
# NumPy for Python 3), only those that are missing. CI does not train, so these are kept out of
# tools/install-deps.sh on purpose.
set -euo pipefail

packages=(
  python3-torch
  python3-opencv
  python3-numpy
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  exit 0
fi

if [ "$(id -u)" -ne 0 ]; then
  SUDO=sudo
else
  SUDO=
fi
echo "laserbt: installing missing training packages: ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -q
$SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
