#!/usr/bin/env bash
# Installs every Debian package se3ba needs to build, test and benchmark.
# Used by the README's set-up commands and by .ci/run: keep this the one list.
set -euo pipefail
PACKAGES=(
  build-essential cmake git pkg-config
  libceres-dev libeigen3-dev libsuitesparse-dev
  libgoogle-glog-dev libgflags-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libbz2-dev bzip2 nlohmann-json3-dev gnuplot-nox
  clang libclang-rt-14-dev
  colmap python3
)
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ "${#missing[@]}" -gt 0 ]; then
  echo "install_deps: installing ${missing[*]}"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
else
  echo "install_deps: all packages present"
fi
