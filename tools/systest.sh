#!/usr/bin/env bash
# The system test across hosts: the default SIL mission with the world, the vehicle, the
# dock and the operator in containers of their own (docker/compose.yaml), DDS Security
# enforced, the vehicle's WiFi cut while it is submerged, the dock's WiFi cut for a while
# mid-mission, the operator's commands over a lossy WiFi, and two who may not command the
# winch trying to (an intruder without certificates, a writer in the vehicle's enclave).
#   tools/systest.sh [--scenario F] [--keep]      (root; builds first if needed)
# Last line: systest result=<the mission's verdict> hosts=<n> ... (README "System test across hosts").
# Exit 0 when the mission docked and every check held, 1 when not, 77 when this machine
# cannot run containers (no podman or docker, not root), 2 for a usage error.
set -euo pipefail
cd "$(dirname "$0")/.."
scenario=config/scenarios/default.yaml
keep=0
while [ $# -gt 0 ]; do
  case "$1" in
    --scenario) scenario=$2; shift 2 ;;
    --keep) keep=1; shift ;;
    *) echo "usage: tools/systest.sh [--scenario F] [--keep]" >&2; exit 2 ;;
  esac
done
[ "$(id -u)" = 0 ] || { echo "systest: skipped: needs root (podman as root, nsenter, ip)" >&2; exit 77; }
t0=$(date +%s)

