<?xml version="1.0" encoding="UTF-8"?>
<!-- Cyclone DDS for rstar in containers: the container's own network interface, multicast
     discovery where the container network allows it (Docker's bridge networks do), and enough
     participant indices for load tests with many clients. -->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain Id="any">
    <General>
      <Interfaces>
        <NetworkInterface autodetermine="true" priority="default"/>
      </Interfaces>
      <AllowMulticast>spdp</AllowMulticast>
    </General>
    <Discovery>
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>119</MaxAutoParticipantIndex>
    </Discovery>
    <Internal>
      <SocketReceiveBufferSize min="default" max="4MB"/>
    </Internal>
  </Domain>
</CycloneDDS>
