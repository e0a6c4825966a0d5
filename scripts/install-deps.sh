#!/usr/bin/env bash
# Installs every Debian package debias needs. Idempotent and non-interactive:
# when everything is already installed it only checks and returns.
set -euo pipefail

PACKAGES=(
  build-essential cmake ninja-build pkg-config git ccache
  libeigen3-dev libpcl-dev libceres-dev libtbb-dev liboctomap-dev
  libhdf5-dev hdf5-tools libboost-dev libyaml-cpp-dev nlohmann-json3-dev libcli11-dev
  libspdlog-dev libfmt-dev libnanoflann-dev libgtest-dev libgmock-dev
  librosbag-dev libsensor-msgs-dev libnav-msgs-dev libgeometry-msgs-dev python3-rosbag python3-sensor-msgs python3-nav-msgs python3-geometry-msgs
  libbenchmark-dev libembree-dev libopenmpi-dev
  clang-format python3 python3-jsonschema python3-yaml python3-numpy python3-h5py python3-sklearn
  slurmctld slurmd slurm-client munge
)

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#PACKAGES[@]} packages present"
  exit 0
fi

echo "install-deps: installing ${missing[*]}"
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -q
$SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
