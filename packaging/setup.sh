#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Installs every Debian 12 package that building Xplore and running its tests needs.
# Safe to run again: apt-get skips what is already there. Needs root (or sudo).
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config git ca-certificates
  libeigen3-dev libboost-dev libtomlplusplus-dev
  libmujoco-dev libgl-dev libopengl-dev libbullet-dev
  libegl-dev libegl-mesa0 libgl1-mesa-dri ffmpeg
  libgtest-dev libgmock-dev libbenchmark-dev
  zlib1g-dev libpng-dev libgif-dev nettle-dev  # CRC-32, PNG, GIF and SHA-256
  libcli11-dev  # the xplore command line
  gnuplot-nox
  clang-14 libclang-rt-14-dev  # tests/fuzz: the libFuzzer targets
  python3-dev python3-venv  # the Python package (packaging/python_env.sh makes its venv)
  file  # cpack -G DEB (packaging/debian.cmake) finds the ELF files with it
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]} == 0)); then
  exit 0
fi

sudo=()
[[ $(id -u) -eq 0 ]] || sudo=(sudo)
echo "setup: installing ${missing[*]}" >&2
export DEBIAN_FRONTEND=noninteractive
"${sudo[@]}" apt-get update -qq
"${sudo[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
