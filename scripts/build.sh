#!/usr/bin/env bash
# Configures and builds the workbench in ./build (Release, warnings on; warnings are errors in CI).
set -euo pipefail
cd "$(dirname "$0")/.."
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release ${CI:+-DGW_WERROR=ON} >/dev/null
cmake --build build -j"$(nproc)"
