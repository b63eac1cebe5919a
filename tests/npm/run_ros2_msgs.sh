#!/bin/sh
# ctest ros2_msgs_npm: the generated ROS 2 package (idl/ros2/dockline_msgs) decodes
# dockline's CDR bytes as dockline does, through @foxglove/rosmsg and
# @foxglove/rosmsg2-serialization.
# Usage: run_ros2_msgs.sh UNIT_MSGS_REFLECT_BINARY MSG_DIR OUTDIR. Exit 77 (ctest SKIP) without node_modules.
here=$(cd "$(dirname "$0")" && pwd)
if ! command -v node >/dev/null 2>&1 || [ ! -d "$here/node_modules/@foxglove/rosmsg2-serialization" ]; then
  echo "SKIP: node or tests/npm/node_modules missing (run tools/setup_npm.sh)"
  exit 77
fi
mkdir -p "$3" || exit 1
rm -f "$3/samples.json"
DOCKLINE_NPM_OUT="$3" "$1" "[.npm_ros2_msgs]" || exit 1
exec node "$here/check_ros2_msgs.mjs" "$2" "$3/samples.json"
