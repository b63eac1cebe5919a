#!/bin/sh
# ctest unit_mcap_npm_variants: @mcap/core writes the same recording as every variant its
# writer can produce (tests/npm/write_variants.mjs), then unit_mcap reads each with
# dockline's reader and `dockline bag info` lists one.
# Usage: run_variants.sh UNIT_MCAP_BINARY OUTDIR. Exit 77 (ctest SKIP)
# without node_modules.
here=$(cd "$(dirname "$0")" && pwd)
if ! command -v node >/dev/null 2>&1 || [ ! -d "$here/node_modules/@mcap/core" ]; then
  echo "SKIP: node or tests/npm/node_modules missing (run tools/setup_npm.sh)"
  exit 77
fi
rm -rf "$2" && mkdir -p "$2" || exit 1
node "$here/write_variants.mjs" "$2" || exit 1
DOCKLINE_NPM_VARIANTS="$2" "$1" "[.npm_variants]" || exit 1
