#!/usr/bin/env bash
# The whole suite beside load (issue 16): runs tools/test.sh N times in a row (default 3)
# beside CPU, I/O and memory hogs (stress-ng --cpu 2 --io 2 --vm 1) and a second DDS
# application on the same loopback (tests/data/talker_listener.launch.yaml at 200 Hz, on a
# domain of its own, 231, with the same discovery peer 127.0.0.1), and stops at the first
# failing pass.
#   tools/stress_test.sh [N] [test.sh arguments...]
# Last line: `stress-test passes=P of=N failed_tests=...`.
set -euo pipefail
cd "$(dirname "$0")/.."
n=${1:-3}
[ $# -gt 0 ] && shift
tools/setup.sh >/dev/null
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
if ! dpkg-query -W -f='${Status}' stress-ng 2>/dev/null | grep -q "install ok installed"; then
  echo "stress-test: installing stress-ng"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends stress-ng
fi
tools/build.sh
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill -INT -- "-$p" 2>/dev/null || kill "$p" 2>/dev/null || true; done
  wait 2>/dev/null || true
}
trap cleanup EXIT
setsid stress-ng --cpu 2 --io 2 --vm 1 --vm-bytes 1G --timeout 0 --quiet &
pids+=($!)
ROS_DOMAIN_ID=231 DOCKLINE_PLUGIN_PATH=build/lib/dockline-test setsid build/bin/dockline launch \
  tests/data/talker_listener.launch.yaml ns:=stress rate:=200.0 > /tmp/dockline-stress-dds.log 2>&1 &
pids+=($!)
passes=0
failed=""
for i in $(seq 1 "$n"); do
  log="/tmp/dockline-stress-pass-$i.log"
  echo "stress-test: pass $i of $n beside stress-ng and a DDS talker (log: $log)"
  if tools/test.sh "$@" > "$log" 2>&1; then
    passes=$((passes + 1))
    grep -E "tests passed|Total Test time" "$log" | sed 's/^/  /'
  else
    failed=$(grep -E "^\s+[0-9]+ - " "$log" | sed -E 's/^\s+[0-9]+ - (.*) \([A-Za-z ]+\)\s*$/\1/' | tr '\n' ';' | sed 's/;$//')
    grep -E "tests passed|Total Test time|FAILED|Failed" "$log" | tail -20 | sed 's/^/  /'
    break
  fi
done
echo "stress-test passes=$passes of=$n failed_tests=${failed:-none}"
[ "$passes" = "$n" ]
