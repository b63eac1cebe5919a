#!/bin/sh
# ctest unit_mcap_npm_variants: @mcap/core writes the same recording as every variant its
# writer can produce (tests/npm/write_variants.mjs), and a rosbag2-style file of ROS 2
# messages serialized by @foxglove/rosmsg2-serialization (tests/npm/write_ros2_bag.mjs)
# and one of a foreign omgidl type by @foxglove/omgidl-serialization (write_omgidl_bag.mjs);
# then unit_mcap reads each variant with dockline's reader, `dockline bag info` lists one,
# and `dockline bag echo --json` must print the values written.
# Usage: run_variants.sh UNIT_MCAP_BINARY OUTDIR. Exit 77 (ctest SKIP)
# without node_modules.
here=$(cd "$(dirname "$0")" && pwd)
if ! command -v node >/dev/null 2>&1 || [ ! -d "$here/node_modules/@mcap/core" ]; then
  echo "SKIP: node or tests/npm/node_modules missing (run tools/setup_npm.sh)"
  exit 77
fi
rm -rf "$2" && mkdir -p "$2" || exit 1
node "$here/write_variants.mjs" "$2" || exit 1
node "$here/write_ros2_bag.mjs" "$2/ros2.mcap" "$2/ros2.json" || exit 1
node "$here/write_omgidl_bag.mjs" "$2/omgidl.mcap" "$2/omgidl.json" || exit 1
DOCKLINE_NPM_VARIANTS="$2" "$1" "[.npm_variants],[.npm_ros2]" || exit 1
# And the other way: dockline's attachments and metadata (written, and after bag recover)
# through @mcap/core's summary indexes.
DOCKLINE_NPM_VARIANTS="$2" "$1" "[recover]" || exit 1
exec node "$here/read_attachments.mjs" "$2/dockline_attachments.mcap" "$2/dockline_attachments_recovered.mcap"
