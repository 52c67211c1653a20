#!/usr/bin/env bash
# README command 2: set up (packages + build) and run the whole test suite through ctest, then
# the same suite again in an AddressSanitizer + UndefinedBehaviorSanitizer build (build-asan/),
# where any sanitizer report fails the test that triggered it. CI (.ci/run) runs both stages.
# Measured 2026-12-13 at ede4a0d: the sanitizer build 24 CPU-min, its ctest 16 CPU-min (about
# 12 + 9 min on 2 idle cores), on top of the normal stage's ~7.5 min: ~30 min of CI's 90.
#   FACERAD_SANITIZERS=0 scripts/test.sh   skips the sanitizer stage (for a quick local run).
# Extra arguments go to both ctest runs (e.g. -R HostileMeshes).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$root/scripts/setup.sh"
start=$SECONDS
(cd "$root/build" && ctest --output-on-failure -j 2 "$@")
echo "test.sh: normal suite passed in $((SECONDS - start)) s" >&2

[ "${FACERAD_SANITIZERS:-1}" = 0 ] && exit 0

# Debug (assertions on) but -O1: at -O0 the path-tracer and radiosity tests run several times
# slower under ASan, and -O1 keeps every sanitizer check and usable stack traces.
start=$SECONDS
asan_dir="${FACERAD_ASAN_BUILD_DIR:-$root/build-asan}"
if [ ! -f "$asan_dir/CMakeCache.txt" ]; then
  cmake -S "$root" -B "$asan_dir" -DCMAKE_BUILD_TYPE=Debug -DFACERAD_SANITIZE=ON -DFACERAD_BUILD_BENCH=OFF \
    "-DCMAKE_CXX_FLAGS_DEBUG=-g -O1" >/dev/null
fi
cmake --build "$asan_dir" -j "${FACERAD_JOBS:-2}"
echo "test.sh: sanitizer build took $((SECONDS - start)) s" >&2

# Any report is fatal (halt_on_error; UBSan is also built with -fno-sanitize-recover). Leak
# checking needs ptrace-free LeakSanitizer; some containers forbid it, so probe it first.
leaks=1
if ASAN_OPTIONS=detect_leaks=1 "$asan_dir/facerad" --version 2>&1 | grep -q "LeakSanitizer has encountered a fatal error"; then
  echo "test.sh: LeakSanitizer does not work here (ptrace/container); running without leak checks" >&2
  leaks=0
fi
export ASAN_OPTIONS="halt_on_error=1:abort_on_error=0:detect_leaks=$leaks:detect_stack_use_after_return=1:strict_string_checks=1:check_initialization_order=1"
export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1"
export LSAN_OPTIONS="suppressions=$root/scripts/lsan.supp:print_suppressions=0"
start=$SECONDS
(cd "$asan_dir" && ctest --output-on-failure -j 2 --timeout 1800 "$@")
echo "test.sh: sanitizer suite passed in $((SECONDS - start)) s" >&2
