#!/usr/bin/env bash
# Prints 1 if LeakSanitizer can run here, else 0 (with a warning on stderr). LeakSanitizer needs
# ptrace; where a container forbids it, it dies with a fatal error at every exit of an ASan
# binary, which would fail every test or fuzz run. The sanitizer scripts probe once with this and
# turn leak detection off instead.
#   scripts/lsan_works.sh <ASan-instrumented command and arguments that exit 0>
set -uo pipefail
log=$(mktemp)
if ! ASAN_OPTIONS=detect_leaks=1 "$@" > "$log" 2>&1 &&
  grep -q "LeakSanitizer has encountered a fatal error" "$log"; then
  echo "lsan_works: WARNING: LeakSanitizer cannot run here; leak detection off" >&2
  echo 0
else
  echo 1
fi
rm -f "$log"
