#!/usr/bin/env bash
# Sets everything up, builds, and runs the main job: the simulated docking mission.
#
# `dockline mission run` launches bringup/sim.launch.yaml — the simulator (default
# scenario, paper §5.1: 50 m in front of the dock, 3 m depth), a GigE Vision camera on
# 127.0.0.1 serving rendered frames, the vehicle computer (sonar and camera drivers,
# detectors, fusion, EM locator, guidance) and the dock computer (winch controller) as
# separate processes over DDS on loopback — starts the mission, shows its progress and
# writes a report: trajectory plot, metrics and logs.
set -euo pipefail
cd "$(dirname "$0")/.."
tools/setup.sh
tools/build.sh
export CYCLONEDDS_URI="file://$PWD/config/dds/loopback.xml"
export ROS_DOMAIN_ID="${ROS_DOMAIN_ID:-42}"
report="${DEMO_REPORT:-$PWD/build/demo-report}"
scenario="${DEMO_SCENARIO:-$PWD/config/scenarios/default.yaml}"
speed="${DEMO_SPEED:-2}"
rm -rf "$report"
set +e
build/bin/dockline mission run --scenario "$scenario" --speed "$speed" --report "$report"
rc=$?
set -e
build/bin/dockline guidance graph -o "$report/state_machine.png" --wait 0 > /dev/null
echo "demo: report in $report (trajectory.png, metrics.json, state_machine.png, scenario.yaml, launch.log)"
exit $rc
