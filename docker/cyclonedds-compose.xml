<?xml version="1.0" encoding="UTF-8" ?>
<!-- DDS for docker/compose.yaml: unicast on the containers' eth0 only, no multicast, and the
     fixed addresses of the compose network as explicit peers. Cyclone DDS expands
     ${TLQR_NET:-...} from each container's environment (compose passes TLQR_NET on). -->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain Id="any">
    <General>
      <Interfaces><NetworkInterface name="eth0"/></Interfaces>
      <AllowMulticast>false</AllowMulticast>
    </General>
    <Discovery>
      <!-- tuned rediscovery (tests/reliability/RELIABILITY.md): SPDP every 1 s, lease 4 s;
           recovery after a 15 s link cut 0.9 s vs 5.1 s with Cyclone's 30 s / 10 s -->
      <SPDPInterval>1s</SPDPInterval>
      <LeaseDuration>4s</LeaseDuration>
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>20</MaxAutoParticipantIndex>
      <Peers>
        <Peer Address="${TLQR_NET:-10.93.17}.10"/>
        <Peer Address="${TLQR_NET:-10.93.17}.21"/>
        <Peer Address="${TLQR_NET:-10.93.17}.22"/>
      </Peers>
    </Discovery>
  </Domain>
</CycloneDDS>
