#!/usr/bin/env bash
# Builds se3ba with AddressSanitizer + UndefinedBehaviorSanitizer (-DSE3BA_SANITIZE, wired into
# the private se3ba_build_options target, which se3ba_warnings and so every se3ba target links)
# in a separate build directory and runs the ctest suite under
# them, all but the benchmarks and the consumer builds (labels bench, consumer: the consumer
# projects are separate CMake builds that do not use the sanitizer flags). CI runs this.
#   scripts/run_sanitized_tests.sh [extra ctest arguments, e.g. -L robustness]
# Environment: BUILD_DIR (default build-asan), JOBS (default nproc), SANITIZERS (default
# address,undefined).
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD_DIR="${BUILD_DIR:-build-asan}"
JOBS="${JOBS:-$(nproc)}"
SANITIZERS="${SANITIZERS:-address,undefined}"

# -O1 -g1: the usual sanitizer build (line tables for the reports) and about half the compile time
# of -O2 -g, which matters on CI's two cores.
cmake -S . -B "$BUILD_DIR" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DSE3BA_SANITIZE="$SANITIZERS" \
  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG" \
  -DSE3BA_BUILD_BENCH=OFF -DCMAKE_COMPILE_WARNING_AS_ERROR=ON
cmake --build "$BUILD_DIR" -j"$JOBS"

# Any report fails the test that triggered it (-fno-sanitize-recover=all makes UBSan abort too).
# Ceres, glog and the standard library are not instrumented. Leak detection stays on where
# LeakSanitizer can run (scripts/lsan_works.sh).
probe=$(find "$BUILD_DIR/tests/core" -maxdepth 1 -type f -name 'core_*_test' | head -n 1)
leaks=1
if [ -n "$probe" ]; then leaks=$(bash scripts/lsan_works.sh "$probe" --gtest_list_tests); fi
export ASAN_OPTIONS="${ASAN_OPTIONS:-abort_on_error=1:strict_string_checks=1:detect_stack_use_after_return=1:check_initialization_order=1:detect_leaks=$leaks}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-halt_on_error=1:print_stacktrace=1}"
ctest --test-dir "$BUILD_DIR" --output-on-failure -j"$JOBS" -LE 'bench|consumer' \
  --timeout 1800 "$@"
