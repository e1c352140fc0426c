#!/usr/bin/env bash
# Installs the Debian 12 packages Stratum needs, by name, only when one is missing.
# Usage: tools/install_deps.sh        (run as root, or with sudo available)
set -euo pipefail
packages=(
  build-essential cmake ninja-build pkg-config git
  libeigen3-dev libsuitesparse-dev
  libhdf5-dev hdf5-tools
  libvtk9-dev
  doctest-dev libtomlplusplus-dev libcli11-dev
  libomp-dev
  libopenmpi-dev openmpi-bin
  python3-matplotlib python3-numpy
)
missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
if ((${#missing[@]} == 0)); then
  exit 0
fi
echo "install_deps: installing ${missing[*]}" >&2
SUDO=""
if [[ $(id -u) -ne 0 ]]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
