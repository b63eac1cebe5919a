#!/bin/sh
# ctest int_record_npm: records real DDS traffic with the C++ test binary, then reads the
# file with @mcap/core and decodes every message with @foxglove/omgidl-serialization.
# Usage: run_check.sh INT_RECORD_BINARY OUTDIR. Exit 77 (ctest SKIP) without node_modules.
here=$(cd "$(dirname "$0")" && pwd)
if ! command -v node >/dev/null 2>&1 || [ ! -d "$here/node_modules/@mcap/core" ]; then
  echo "SKIP: node or tests/npm/node_modules missing (run tools/setup_npm.sh)"
  exit 77
fi
mkdir -p "$2" || exit 1
rm -f "$2/npm.mcap" "$2/npm_expect.json"
DOCKLINE_NPM_OUT="$2" "$1" "[.npm]" || exit 1
exec node "$here/check_mcap.mjs" "$2/npm.mcap" "$2/npm_expect.json"
