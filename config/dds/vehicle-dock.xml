<?xml version="1.0" encoding="UTF-8"?>
<!--
  Template: the vehicle computer and the dock computer on one link (tether,
  WiFi bridge or Ethernet), each with a pinned interface and explicit peers.
  Copy to each computer and edit the three marked values:

    VEHICLE_IFACE / DOCK_IFACE : the interface that carries the link (e.g. eth0)
    VEHICLE_ADDR / DOCK_ADDR   : the two computers' addresses on that link

  Multicast is off (many radio links and switches at sea drop it) so discovery
  is unicast to the listed peers only; both computers must list each other.
  Pinning the interface keeps Cyclone from choosing a second NIC (a USB modem,
  a docker bridge) and announcing unreachable addresses.

  Pin one interface, the link: with two, Cyclone 0.10 announces both addresses and may
  send to the one the other computer cannot reach (docker/compose.yaml's multi-homed
  test hosts need host routes for it). tools/compose.py makes the system test's per-host
  files from this one (Interfaces and Peers replaced, the rest kept).

  Run each computer with CYCLONEDDS_URI=file:///path/to/this/file.xml and the
  same ROS_DOMAIN_ID. Large samples (camera frames) should not cross the link:
  record them on the vehicle (dockline record runs as a component there).
-->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain Id="any">
    <General>
      <Interfaces>
        <!-- vehicle: VEHICLE_IFACE, dock: DOCK_IFACE -->
        <NetworkInterface name="eth0"/>
      </Interfaces>
      <AllowMulticast>false</AllowMulticast>
      <MaxMessageSize>65500B</MaxMessageSize>
      <FragmentSize>65000B</FragmentSize>
    </General>
    <Discovery>
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>40</MaxAutoParticipantIndex>
      <Peers>
        <!-- both computers, so the same file serves on either side -->
        <Peer address="VEHICLE_ADDR"/>
        <Peer address="DOCK_ADDR"/>
        <!-- processes on the same computer -->
        <Peer address="127.0.0.1"/>
      </Peers>
    </Discovery>
    <Internal>
      <SocketReceiveBufferSize min="4MiB" max="32MiB"/>
      <Watermarks>
        <WhcHigh>8MiB</WhcHigh>
      </Watermarks>
    </Internal>
  </Domain>
</CycloneDDS>
