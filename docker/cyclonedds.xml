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
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>20</MaxAutoParticipantIndex>
      <Peers><Peer Address="127.0.0.1"/></Peers>
    </Discovery>
  </Domain>
</CycloneDDS>
