#!/usr/bin/env bash
# Installs the Debian 12 packages Quasar needs. Idempotent: when every package is
# present it only checks (a fraction of a second) and installs nothing.
set -euo pipefail

PACKAGES=(
  build-essential cmake pkg-config
  pocl-opencl-icd ocl-icd-opencl-dev opencl-c-headers opencl-clhpp-headers clinfo
  libembree-dev libtbb-dev
  libopenimageio-dev openimageio-tools
  librandom123-dev libnanoflann-dev nlohmann-json3-dev libcli11-dev
  libtinyobjloader-dev libassimp-dev libpugixml-dev libtinygltf-dev
  libgtest-dev libssl-dev
  openmpi-bin libopenmpi-dev
  python3 python3-numpy python3-matplotlib python3-openimageio fonts-dejavu-core
)

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  exit 0
fi

echo "setup: installing ${missing[*]}"
SUDO=""
if [ "$(id -u)" -ne 0 ]; then
  if command -v sudo >/dev/null 2>&1; then SUDO="sudo"; else
    echo "setup: need root (or sudo) to install: ${missing[*]}" >&2; exit 1; fi
fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
echo "setup: done"
