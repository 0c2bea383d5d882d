#!/usr/bin/env bash
# Installs the Debian packages laserbt builds against, only those that are missing,
# so a second run costs a dpkg query and nothing else.
#   tools/install-deps.sh                      the build and test packages
#   tools/install-deps.sh --only LABEL PKG...  those packages instead (tools/install-training-deps.sh)
set -euo pipefail

label="packages"
packages=(
  build-essential cmake pkg-config
  libtinyxml2-dev libgtest-dev libgmock-dev nlohmann-json3-dev libcli11-dev
  libeigen3-dev libopencv-dev libopencv-contrib-dev libpcl-dev libompl-dev libfcl-dev liboctomap-dev
  liburdfdom-dev libcpp-httplib-dev
  libxml2-utils
  python3-matplotlib
)
if [ "${1:-}" = "--only" ]; then
  label="$2 packages"
  packages=("${@:3}")
fi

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
echo "laserbt: installing missing ${label}: ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -q
$SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
