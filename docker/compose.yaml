# The SIL mission across hosts: the world (simulator, simulated GigE camera, Oculus sonar
# and the dock's firmware), the vehicle computer, the dock computer and the operator, each
# in a container of its own, secured with DDS Security (tools/systest.sh runs it; README
# "System test across hosts").
#
# Networks. A computer's sensors and drives hang on cables of their own, so "world" is two
# segments, one per computer: a single segment shared by vehicle and dock would let them
# talk under water through it. WiFi joins vehicle, dock and operator; tools/systest.sh cuts
# the vehicle's WiFi link while the vehicle is submerged (the scenario's comms model: its
# antenna under comms.surface_depth) and the dock's for a while mid-mission.
#   cable_vehicle  world <-> vehicle: GigE Vision camera, Oculus sonar, the vehicle's
#                  simulated navigation and drives, lockstep (DDS)
#   cable_dock     world <-> dock: the dock link's UDP protocol to the firmware, lockstep (DDS)
#   wifi           vehicle, dock, operator (and the systest's intruder): DDS
#
# Every host has its own Cyclone configuration, made by `tools/compose.py configs` from
# config/dds/vehicle-dock.xml: its interfaces pinned, the addresses of the hosts it shares
# a network with as peers, no multicast. A host on two networks announces both addresses,
# and Cyclone 0.10 may send to a neighbour's address on a network the two do not share
# (seen here: the vehicle writing to the dock's cable address); `tools/compose.py up`
# therefore adds host routes that reach each such address over the network they do share,
# and turns forwarding off, so nothing ever crosses from one network to another.
# Values in ${...} come from the environment (tools/systest.sh sets them from
# `dockline mission run --dry-run`: the operator's briefing and the derived scenario).
#
# Run with `tools/systest.sh`; `tools/compose.py up|down docker/compose.yaml` starts and
# stops the set with podman (Debian 12's podman-compose 1.0.3 ignores static addresses and
# subnets) or with `docker compose` where docker is installed.
name: dockline-systest

x-dockline-env: &env
  ROS_DOMAIN_ID: "0"
  ROS_SECURITY_ENABLE: "true"
  ROS_SECURITY_STRATEGY: Enforce
  ROS_SECURITY_KEYSTORE: /run/dockline/keystore
  CYCLONEDDS_URI: file:///run/dockline/dds.xml
  DOCKLINE_LOCKSTEP: "true"
  DOCKLINE_LOG_LEVEL: info

networks:
  cable_vehicle:
    internal: true
    # GigE Vision packets of 8 KiB (jumbo frames, as a camera cable has).
    driver_opts: {mtu: "9000"}
    ipam: {config: [{subnet: 10.89.10.0/24}]}
  cable_dock:
    internal: true
    ipam: {config: [{subnet: 10.89.11.0/24}]}
  wifi:
    internal: true
    ipam: {config: [{subnet: 10.89.12.0/24}]}

services:
  world:
    image: localhost/dockline:dev
    hostname: world
    networks:
      cable_vehicle: {ipv4_address: 10.89.10.2}
      cable_dock: {ipv4_address: 10.89.11.2}
    environment:
      <<: *env
      ROS_SECURITY_ENCLAVE_OVERRIDE: /world
    volumes: ["${SYSTEST_RUN}/world:/run/dockline"]
    # The camera serves on the vehicle's cable (each host's interface is named after its
    # network), the Oculus sonar likewise; the firmware listens on the dock's cable.
    command: [launch, /opt/dockline/share/bringup/sim_world.launch.yaml, "scenario:=/run/dockline/scenario.yaml",
              "speed:=0", "dds:=file:///run/dockline/dds.xml", camera_interface:=cable_vehicle, "oculus_listen:=10.89.10.2",
              "mcu_listen:=10.89.11.2",
              "lockstep_processes:=[sim, sim_camera, dock_mcu, sonar, camera, navigation, safety, dock]"]

  vehicle:
    image: localhost/dockline:dev
    hostname: vehicle
    networks:
      wifi: {ipv4_address: 10.89.12.3}
      cable_vehicle: {ipv4_address: 10.89.10.3}
    environment:
      <<: *env
      ROS_SECURITY_ENCLAVE_OVERRIDE: /vehicle
    volumes: ["${SYSTEST_RUN}/vehicle:/run/dockline:ro"]
    command: [launch, /opt/dockline/share/bringup/vehicle.launch.yaml, sim_time:=true, "camera:=10.89.10.2",
              camera_trigger:=On, camera_trigger_rate:=4.0, camera_packet_size:=8192, camera_hardware_roi:=true,
              sonar_backend:=oculus, "sonar:=10.89.10.2", "dock_depth:=${DOCK_DEPTH}",
              "last_known_dock:=${LAST_KNOWN_DOCK}", autostart:=true]

  dock:
    image: localhost/dockline:dev
    hostname: dock
    networks:
      cable_dock: {ipv4_address: 10.89.11.4}
      wifi: {ipv4_address: 10.89.12.4}
    environment:
      <<: *env
      ROS_SECURITY_ENCLAVE_OVERRIDE: /dock
    volumes: ["${SYSTEST_RUN}/dock:/run/dockline:ro"]
    command: [launch, /opt/dockline/share/bringup/dock.launch.yaml, sim_time:=true, start_mode:=standby,
              "target_depth:=${DOCK_SET_DEPTH}", beacon_on:=true, magnet_on:=true, "mcu:=10.89.11.2",
              "dds:=file:///run/dockline/dds.xml"]

  # The operator's laptop: the CLI, run with `podman exec operator dockline ...`.
  operator:
    image: localhost/dockline:dev
    hostname: operator
    networks:
      wifi: {ipv4_address: 10.89.12.5}
    environment:
      <<: *env
      ROS_SECURITY_ENCLAVE_OVERRIDE: /operator
    volumes: ["${SYSTEST_RUN}/operator:/run/dockline:ro"]
    entrypoint: [sleep]
    command: [infinity]

  # Someone on the WiFi without credentials (the systest's intruder): plain DDS, no keystore.
  intruder:
    image: localhost/dockline:dev
    hostname: intruder
    networks:
      wifi: {ipv4_address: 10.89.12.66}
    environment:
      ROS_DOMAIN_ID: "0"
      CYCLONEDDS_URI: file:///run/dockline/dds.xml
    volumes: ["${SYSTEST_RUN}/intruder:/run/dockline:ro"]
    entrypoint: [sleep]
    command: [infinity]
