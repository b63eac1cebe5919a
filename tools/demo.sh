#!/usr/bin/env bash
# Sets everything up, builds, and runs the main job.
#
# Until the simulated docking mission exists (the mission issue), the main job
# is the runtime demo: two components composed in one process talk over the
# intra-process path, a DDS tool in another process measures the rate, and the
# whole launch shuts down cleanly after DEMO_SECONDS (default 12).
set -euo pipefail
cd "$(dirname "$0")/.."
tools/setup.sh
tools/build.sh
export CYCLONEDDS_URI="file://$PWD/config/dds/loopback.xml"
export DOCKLINE_PLUGIN_PATH="$PWD/build/lib/dockline-test"
export ROS_DOMAIN_ID="${ROS_DOMAIN_ID:-42}"
secs="${DEMO_SECONDS:-12}"
echo "demo: launching tests/data/talker_listener.launch.yaml for ${secs} s (domain ${ROS_DOMAIN_ID})"
build/bin/dockline launch tests/data/talker_listener.launch.yaml &
launcher=$!
sleep 4
echo "demo: components seen over DDS:"
build/bin/dockline node list -v
sleep $((secs > 4 ? secs - 4 : 1))
kill -INT "$launcher"
wait "$launcher"
echo "demo: done (launcher exited cleanly)"
