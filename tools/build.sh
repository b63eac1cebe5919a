#!/usr/bin/env bash
# Configures and builds dockline into build/ (binaries in build/bin).
set -euo pipefail
cd "$(dirname "$0")/.."
jobs=${DOCKLINE_JOBS:-$(nproc)}
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=${CMAKE_BUILD_TYPE:-RelWithDebInfo} >/dev/null
cmake --build build -j "$jobs"
