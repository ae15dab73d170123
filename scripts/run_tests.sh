#!/usr/bin/env bash
# Installs the dependencies, builds se3ba (Release, warnings as errors) and runs the test suite.
# This is the README's test command and what .ci/run runs.
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD_DIR="${BUILD_DIR:-build}"
bash scripts/install_deps.sh
cmake -S . -B "$BUILD_DIR" -DCMAKE_BUILD_TYPE=Release -DCMAKE_COMPILE_WARNING_AS_ERROR=ON
cmake --build "$BUILD_DIR" -j"$(nproc)"
# Benchmarks are never part of the default test run.
ctest --test-dir "$BUILD_DIR" --output-on-failure -j"$(nproc)" -LE bench --timeout 900
