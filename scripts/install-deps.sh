#!/usr/bin/env bash
# Installs everything the workbench needs on a fresh Debian 12 machine (run as root or with sudo).
set -euo pipefail
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends \
  g++ cmake ninja-build make pkg-config git \
  libsundials-dev libfftw3-dev libhdf5-dev hdf5-tools libgsl-dev \
  libgtest-dev libgmock-dev libbenchmark-dev \
  libcli11-dev libtoml11-dev nlohmann-json3-dev libspdlog-dev libfmt-dev librandom123-dev \
  gnuplot-nox >/dev/null
