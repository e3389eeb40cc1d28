#!/usr/bin/env bash
# Set up GraspForge on Debian 12: install the Debian packages it needs (skipping those already
# installed), then configure and build into build/. Idempotent: a second run only rebuilds what
# changed. Usage: packaging/setup.sh [--no-build]
set -euo pipefail
cd "$(dirname "$0")/.."

PACKAGES=(
  g++ make cmake pkg-config
  qt6-base-dev qt6-base-dev-tools libqt6opengl6-dev libgl-dev
  libvtk9-dev libeigen3-dev libcgal-dev libbullet-dev libbullet-extras-dev
  libassimp-dev nlohmann-json3-dev libembree-dev libtbb-dev libopenexr-dev libqhull-dev libpng-dev libcgal-demo
  xvfb xauth mesa-utils libgl1-mesa-dri assimp-testmodels
  # the local Slurm cluster of tests/cluster
  slurm-wlm munge python3-yaml
  # HDF5 label files (core/dataset/LabelHdf5.cpp); the Python package python/ and its tests
  # (test_python: pytest, numpy, Pillow, h5py; pip, setuptools and wheel for `pip install ./python`)
  libhdf5-dev python3-numpy python3-pil python3-h5py python3-pytest python3-pip python3-setuptools
  python3-wheel python3-venv
  # the report's text (QPainter on the offscreen platform finds fonts through fontconfig)
  fonts-dejavu-core
  # the .deb and its checks (tests/packaging): dpkg-shlibdeps, lintian, desktop-file-validate,
  # bash-completion, man
  dpkg-dev lintian desktop-file-utils bash-completion man-db file
)

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing ${#missing[@]} Debian packages: ${missing[*]}" >&2
  SUDO=""
  if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
  $SUDO apt-get update -q
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
else
  echo "setup: all Debian packages present" >&2
fi

if [ "${1:-}" = "--no-build" ]; then exit 0; fi

jobs=$(nproc 2>/dev/null || echo 2)
# Warnings are errors (GRASPFORGE_STRICT): the tree builds clean with Debian 12's g++ 12.
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DGRASPFORGE_STRICT=ON >/dev/null
cmake --build build -j"$jobs"
