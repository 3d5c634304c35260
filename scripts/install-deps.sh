#!/usr/bin/env bash
# Install, with apt-get, every Debian 12 package uvs needs to build, test and
# benchmark. Does nothing (no apt-get call at all) when everything is present.
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config git python3
  libvisp-dev libeigen3-dev libopencv-dev libopencv-contrib-dev
  libnlopt-cxx-dev libceres-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libcli11-dev nlohmann-json3-dev libyaml-cpp-dev libmgl-dev
  doxygen
  pybind11-dev python3-dev python3-numpy python3-pytest python3-matplotlib python3-opencv  # the Python module and its tests
  visp-images-data  # real photos the tests read in place (ViSP's dot grid and cube sequence; GPL-2, not copied)
  slurm-wlm munge parallel  # the cluster job scripts (examples/slurm) and their test, scripts/test-slurm.sh
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed'; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages present"
  exit 0
fi

echo "install-deps: installing ${missing[*]}"
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
