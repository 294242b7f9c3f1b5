#!/usr/bin/env bash
# Installs rassl's build dependencies from Debian 12's packages, only those
# that are missing (so a machine that has them all needs no network).
# libconfig-dev is for the tests only: they read the ODAS configurations that
# `rassl odas-config` writes with the library ODAS reads them with. The
# Python module is built for Debian's python3, with Debian's numpy and pytest.
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config
  libeigen3-dev libembree-dev libassimp-dev liboctomap-dev
  nlohmann-json3-dev libtomlplusplus-dev libcli11-dev libfmt-dev libtbb-dev
  libsndfile1-dev libfftw3-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libconfig-dev
  python3-dev pybind11-dev python3-numpy python3-pytest
  parallel  # scripts/suite-parallel.sh (GNU parallel)
  slurm-wlm munge  # the slow test of scripts/suite-slurm.sh on a private one-node Slurm
)

missing=()
for package in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$package" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$package")
  fi
done

if [ ${#missing[@]} -gt 0 ]; then
  echo "rassl: installing ${missing[*]}"
  sudo_cmd=""
  [ "$(id -u)" -ne 0 ] && sudo_cmd="sudo"
  $sudo_cmd apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo_cmd apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
