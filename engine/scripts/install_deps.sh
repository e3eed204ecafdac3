#!/usr/bin/env bash
# Install Bagnold's Debian dependencies, idempotently.
#
# Checks each package with dpkg first and calls apt-get only for what is missing,
# so a second run costs well under a second. Usage:
#   scripts/install_deps.sh            # build + test dependencies
#   scripts/install_deps.sh bench      # also what `make bench` needs (LAMMPS, ...)
set -euo pipefail

base_packages=(
  build-essential cmake ninja-build pkg-config git
  libeigen3-dev libhdf5-dev libgsl-dev libgtest-dev libgmock-dev libbenchmark-dev
  libtomlplusplus-dev libcli11-dev libfmt-dev nlohmann-json3-dev
  python3 python3-numpy python3-matplotlib python3-pytest python3-h5py python3-scipy
)
bench_packages=(lammps openmpi-bin)

wanted=("${base_packages[@]}")
if [[ "${1:-}" == "bench" ]]; then
  wanted+=("${bench_packages[@]}")
fi

missing=()
for p in "${wanted[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [[ ${#missing[@]} -eq 0 ]]; then
  echo "deps: all ${#wanted[@]} Debian packages present"
  exit 0
fi

echo "deps: installing ${#missing[@]} missing Debian packages: ${missing[*]}"
sudo_cmd=()
if [[ $(id -u) -ne 0 ]]; then
  command -v sudo >/dev/null || { echo "deps: need root or sudo to install: ${missing[*]}" >&2; exit 1; }
  sudo_cmd=(sudo)
fi
export DEBIAN_FRONTEND=noninteractive
"${sudo_cmd[@]}" apt-get update -qq
"${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
echo "deps: done"
