<?xml version="1.0" encoding="UTF-8" ?>
<!-- fleet_bench --kill-after-s (docs/benchmarks.md "Fleet"): loopback only, with the shipped
     rediscovery timings (SPDP every 1 s, participant lease 4 s). A killed server's readers
     hold back its peers' plan writers until its participant lease ends (Cyclone's default
     lease is 10 s). -->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain Id="any">
    <General>
      <Interfaces><NetworkInterface name="lo"/></Interfaces>
      <AllowMulticast>false</AllowMulticast>
      <MaxMessageSize>65500B</MaxMessageSize>
      <FragmentSize>65000B</FragmentSize>
    </General>
    <Discovery>
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>100</MaxAutoParticipantIndex>
      <Peers><Peer Address="127.0.0.1"/></Peers>
      <SPDPInterval>1s</SPDPInterval>
      <LeaseDuration>4s</LeaseDuration>
    </Discovery>
  </Domain>
</CycloneDDS>
