#!/usr/bin/env bash
# Sets everything up, builds, and runs the main job: the simulated docking mission.
#
# `dockline mission run` launches bringup/sim.launch.yaml — the simulator (default
# scenario, paper §5.1: 50 m in front of the dock, 3 m depth), a GigE Vision camera on
# 127.0.0.1 serving rendered frames, the vehicle computer (sonar and camera drivers,
# detectors, fusion, EM locator, guidance) and the dock computer (winch controller) as
# separate processes over DDS on loopback, in lockstep simulated time — starts the
# mission, shows its progress and writes a report: trajectory plot and table, metrics and logs.
set -euo pipefail
cd "$(dirname "$0")/.."
tools/setup.sh
tools/build.sh
export CYCLONEDDS_URI="file://$PWD/config/dds/loopback.xml"
export ROS_DOMAIN_ID="${ROS_DOMAIN_ID:-42}"
report="${DEMO_REPORT:-$PWD/build/demo-report}"
scenario="${DEMO_SCENARIO:-$PWD/config/scenarios/default.yaml}"
# Lockstep by default (as fast as the machine goes, the same run for the same seed);
# DEMO_SPEED caps it (simulated seconds per wall second), DEMO_OPEN_LOOP=1 paces it open loop.
pace=()
[[ -n "${DEMO_SPEED:-}" ]] && pace+=(--speed "$DEMO_SPEED")
[[ "${DEMO_OPEN_LOOP:-0}" == 1 ]] && pace+=(--open-loop)
rm -rf "$report"
set +e
build/bin/dockline mission run --scenario "$scenario" "${pace[@]}" --report "$report"
rc=$?
set -e
build/bin/dockline guidance graph -o "$report/state_machine.png" --wait 0 > /dev/null
echo "demo: report in $report (trajectory.png, metrics.json, state_machine.png, scenario.yaml, launch.log)"
exit $rc
