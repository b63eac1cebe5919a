#!/usr/bin/env bash
# Sets everything up, builds, and runs the whole test suite (ctest).
#   tools/test.sh [--sanitize] [ctest arguments...]
# --sanitize: builds into build-asan/ with AddressSanitizer and UndefinedBehaviorSanitizer
# (gcc; any report stops that program with an error) and runs the whole suite there, with
# longer ctest timeouts (the sanitizers make it 2-3x slower; the SIL mission tests' own
# TIMEOUT, tests/CMakeLists.txt, is tripled). Leak checking is off: Cyclone's
# and the plugins' process-lifetime allocations are not leaks worth stopping a test for.
set -euo pipefail
cd "$(dirname "$0")/.."
sanitize=0
if [ "${1:-}" = "--sanitize" ]; then sanitize=1; shift; fi
tools/setup.sh
# Tests keep DDS on loopback (config/dds/loopback.xml) and give each test
# program its own domain id, so they may run in parallel.
if [ "$sanitize" = 1 ]; then
  flags="-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer"
  DOCKLINE_BUILD_DIR=build-asan tools/build.sh "-DCMAKE_CXX_FLAGS=$flags" "-DCMAKE_C_FLAGS=$flags" \
    "-DCMAKE_EXE_LINKER_FLAGS=-fsanitize=address,undefined" "-DCMAKE_SHARED_LINKER_FLAGS=-fsanitize=address,undefined" \
    -DDOCKLINE_TEST_TIMEOUT_SCALE=3
  cd build-asan
  # abort_on_error: a report ends the program with a signal, which the test then fails on;
  # halt_on_error for UBSan likewise (and -fno-sanitize-recover above).
  ASAN_OPTIONS="detect_leaks=0:abort_on_error=1:strict_string_checks=1:detect_stack_use_after_return=1" \
    UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1" \
    ctest --output-on-failure -j "${DOCKLINE_TEST_JOBS:-2}" --timeout 1200 "$@"
  exit 0
fi
tools/build.sh
cd build
ctest --output-on-failure -j "${DOCKLINE_TEST_JOBS:-2}" --timeout 300 "$@"
cd ..
# The system test across hosts (tools/systest.sh: the mission with world, vehicle, dock and
# operator in containers, about 5 min; skipped, saying why, where containers cannot run).
# DOCKLINE_SYSTEST=0 skips it.
if [ "${DOCKLINE_SYSTEST:-1}" != "0" ]; then
  rc=0
  tools/systest.sh || rc=$?
  if [ "$rc" = 77 ]; then echo "test: the system test across hosts was skipped (above)"
  elif [ "$rc" != 0 ]; then echo "test: the system test across hosts failed (exit $rc)" >&2; exit "$rc"; fi
fi
# The libFuzzer targets (clang, ASan + UBSan) for a short, repeatable budget; longer runs:
# tools/fuzz.sh --seconds 600. DOCKLINE_FUZZ_RUNS=0 skips them.
if [ "${DOCKLINE_FUZZ_RUNS:-3000}" != "0" ]; then tools/fuzz.sh --runs "${DOCKLINE_FUZZ_RUNS:-3000}"; fi
