#!/usr/bin/env bash
# Installs the Debian 12 packages RingAlign needs to build, test and run.
# Idempotent: installs only what is missing. Uses sudo when not root.
set -euo pipefail
packages=(
  build-essential cmake ninja-build pkg-config git
  qtbase5-dev libqt5svg5-dev libqwt-qt5-dev libqt5opengl5-dev
  libeigen3-dev libnlopt-cxx-dev nlohmann-json3-dev libserialport-dev libcli11-dev
  libhdf5-dev python3-h5py
  libgtest-dev clang libclang-rt-14-dev
  xvfb xauth dpkg-dev file appstream desktop-file-utils shared-mime-info libxml2-utils libglib2.0-bin
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]} == 0)); then
  echo "install-deps: all ${#packages[@]} packages present"
  exit 0
fi
as_root=()
[[ $(id -u) -eq 0 ]] || as_root=(sudo)
echo "install-deps: installing ${missing[*]}"
"${as_root[@]}" apt-get update -qq
DEBIAN_FRONTEND=noninteractive "${as_root[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
