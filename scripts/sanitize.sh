#!/usr/bin/env bash
# Builds the workbench with AddressSanitizer and UndefinedBehaviorSanitizer in ./build-sanitize
# and runs the unit tests there (any report fails the run). Extra arguments go to ctest.
set -euo pipefail
cd "$(dirname "$0")/.."
# Warnings are not errors here: with the sanitizers' instrumentation GCC 12 reports
# -Wmaybe-uninitialized inside its own AVX-512 headers (the Release build is warning-free).
# Only the unit tests run here, so only their binaries are built (GW_TEST_LABELS).
cmake -S . -B build-sanitize -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DGW_SANITIZE=ON -DGW_BUILD_BENCH=OFF \
  -DGW_TEST_LABELS=unit >/dev/null
cmake --build build-sanitize -j"$(nproc)"
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=0:halt_on_error=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
ctest --test-dir build-sanitize --output-on-failure -j"$(nproc)" -L unit "$@"
