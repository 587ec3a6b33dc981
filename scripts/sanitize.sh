#!/usr/bin/env bash
# The whole test suite under AddressSanitizer + UndefinedBehaviorSanitizer: scripts/sanitize.sh [CTEST_ARGS...]
#   e.g. scripts/sanitize.sh -L unit          (the unit tests only, ~10 min here)
#        scripts/sanitize.sh                  (everything, the scenario runs included: ~45 min of tests on 2 cores)
# Builds in build-asan/ (SAG_SANITIZE_BUILD to change it; the compiler: CXX, default g++), Debug-free -O1 with
# frame pointers; any ASan or UBSan report aborts the process (halt_on_error, -fno-sanitize-recover), so the test
# that triggers it fails and its output names the report. Leak checking is on; the only suppressions are for
# the system's OpenGL/EGL/Mesa drivers, which the headless renderer loads and which are not instrumented
# (scripts/asan.supp). Exit code: ctest's.
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD=${SAG_SANITIZE_BUILD:-build-asan}
JOBS=${SAG_SANITIZE_JOBS:-$(nproc)}
cmake -S . -B "$BUILD" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g" \
  -DSAG_SANITIZE=ON -DSAG_BUILD_BENCH=OFF >/dev/null
cmake --build "$BUILD" -j"$JOBS"
export ASAN_OPTIONS=${ASAN_OPTIONS:-halt_on_error=1:abort_on_error=1:detect_leaks=1:strict_string_checks=1:detect_stack_use_after_return=1}
export LSAN_OPTIONS=${LSAN_OPTIONS:-suppressions=$PWD/scripts/asan.supp:print_suppressions=0}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-halt_on_error=1:print_stacktrace=1}
# Sanitized code runs 2-4x slower: the scenario tests get a longer timeout.
ctest --test-dir "$BUILD" --output-on-failure -j"$JOBS" --timeout 3600 "$@"
