#!/usr/bin/env bash
# Sets everything up, builds, and runs the whole test suite (ctest).
set -euo pipefail
cd "$(dirname "$0")/.."
tools/setup.sh
tools/build.sh
# Tests keep DDS on loopback (config/dds/loopback.xml) and give each test
# program its own domain id, so they may run in parallel.
cd build
ctest --output-on-failure -j "${DOCKLINE_TEST_JOBS:-2}" --timeout 300 "$@"
cd ..
# The libFuzzer targets (clang, ASan + UBSan) for a short, repeatable budget; longer runs:
# tools/fuzz.sh --seconds 600. DOCKLINE_FUZZ_RUNS=0 skips them.
if [ "${DOCKLINE_FUZZ_RUNS:-3000}" != "0" ]; then tools/fuzz.sh --runs "${DOCKLINE_FUZZ_RUNS:-3000}"; fi
