#!/usr/bin/env bash
# Installs the Debian 12 packages dockmpc needs, and only those that are missing,
# so that running it again on a set-up machine is fast and changes nothing.
set -euo pipefail
packages=(
  cmake g++ make pkg-config
  libeigen3-dev coinor-libipopt-dev libsuitesparse-dev
  libgtest-dev libbenchmark-dev nlohmann-json3-dev libproj-dev
  python3-matplotlib python3-numpy python3-pil
  python3-dev pybind11-dev python3-pytest
  parallel clang libclang-rt-14-dev
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  exit 0
fi
echo "install-deps: installing ${missing[*]}" >&2
if [ "$(id -u)" -ne 0 ]; then SUDO=sudo; else SUDO=; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -q
$SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
