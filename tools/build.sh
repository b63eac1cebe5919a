#!/usr/bin/env bash
# Configures and builds dockline into build/ (binaries in build/bin).
#   tools/build.sh [-DNAME=VALUE ...]   extra CMake options (tools/test.sh --sanitize)
# DOCKLINE_BUILD_DIR: another build folder.
# ccache is used when installed (paths relative to the checkout, so worktrees share hits).
set -euo pipefail
cd "$(dirname "$0")/.."
jobs=${DOCKLINE_JOBS:-$(nproc)}
build_dir=${DOCKLINE_BUILD_DIR:-build}
launcher=()
if command -v ccache >/dev/null 2>&1; then
  export CCACHE_BASEDIR="${CCACHE_BASEDIR:-$PWD}" CCACHE_NOHASHDIR="${CCACHE_NOHASHDIR:-true}"
  launcher=(-DCMAKE_C_COMPILER_LAUNCHER=ccache -DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
fi
cmake -S . -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE=${CMAKE_BUILD_TYPE:-RelWithDebInfo} "${launcher[@]}" "$@" >/dev/null
cmake --build "$build_dir" -j "$jobs"
