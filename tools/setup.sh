#!/usr/bin/env bash
# Installs what dockline needs to build and run on Debian 12, idempotently, and
# raises the socket buffer limits that large DDS samples need (where permitted).
set -euo pipefail

PACKAGES=(
  build-essential cmake ninja-build pkg-config python3 python3-yaml
  cyclonedds-dev cyclonedds-tools
  libopencv-dev libopencv-contrib-dev libeigen3-dev libyaml-cpp-dev libspdlog-dev catch2
  libaravis-dev aravis-tools libusb-1.0-0-dev
  libzstd-dev liblz4-dev libwebsockets-dev openssl
  # ROS 1 for the COLA2 bridge (optional at build time) and its test's master
  libroscpp-dev libstd-msgs-dev libgeometry-msgs-dev libsensor-msgs-dev libstd-srvs-dev
  python3-genmsg python3-gencpp python3-rosmaster
)
# Node.js runs the MCAP checks with Foxglove's reference reader (tests/npm); any
# installed node/npm will do (Debian's or another vendor's), else Debian's.
if ! command -v node >/dev/null 2>&1 || ! command -v npm >/dev/null 2>&1; then PACKAGES+=(nodejs npm); fi

SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then missing+=("$p"); fi
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing ${missing[*]}"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
else
  echo "setup: all ${#PACKAGES[@]} packages present"
fi

# Cyclone asks for >= 20 MiB receive buffers (two full camera frames) in
# config/dds/loopback.xml; a fresh kernel allows 4 MiB.
want=33554432
for key in net.core.rmem_max net.core.wmem_max; do
  have=$(sysctl -n "$key" 2>/dev/null || echo 0)
  if [ "$have" -lt "$want" ]; then
    if $SUDO sysctl -q -w "$key=$want" >/dev/null 2>&1; then
      echo "setup: raised $key from $have to $want"
    else
      echo "setup: WARNING: cannot raise $key (now $have); DDS participants using config/dds/loopback.xml" \
           "will fail to start. Run as root: sysctl -w $key=$want" >&2
    fi
  fi
done

# npm packages for the MCAP check with Foxglove's reader (tests/npm; from the npm registry).
"$(dirname "$0")/setup_npm.sh" || echo "setup: WARNING: npm packages not installed; the npm MCAP check will be skipped" >&2
