#!/bin/sh
# ctest int_foxglove_npm: a SIL seen through `dockline foxglove-bridge` by Foxglove's own
# WebSocket client, and its --foxglove recording read with Foxglove's libraries.
# Usage: run_foxglove.sh INT_FOXGLOVE_BINARY OUTDIR. Exit 77 (ctest SKIP) without node_modules.
here=$(cd "$(dirname "$0")" && pwd)
if ! command -v node >/dev/null 2>&1 || [ ! -d "$here/node_modules/@foxglove/ws-protocol" ] || [ ! -d "$here/node_modules/@foxglove/schemas" ]; then
  echo "SKIP: node or tests/npm/node_modules missing (run tools/setup_npm.sh)"
  exit 77
fi
mkdir -p "$2" || exit 1
DOCKLINE_NPM_OUT="$2" DOCKLINE_NPM_DIR="$here" exec "$1" "[.npm]"
