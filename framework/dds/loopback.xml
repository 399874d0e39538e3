<?xml version="1.0" encoding="UTF-8"?>
<!-- Cyclone DDS 0.10 configuration for one machine: loopback only, no
     multicast, unicast discovery on 127.0.0.1. `gibbsflock launch` sets
     GIBBSFLOCK_DDS_PARTICIPANTS to its process count (simulator + one node per
     robot); without it up to 120 participants (the most Cyclone allows). The
     domain id is given on the command line (--domain), so Id="any". -->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain Id="any">
    <General>
      <Interfaces>
        <NetworkInterface address="127.0.0.1"/>
      </Interfaces>
      <AllowMulticast>false</AllowMulticast>
    </General>
    <Discovery>
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>${GIBBSFLOCK_DDS_PARTICIPANTS:-119}</MaxAutoParticipantIndex>
      <Peers>
        <Peer Address="127.0.0.1"/>
      </Peers>
    </Discovery>
    <Internal>
      <!-- A deleted writer waits this long for acknowledgements (default 1 s): a
           killed node never acknowledges, so keep the simulator's exit short. -->
      <WriterLingerDuration>200 ms</WriterLingerDuration>
    </Internal>
  </Domain>
</CycloneDDS>
