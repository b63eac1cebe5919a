<?xml version="1.0" encoding="UTF-8"?>
<!--
  Cyclone DDS configuration for tests and software-in-the-loop: everything stays
  on the loopback interface, no multicast, unicast discovery with peer 127.0.0.1.
  Use with CYCLONEDDS_URI=file://<path>/config/dds/loopback.xml

  Tuned for large samples (a 3384 x 2710 camera frame is 9,170,640 bytes):
  with Cyclone's defaults a reliable 9 MB stream is throttled to ~2 frames/s.
  The socket buffers ask for at least two full frames; the kernel caps them at
  net.core.rmem_max / wmem_max (4 MiB on a fresh machine): tools/setup.sh raises
  both to 32 MiB where permitted. If they cannot be raised the participant
  cannot be created and dockline says which sysctl to raise.
-->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain Id="any">
    <General>
      <Interfaces>
        <NetworkInterface name="lo"/>
      </Interfaces>
      <AllowMulticast>false</AllowMulticast>
      <MaxMessageSize>65500B</MaxMessageSize>
      <FragmentSize>65000B</FragmentSize>
    </General>
    <Discovery>
      <ParticipantIndex>auto</ParticipantIndex>
      <!-- one index per process: a whole system with tools and tests fits -->
      <MaxAutoParticipantIndex>100</MaxAutoParticipantIndex>
      <Peers>
        <Peer address="127.0.0.1"/>
      </Peers>
    </Discovery>
    <Internal>
      <SocketReceiveBufferSize min="20MiB" max="32MiB"/>
      <SocketSendBufferSize min="4MiB" max="32MiB"/>
      <Watermarks>
        <WhcHigh>32MiB</WhcHigh>
      </Watermarks>
    </Internal>
    <Sizing>
      <ReceiveBufferSize>32MiB</ReceiveBufferSize>
    </Sizing>
  </Domain>
</CycloneDDS>
