<?xml version="1.0" encoding="UTF-8"?>
<!--
  Cyclone DDS configuration of every fleetmap binary, test and example unless
  CYCLONEDDS_URI points elsewhere: loopback only (interface lo), no multicast,
  discovery by unicast to 127.0.0.1. docs/dds.md explains every setting.
-->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain id="any">
    <General>
      <!-- network:begin -->
      <Interfaces>
        <NetworkInterface name="lo"/>
      </Interfaces>
      <AllowMulticast>false</AllowMulticast>
      <!-- network:end -->
      <!-- lo has a 64 KiB MTU: large datagrams cut a 10^5-cell map (~5 MB)
           into ~80 fragments instead of ~3500. -->
      <MaxMessageSize>65000B</MaxMessageSize>
      <FragmentSize>62000B</FragmentSize>
    </General>
    <Discovery>
      <ParticipantIndex>auto</ParticipantIndex>
      <!-- One index per process on this host: a merger, the fleet tool and up
           to 50 agents, with room to spare. -->
      <MaxAutoParticipantIndex>120</MaxAutoParticipantIndex>
      <Peers>
        <Peer address="127.0.0.1"/>
      </Peers>
    </Discovery>
    <Internal>
      <!-- A map arrives as a burst of datagrams; ask for room for it (the
           kernel caps this at net.core.rmem_max). -->
      <SocketReceiveBufferSize min="default" max="8MB"/>
      <Watermarks>
        <WhcHigh>8MB</WhcHigh>
      </Watermarks>
    </Internal>
  </Domain>
</CycloneDDS>
