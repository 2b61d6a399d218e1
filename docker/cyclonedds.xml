<?xml version="1.0" encoding="UTF-8" ?>
<!-- tlqr image default: loopback only, explicit peer, no multicast (server and client in one
     container). Mount another file over /etc/tlqr/cyclonedds.xml to span containers, as
     docker/compose.yaml does with docker/cyclonedds-compose.xml. -->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain Id="any">
    <General>
      <Interfaces><NetworkInterface name="lo"/></Interfaces>
      <AllowMulticast>false</AllowMulticast>
    </General>
    <Discovery>
      <!-- tuned rediscovery (tests/reliability/RELIABILITY.md): SPDP every 1 s, lease 4 s;
           recovery after a 15 s link cut 0.9 s vs 5.1 s with Cyclone's 30 s / 10 s -->
      <SPDPInterval>1s</SPDPInterval>
      <LeaseDuration>4s</LeaseDuration>
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>20</MaxAutoParticipantIndex>
      <Peers><Peer Address="127.0.0.1"/></Peers>
    </Discovery>
  </Domain>
</CycloneDDS>
