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
    <!-- ===== Loss tuning (lockstep): keep this block in every profile =====
         In lockstep a writer sends one sample per tick and then nothing
         until the tick ends, so a lost packet is noticed only at the
         writer's next periodic heartbeat: Cyclone's 100 ms made three
         blimps at 10 % loss run at 0.10x real time, 100x slower than
         without loss. With this block, 2.9-4.1x (30 % loss: 1.3-1.6x,
         was 0.02x); tests/bench/loss_bench.sh.
         - HeartbeatInterval 1.5 ms, and minsched (or the periodic heartbeat
           stays at its 20 ms floor) and min with it: a heartbeat asking
           for an ACK follows a writer's last sample by 1.5 ms while it is
           unacknowledged, so a reader learns of a loss then. A sample
           written more than 1.2 ms (4/5 of it) after the previous one asks
           for an ACK itself: in a lockstep above 8x real time (100 Hz
           ticks) few do. 1 ms cost 30-40 % of the loss-free speed; 2 ms kept less
           than a quarter of it at 10 % loss. max caps the back-off of a
           writer whose reader went silent at the old 100 ms.
         - NackDelay 0: a reader asks for a lost sample at once, not up to
           100 ms later because it asked for another one recently.
         - AutoReschedNackDelay 20 ms: a reader whose NACK or whose
           retransmission got lost asks again after 20 ms, not after 3 s.
           Not 1.5 ms: with 51 participants on 2 cores a retransmission
           takes longer than that, every reader asked again before it
           came, and the NACK storm stopped the run (50 agents in
           lockstep: 166 ticks in 172 s, 0.01x real time; with 20 ms
           0.71-0.78x; three blimps at 10 % loss 4.8x, as with 1.5 ms).
         Cost without loss: none with keep-all writers (WriterQos): the
         untuned profile took 13-26 % more CPU (likely as each writer holds 100 ms
         of unacknowledged samples); with keep-last writers the extra ACKs
         cost a fifth to two fifths of the speed. This is a second
         Internal element (the Watermarks above are the first): Cyclone
         merges them. -->
    <Internal>
      <HeartbeatInterval min="1500us" minsched="1500us" max="100ms">1500us</HeartbeatInterval>
      <NackDelay>0ms</NackDelay>
      <AutoReschedNackDelay>20ms</AutoReschedNackDelay>
    </Internal>
    <!-- ===== end of loss tuning ===== -->
  </Domain>
</CycloneDDS>
