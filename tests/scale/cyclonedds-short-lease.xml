<?xml version="1.0" encoding="UTF-8" ?>
<!--
  idl/cyclonedds-loopback.xml with a 2 s participant lease instead of Cyclone's 10 s, for the
  scale-out tests (tests/scale): a kill -9'd process is declared gone by its peers within about
  2 s, so a test that kills a client or a server waits for seconds, not tens. The lease is the
  dead participant's own (it announces it), so only the processes to be killed need this file.

  - Discovery is unicast to 127.0.0.1: lo has no MULTICAST flag, and unicast does not depend on
    the host's multicast routing. Cyclone then probes the ports of participant indices
    0..MaxAutoParticipantIndex, so that bounds the processes per domain on this host; the default
    of 9 is too few for a parallel test run. 119 is the largest index whose ports stay inside the
    domain's own port range (7400 + 250 * domain + 10 + 2 * index).
  - MaxMessageSize is raised from the 14720 B that suits an Ethernet MTU: lo's MTU is 64 KiB, and
    grids of megabytes go out in fewer, larger datagrams.
  - The receive buffer asks for 4 MiB so a burst of large samples is not dropped by the kernel and
    retransmitted; where net.core.rmem_max is smaller, Cyclone accepts what it gets.
-->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain Id="any">
    <General>
      <Interfaces>
        <NetworkInterface name="lo" />
      </Interfaces>
      <AllowMulticast>false</AllowMulticast>
      <MaxMessageSize>65500B</MaxMessageSize>
    </General>
    <Discovery>
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>119</MaxAutoParticipantIndex>
      <LeaseDuration>2s</LeaseDuration>
      <Peers>
        <Peer address="127.0.0.1" />
      </Peers>
    </Discovery>
    <Internal>
      <SocketReceiveBufferSize min="default" max="4MB" />
    </Internal>
  </Domain>
</CycloneDDS>
