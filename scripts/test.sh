#!/usr/bin/env bash
# Runs the CI test suite: unit and validation tests (the opt-in `long` label is excluded).
set -euo pipefail
cd "$(dirname "$0")/.."
ctest --test-dir build --output-on-failure -j"$(nproc)" -LE long "$@"