# Container tools from Debian, idempotently (podman with runc; debootstrap for the base).
if ! command -v docker >/dev/null 2>&1; then
  need=()
  for p in podman runc debootstrap iproute2 util-linux python3-yaml; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || need+=("$p")
  done
  if [ ${#need[@]} -gt 0 ]; then
    echo "systest: installing ${need[*]}"
    apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "${need[@]}" >/dev/null
  fi
fi
[ -x build/bin/dockline ] || tools/build.sh

run=$(mktemp -d /tmp/dockline-systest.XXXXXX)
compose=docker/compose.yaml
export SYSTEST_RUN=$run
cleanup() {
  touch "$run/stop" 2>/dev/null || true
  [ -z "${follower:-}" ] || kill "$follower" 2>/dev/null || true
  if [ "$keep" = 0 ]; then
    python3 tools/compose.py down "$compose" >/dev/null 2>&1 || true
    rm -rf "$run"
  else
    echo "systest: kept the containers and $run (tools/compose.py down $compose)" >&2
  fi
}
trap cleanup EXIT
# This machine's podman needs runc, cgroupfs and no default ulimits (docker/containers.conf).
export CONTAINERS_CONF="${CONTAINERS_CONF:-$PWD/docker/containers.conf}"
engine=podman
command -v podman >/dev/null 2>&1 || engine=docker
# Whether this machine can run containers on a network of their own at all (a CI runner
# inside a container may not): if not, the test is skipped (77), saying why.
can_run_containers() {
  $engine image inspect localhost/dockline-base:bookworm >/dev/null 2>&1 || return 0  # not built yet: images.sh will tell
  $engine network rm -f dockline-systest-probe >/dev/null 2>&1 || true
  $engine network create --internal dockline-systest-probe >/dev/null 2>&1 &&
    $engine run --rm --network dockline-systest-probe --entrypoint true localhost/dockline-base:bookworm > "$run/probe.log" 2>&1
  local rc=$?
  $engine network rm -f dockline-systest-probe >/dev/null 2>&1 || true
  return $rc
}
# The runtime image from this checkout's build (the base is made once, without a registry).
if ! tools/images.sh > "$run/images.log" 2>&1; then
  tail -5 "$run/images.log" >&2
  if grep -q "debootstrap\|chroot\|mount" "$run/images.log" || ! can_run_containers; then
    echo "systest: skipped: $engine cannot build or run containers here (above; $run/probe.log)" >&2; exit 77
  fi
  exit 1
fi
tail -1 "$run/images.log"
can_run_containers || { cat "$run/probe.log" >&2; echo "systest: skipped: $engine cannot run a container on a network of its own here" >&2; exit 77; }


# The operator's briefing and the derived scenario, as `mission run` would launch them.
brief=$(build/bin/dockline mission run --scenario "$scenario" --dry-run --report "$run/brief")
arg() { sed -n "s/.* $1:=\(\[[^]]*\]\|[^ ]*\).*/\1/p" <<<"$brief" | head -1; }
export LAST_KNOWN_DOCK=$(arg last_known_dock) DOCK_DEPTH=$(arg dock_depth) DOCK_SET_DEPTH=$(arg dock_set_depth)
[ -n "$LAST_KNOWN_DOCK" ] && [ -n "$DOCK_DEPTH" ] || { echo "systest: no briefing in: $brief" >&2; exit 1; }
echo "systest: briefing last_known_dock=$LAST_KNOWN_DOCK dock_depth=$DOCK_DEPTH; dock holds $DOCK_SET_DEPTH m"

# Per host: its Cyclone configuration and only its own enclave's credentials.
python3 tools/compose.py configs "$compose" "$run" config/dds/vehicle-dock.xml
build/bin/dockline security create_keystore "$run/keystore" > "$run/keystore.log"
for h in world vehicle dock operator; do
  mkdir -p "$run/$h/keystore/enclaves"
  cp -rL "$run/keystore/enclaves/$h" "$run/$h/keystore/enclaves/"
  cp -L "$run/keystore/enclaves/governance.p7s" "$run/$h/keystore/enclaves/"
done
cp "$run/brief/scenario.yaml" "$run/world/scenario.yaml"

python3 tools/compose.py down "$compose" >/dev/null 2>&1 || true
python3 tools/compose.py up "$compose"
c() { python3 tools/compose.py name "$compose" "$1"; }
W=$(c world) V=$(c vehicle) D=$(c dock) O=$(c operator) I=$(c intruder)
link() { python3 tools/compose.py link "$compose" "$1" wifi "$2"; }

# The judge: `mission run --attach` in the world's host (it alone may read the truth),
# writing the radio's state by the scenario's comms model for the cut below.
$engine exec -d "$W" sh -c "dockline mission run --attach --scenario /run/dockline/scenario.yaml --report /run/dockline/judge \
  --radio-file /run/dockline/radio > /run/dockline/judge.log 2>&1"

# The radio: the vehicle's WiFi follows the judge's radio file from the first truth sample
# on (the vehicle starts submerged); each change is logged with its wall time.
: > "$run/radio.log"
follow_radio() {
  local radio=up want
  while [ ! -e "$run/stop" ]; do
    want=$(cat "$run/world/radio" 2>/dev/null || echo "$radio")
    if [ "$want" != "$radio" ]; then
      link vehicle "$want"
      radio=$want
      echo "$(date +%s) $want" >> "$run/radio.log"
      echo "systest: $(date +%T) the vehicle's WiFi $want (the vehicle is $([ "$want" = down ] && echo submerged || echo at the surface))"
    fi
    sleep 0.2
  done
}
follow_radio &
follower=$!

# The operator reaches the dock over WiFi, then commands it over a link that loses a fifth
# of its packets. Each command is what the dock's launch set up for the mission (hold the
# set depth, magnet and beacon on, LEDs as launched: off; the simulated LEDs follow the
# scenario), so that it changes nothing the mission needs, and names its client, which the
# dock logs when it applies it. (Not the dock's reported state: early on it reports the
# magnet off, and repeating that once left the vehicle nothing to latch onto.)
timeout 180 $engine exec "$O" dockline topic echo /dock/health -n 1 --wait 120 > "$run/op_status.log" 2>&1 ||
  { tail -5 "$run/op_status.log" >&2; echo "systest: the operator never heard the dock" >&2; exit 1; }
cmd="{mode: 0, target_depth: $DOCK_SET_DEPTH, magnet_on: true, beacon_on: true, leds_on: false, led_intensity: 0.0, client: CLIENT}"
lossy="file:///run/dockline/dds.xml,<Internal><Test><XmitLossiness>200</XmitLossiness></Test></Internal>"
op_sent=0
if timeout 180 $engine exec -e "CYCLONEDDS_URI=$lossy" "$O" dockline topic pub /dock/winch/command "${cmd/CLIENT/systest-operator}" \
     --type WinchCommand --rate 10 -n 40 --wait 30 > "$run/op_pub.log" 2>&1; then
  op_sent=$(sed -n 's/.*published \([0-9]*\).*/\1/p' "$run/op_pub.log" | tail -1)
else
  echo "systest: the operator's lossy commands: $(tail -2 "$run/op_pub.log")" >&2
fi

# The vehicle's enclave may not write the winch's command: refused where the writer is made.
timeout 120 $engine exec -e ROS_SECURITY_ENCLAVE_OVERRIDE=/vehicle "$V" dockline topic pub /dock/winch/command \
  "${cmd/CLIENT/systest-vehicle}" --type WinchCommand --rate 5 -n 10 --wait 5 > "$run/veh_pub.log" 2>&1 || true
vehicle_refused=0
grep -q "Not Allowed By Security" "$run/veh_pub.log" && vehicle_refused=1
# The intruder: no certificates; what it sees of the system, and its commands sent anyway.
timeout 60 $engine exec "$I" dockline topic list > "$run/intruder_list.log" 2>&1 || true
intruder_seen=$(grep -c '^/' "$run/intruder_list.log" || true)
# The same question from the operator, so that a zero above means something.
timeout 60 $engine exec "$O" dockline topic list > "$run/operator_list.log" 2>&1 || true
operator_seen=$(grep -c '^/' "$run/operator_list.log" || true)
timeout 60 $engine exec "$I" dockline topic pub /dock/winch/command "${cmd/CLIENT/systest-intruder}" --type WinchCommand --rate 5 \
  -n 10 --wait 5 > "$run/intruder_pub.log" 2>&1 || true

# The mission goes on meanwhile (the radio follower above cuts the vehicle's WiFi); the
# dock's WiFi is cut for 30 s once the vehicle has been under water for 20 s (the winch
# must hold depth on its own link to the firmware).
dock_cut=0 dock_cut_at=0 dock_cut_s=0 heard=-
limit=$(( $(date +%s) + 1500 ))
while ! grep -q '^mission result=' "$run/world/judge.log" 2>/dev/null; do
  [ "$(date +%s)" -lt "$limit" ] || { echo "systest: no mission result within 25 min" >&2; break; }
  now=$(date +%s)
  down_since=$(awk '$2 == "down" { t = $1 } $2 == "up" { t = "" } END { print t }' "$run/radio.log")
  # Under water the vehicle hears nothing of the dock (its enclave may read the dock's health:
# latched, so a new reader gets the last one even after the simulated clock has stopped).
  if [ -n "$down_since" ] && [ "$heard" = - ] && [ $((now - down_since)) -ge 10 ]; then
    heard=0
    timeout 60 $engine exec "$V" dockline topic echo /dock/health -n 1 --wait 5 > "$run/veh_hears.log" 2>&1 && heard=1
  fi
  if [ -n "$down_since" ] && [ "$dock_cut" = 0 ] && [ $((now - down_since)) -ge 20 ]; then
    link dock down; dock_cut=1; dock_cut_at=$(date +%s)
    echo "systest: $(date +%T) the dock's WiFi down for 30 s"
  fi
  if [ "$dock_cut" = 1 ] && [ $((now - dock_cut_at)) -ge 30 ]; then
    link dock up; dock_cut=2; dock_cut_s=$(( $(date +%s) - dock_cut_at ))
    echo "systest: $(date +%T) the dock's WiFi up"
  fi
  sleep 0.5
done
[ "$dock_cut" = 1 ] && { link dock up; dock_cut_s=$(( $(date +%s) - dock_cut_at )); }
touch "$run/stop"
wait "$follower" || true
# The radio's record: cuts, and seconds without WiFi (to the end of the mission).
read -r cuts down_s < <(awk -v end="$(date +%s)" '$2 == "down" { n++; t = $1 } $2 == "up" && t { s += $1 - t; t = 0 }
  END { if (t) s += end - t; print n + 0, s + 0 }' "$run/radio.log")
# The test is over: the vehicle's WiFi back, and the same question now heard (the control).
link vehicle up
heard_after=0
timeout 90 $engine exec "$V" dockline topic echo /dock/health -n 1 --wait 30 > "$run/veh_hears_after.log" 2>&1 && heard_after=1
# After the cut the operator hears the dock again.
operator_after=0
timeout 90 $engine exec "$O" dockline topic echo /dock/health -n 1 --wait 60 > "$run/op_after.log" 2>&1 && operator_after=1

$engine logs "$D" > "$run/dock.log" 2>&1 || true
op_applied=$(grep -c "command from systest-operator" "$run/dock.log" || true)
unauthorised=$(grep -c "command from systest-vehicle\|command from systest-intruder" "$run/dock.log" || true)
line=$(grep '^mission result=' "$run/world/judge.log" | tail -1 || true)
if [ -z "$line" ]; then
  echo "systest: the judge's last words:" >&2; tail -20 "$run/world/judge.log" >&2
  for h in "$W" "$V" "$D"; do echo "--- $h" >&2; $engine logs --tail 15 "$h" >&2 || true; done
fi
grep '^mission: ' "$run/world/judge.log" || true
[ -n "$line" ] && echo "$line"
field() { sed -n "s/.* $1=\([^ ]*\).*/\1/p" <<<" $line"; }
# How well the winch held the component, from the truth (the judge's "mission: dock:" line).
depths=$(sed -n 's/^mission: dock: .* truly between \([0-9.]*\) and \([0-9.]*\) m.*/\1 \2/p' "$run/world/judge.log")
read -r dmin dmax <<<"${depths:-nan nan}"
result=$(field result); result=${result:-none}
# The hosts that took part and were still up at the end (the intruder is not counted).
hosts=0
for h in "$W" "$V" "$D" "$O"; do [ "$($engine inspect -f '{{.State.Running}}' "$h" 2>/dev/null)" = true ] && hosts=$((hosts + 1)); done
echo "systest result=$result hosts=$hosts guidance=$(field guidance) truth=$(field truth) latched_by=$(field latched_by)" \
  "time_s=$(field time_s) wifi_cuts=$cuts wifi_down_s=$down_s dock_wifi_cut_s=$dock_cut_s" \
  "vehicle_heard_dock_submerged=$heard vehicle_heard_dock_after=$heard_after dock_depth_min_m=$dmin dock_depth_max_m=$dmax operator_after_cut=$operator_after operator_cmds_sent=${op_sent:-0} operator_cmds_applied=$op_applied loss_pct=20" \
  "vehicle_writer_refused=$vehicle_refused operator_seen_topics=$operator_seen intruder_seen_topics=$intruder_seen unauthorised_commands_applied=$unauthorised" \
  "wall_s=$(( $(date +%s) - t0 ))"
# Every check, each failure named.
failed=()
[ "$result" = docked ] || failed+=("the mission: $result")
[ "$cuts" -ge 1 ] || failed+=("the vehicle's WiFi was never cut")
[ "$heard" = 0 ] || failed+=("the submerged vehicle heard the dock ($heard)")
[ "$heard_after" = 1 ] || failed+=("the vehicle did not hear the dock with its WiFi back")
[ "$operator_after" = 1 ] || failed+=("the operator did not hear the dock after the cut")
[ "${op_sent:-0}" = 40 ] && [ "$op_applied" = 40 ] || failed+=("operator commands: ${op_sent:-0} sent, $op_applied applied of 40")
[ "$vehicle_refused" = 1 ] || failed+=("the vehicle's enclave was not refused the winch's command")
[ "$operator_seen" -gt 0 ] || failed+=("the operator saw no topic")
[ "$intruder_seen" = 0 ] || failed+=("the intruder saw $intruder_seen topics")
[ "$unauthorised" = 0 ] || failed+=("$unauthorised unauthorised commands applied")
if [ ${#failed[@]} -gt 0 ]; then
  printf 'systest: FAILED: %s\n' "${failed[@]}" >&2
  exit 1
fi
