#!/usr/bin/env bash
# Installs the Debian 12 packages raylab builds with, when any is missing.
set -euo pipefail
packages=(build-essential cmake ninja-build pkg-config libembree-dev libtbb-dev libopenexr-dev
  libtinyobjloader-dev libpugixml-dev libcli11-dev nlohmann-json3-dev libgtest-dev libbenchmark-dev
  libpng-dev libstb-dev libsystemc-dev clang-format python3
  libopenmpi-dev openmpi-bin libtinygltf-dev pybind11-dev python3-dev python3-numpy python3-pytest
  libcpp-httplib-dev chromium)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "raylab setup: installing ${missing[*]}"
  SUDO=""
  [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq "${missing[@]}" >/dev/null
fi
