#!/usr/bin/env bash
# Installs every Debian 12 package rubblequake needs, and nothing if all are present
# (idempotent).  Needs root, or sudo.
set -euo pipefail
packages=(
  cmake ninja-build g++ pkg-config
  libdeal.ii-dev                       # deal.II 9.4 (PETSc, SLEPc, Trilinos, p4est, SUNDIALS, ...)
  liblammps-dev lammps                 # LAMMPS 29 Sep 2021 with GRANULAR
  libeigen3-dev libsundials-dev libhdf5-openmpi-dev
  libgmsh-dev gmsh                     # Gmsh 4.8 C++ API
  libopenmpi-dev openmpi-bin
  libgtest-dev libgmock-dev libbenchmark-dev
  gnuplot-nox                          # PNG figures
  nlohmann-json3-dev                   # JSON output (--json) and schedule/bed descriptions
  libnanoflann-dev                     # k-d tree: transfer-table site lookup, surface queries
  libboost-dev                         # Boost.Math elliptic integrals: independent reference in the gravity tests
  pybind11-dev python3-dev python3-numpy python3-h5py python3-matplotlib python3-pytest  # the Python package (python/, docs/python.md) and its tests
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages present"
  exit 0
fi
echo "install-deps: installing ${missing[*]}"
SUDO=""
if [ "$(id -u)" -ne 0 ]; then
  command -v sudo >/dev/null || { echo "install-deps: need root or sudo to install: ${missing[*]}" >&2; exit 1; }
  SUDO=sudo
fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -q
$SUDO apt-get install -y -q "${missing[@]}"
