#!/usr/bin/env bash
# Sets everything up, builds, and runs the main job.
#
# Until the docking mission exists (the mission issue), the main job is the SIL
# sensor chain: the simulator (default scenario, paper §5.1), the sonar driver,
# a GigE Vision camera on 127.0.0.1 serving rendered frames and the real Aravis
# camera driver, as separate processes over DDS. The demo takes a sonar and a
# camera snapshot into a report folder, shows the components and their rates,
# and shuts everything down cleanly.
set -euo pipefail
cd "$(dirname "$0")/.."
tools/setup.sh
tools/build.sh
export CYCLONEDDS_URI="file://$PWD/config/dds/loopback.xml"
export ROS_DOMAIN_ID="${ROS_DOMAIN_ID:-42}"
report="${DEMO_REPORT:-$PWD/build/demo-report}"
scenario="${DEMO_SCENARIO:-$PWD/config/scenarios/default.yaml}"
mkdir -p "$report"
echo "demo: launching bringup/sim.launch.yaml (scenario $scenario, domain $ROS_DOMAIN_ID)"
build/bin/dockline launch bringup/sim.launch.yaml scenario:="$scenario" > "$report/launch.log" 2>&1 &
launcher=$!
trap 'kill -INT $launcher 2>/dev/null || true' EXIT
bin=build/bin/dockline
$bin topic hz /vehicle/sonar/image -n 2 --wait 30
$bin topic hz /vehicle/camera/image -n 2 --wait 30
$bin snapshot /vehicle/sonar/image -o "$report/sonar.png" --wait 30
$bin snapshot /vehicle/camera/image -o "$report/camera.png" --width 1692 --wait 30
$bin node list -v | tee "$report/nodes.txt"
$bin topic echo /sim/ground_truth -n 1 > "$report/ground_truth.yaml"
kill -INT "$launcher"
trap - EXIT
wait "$launcher"
echo "demo: done; report in $report (sonar.png, camera.png, nodes.txt, ground_truth.yaml, launch.log)"
