#!/usr/bin/env bash
# Installs everything the workbench needs on a fresh Debian 12 machine (run as root or with sudo).
# --clients also installs the tools the test suite opens the outputs with (tests/clients):
# ParaView's pvbatch, h5py, NumPy, matplotlib and MDAnalysis; and Slurm (--slurm).
# --slurm installs Slurm and munge only: the test suite then submits an emitted array job to a
# one-node cluster on this machine (scripts/slurm-local.sh), which uses a private slurm.conf and
# munge key. Debian's slurmctld and slurmd services stay down until /etc/slurm/slurm.conf exists.
set -euo pipefail
clients=false
slurm=false
for arg in "$@"; do
  case $arg in
    --clients) clients=true; slurm=true ;;
    --slurm) slurm=true ;;
    *) echo "install-deps.sh: unknown option $arg (known: --clients, --slurm)" >&2; exit 2 ;;
  esac
done
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends \
  g++ cmake ninja-build make pkg-config git \
  libsundials-dev libfftw3-dev libhdf5-dev hdf5-tools libgsl-dev libeigen3-dev \
  libgtest-dev libgmock-dev libbenchmark-dev \
  libcli11-dev libtoml11-dev nlohmann-json3-dev libspdlog-dev libfmt-dev librandom123-dev \
  libopenmpi-dev openmpi-bin gnuplot-nox >/dev/null
if $clients; then
  $SUDO apt-get install -y -qq --no-install-recommends \
    paraview python3-paraview python3-h5py python3-numpy python3-matplotlib python3-mdanalysis >/dev/null
fi
if $slurm; then
  # slurm-wlm: slurmctld, slurmd and the client commands (sbatch, sinfo, squeue, scancel).
  $SUDO apt-get install -y -qq --no-install-recommends slurm-wlm munge >/dev/null
fi
