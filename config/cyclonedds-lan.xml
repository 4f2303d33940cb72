<?xml version="1.0" encoding="UTF-8"?>
<!--
  Cyclone DDS configuration for a real deployment on one LAN (docs/dds.md):
  agents and the merger on different hosts find each other by multicast
  discovery on the named interface. Not used by any test or example; point
  CYCLONEDDS_URI at it (file://.../config/cyclonedds-lan.xml) on every host,
  after setting the interface name. Only the network block differs from
  config/cyclonedds-localhost.xml; tests check the rest against Cyclone.
-->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain id="any">
    <General>
      <!-- network:begin -->
      <Interfaces>
        <!-- Set to the LAN interface of this host (ip -brief link). -->
        <NetworkInterface name="eth0"/>
      </Interfaces>
      <AllowMulticast>spdp</AllowMulticast>
      <!-- network:end -->
      <!-- Ethernet MTU 1500: keep datagrams unfragmented at the IP level. -->
      <MaxMessageSize>1400B</MaxMessageSize>
      <FragmentSize>1300B</FragmentSize>
    </General>
    <Discovery>
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>120</MaxAutoParticipantIndex>
    </Discovery>
    <Internal>
      <SocketReceiveBufferSize min="default" max="8MB"/>
      <Watermarks>
        <WhcHigh>8MB</WhcHigh>
      </Watermarks>
    </Internal>
  </Domain>
</CycloneDDS>
