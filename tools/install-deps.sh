#!/usr/bin/env bash
# Installs every build and test dependency of plantdem from Debian's packages (Debian 12).
# Idempotent: packages already present are left as they are.
set -euo pipefail
SUDO=""
if [ "$(id -u)" != 0 ]; then SUDO=sudo; fi
export DEBIAN_FRONTEND=noninteractive
PKGS=(
  build-essential cmake ninja-build pkg-config git
  libeigen3-dev libcgal-dev libgmp-dev libmpfr-dev
  libassimp-dev
  libopenvdb-dev libtbb-dev libboost-iostreams-dev
  libhdf5-dev libssl-dev libexpat1-dev
  libcli11-dev libtomlplusplus-dev nlohmann-json3-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libnlopt-cxx-dev libnlopt-dev
  libopenmpi-dev openmpi-bin
  gnuplot-nox
  chromium
  liggghts
)
missing=()
for p in "${PKGS[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ "${#missing[@]}" -gt 0 ]; then
  $SUDO apt-get update -qq
  $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
