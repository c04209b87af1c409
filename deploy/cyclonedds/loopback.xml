<?xml version="1.0" encoding="UTF-8"?>
<!-- Cyclone DDS on loopback only: for tests, CI and the default launch.
     Unicast discovery via 127.0.0.1, no multicast, room for many participants
     per domain (a loopback-only host otherwise allows at most 9), and a
     lease of 5 s, so a dead process is noticed within five seconds. Shorter
     costs CPU: without multicast every participant sends its SPDP to every
     other one each 0.8 lease, N^2 packets; with 51 participants a 2 s lease
     took a third of the CPU (50 agents in lockstep 1.0-1.3x real time,
     1.4-1.8x with 5 s).
     A deleted reliable writer lingers until its readers acknowledge what it
     wrote, by default up to 1 s: a process whose peers died first (the
     launcher killed, every child stopping at once) took 2 s to exit;
     300 ms keeps a stop within a second, and live peers on loopback
     acknowledge in well under that.
     Select it with CYCLONEDDS_URI=file://$PWD/deploy/cyclonedds/loopback.xml -->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain id="any">
    <General>
      <Interfaces>
        <NetworkInterface name="lo"/>
      </Interfaces>
      <AllowMulticast>false</AllowMulticast>
    </General>
    <Discovery>
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>120</MaxAutoParticipantIndex>
      <Peers>
        <Peer address="127.0.0.1"/>
      </Peers>
      <LeaseDuration>5s</LeaseDuration>
    </Discovery>
    <!-- Reliable writers keep every sample until each reader has it
         (idl/include/sblimp/dds/qos.h, WriterQos). A writer blocks once its
         unacknowledged history passes WhcHigh; Cyclone's 30 kB start, grown
         only on retransmit requests, would block the world within a
         second of one stalled recorder or of an agent killed but still
         matched for its 5 s lease (a blimp's SensorTick is about
         80 kB/s). 8 MB holds more than a lease's worth per writer. -->
    <Internal>
      <Watermarks>
        <WhcHigh>8MB</WhcHigh>
        <WhcHighInit>8MB</WhcHighInit>
        <WhcAdaptive>false</WhcAdaptive>
      </Watermarks>
      <WriterLingerDuration>300ms</WriterLingerDuration>
    </Internal>
  </Domain>
</CycloneDDS>
