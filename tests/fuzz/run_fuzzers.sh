#!/usr/bin/env bash
# Builds the libFuzzer targets of tests/fuzz with clang (-fsanitize=fuzzer,address,undefined) in
# their own build directory and runs each for a bounded time, starting from the seed corpus.
# Exits non-zero on any finding (crash, sanitizer report, leak, timeout, out-of-memory).
#   tests/fuzz/run_fuzzers.sh [seconds_per_target]      (default 60; env FUZZ_SECONDS too)
# Environment: BUILD_DIR (default build-fuzz), FUZZ_TARGETS (default: all), JOBS (build).
# Findings are left in $BUILD_DIR/artifacts/; copy each into tests/fuzz/corpus/<target>/ (the
# robustness ctest replays the corpus) and add a regression test in tests/robustness/.
set -euo pipefail
ROOT="$(cd "$(dirname "$0")/../.." && pwd)"
SECONDS_PER_TARGET="${1:-${FUZZ_SECONDS:-60}}"
BUILD_DIR="${BUILD_DIR:-$ROOT/build-fuzz}"
TARGETS="${FUZZ_TARGETS:-read_bal_txt read_bal_bz2 validate_scene read_colmap_bin read_colmap_txt read_colmap_rigs_bin read_colmap_rigs_txt colmap_scene colmap_rig_scene bal_solve bal_covariance bal_colmap}"
JOBS="${JOBS:-2}"

if ! command -v clang++ > /dev/null; then
  echo "run_fuzzers: clang++ not found (scripts/install_deps.sh installs clang and libclang-rt-14-dev)" >&2
  exit 1
fi
CXX=clang++ cmake -S "$ROOT/tests/fuzz" -B "$BUILD_DIR" -DCMAKE_BUILD_TYPE=RelWithDebInfo > /dev/null
cmake --build "$BUILD_DIR" -j"$JOBS"

probe_input="$BUILD_DIR/lsan_probe_input"
: > "$probe_input"
leaks=$(bash "$ROOT/scripts/lsan_works.sh" "$BUILD_DIR/fuzz_validate_scene" "$probe_input")
export ASAN_OPTIONS="${ASAN_OPTIONS:-abort_on_error=1:detect_leaks=$leaks:allocator_may_return_null=0}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-halt_on_error=1:print_stacktrace=1}"
# Ceres logs every failed evaluation at ERROR; only FATAL (a failed CHECK) is of interest here.
export GLOG_minloglevel="${GLOG_minloglevel:-3}"
ARTIFACTS="$BUILD_DIR/artifacts"
mkdir -p "$ARTIFACTS"
status=0
for target in $TARGETS; do
  exe="$BUILD_DIR/fuzz_$target"
  # Work on a copy: new inputs libFuzzer finds stay out of the source tree.
  work="$BUILD_DIR/corpus/$target"
  mkdir -p "$work"
  cp -n "$ROOT/tests/fuzz/corpus/$target/"* "$work/" 2> /dev/null || true
  log="$BUILD_DIR/fuzz_$target.log"
  echo "run_fuzzers: $target for ${SECONDS_PER_TARGET}s (log: $log)"
  set +e
  "$exe" -max_total_time="$SECONDS_PER_TARGET" -timeout=10 -rss_limit_mb=2048 \
    -max_len=4096 -dict="$ROOT/tests/fuzz/bal.dict" -print_final_stats=1 \
    -artifact_prefix="$ARTIFACTS/$target-" "$work" > "$log" 2>&1
  rc=$?
  set -e
  grep -E "^(#[0-9]+.*DONE|Done [0-9]+ runs|stat::number_of_executed_units|stat::peak_rss_mb)" "$log" || true
  if [ "$rc" -ne 0 ]; then
    echo "run_fuzzers: FINDING in $target (exit $rc); last lines of $log:" >&2
    tail -n 40 "$log" >&2
    status=1
  fi
done
found=$(find "$ARTIFACTS" -type f | wc -l)
if [ "$found" -ne 0 ]; then
  echo "run_fuzzers: $found artifact(s) in $ARTIFACTS:" >&2
  find "$ARTIFACTS" -type f >&2
  status=1
fi
if [ "$status" -eq 0 ]; then echo "run_fuzzers: no findings"; fi
exit "$status"
