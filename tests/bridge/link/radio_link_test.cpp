// RadioLink against a fake dongle: address switching between links that
// share one radio, safelink sequence bits and duplicate drop, retries, link
// loss, polling, counters and latency.

#include "sblimp/link/radio_link.h"

#include <gtest/gtest.h>

#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "fake_usb_device.h"
#include "sblimp/crtp/packet.h"
#include "sblimp/link/crazyradio.h"
#include "sblimp/link/uri.h"

namespace sblimp::link {
namespace {

using testing::Bytes;
using testing::FakeCrazyflie;
using testing::FakeUsbDevice;
using testing::FakeUsbLog;

RadioUri Uri(const std::string& text) {
  const UriResult r = ParseUri(text);
  EXPECT_TRUE(r.ok) << r.error;
  return std::get<RadioUri>(r.uri);
}

crtp::Packet P(const Bytes& bytes) { return crtp::Packet::FromBytes(bytes.data(), bytes.size()).value(); }

struct Rig {
  std::shared_ptr<FakeUsbLog> log = std::make_shared<FakeUsbLog>();
  std::shared_ptr<Crazyradio> radio;
  Rig() {
    radio = std::make_shared<Crazyradio>(std::make_unique<FakeUsbDevice>(log));
    log->Take();  // the open sequence is crazyradio_test's business
  }
  std::vector<std::string> Bulk() const {
    std::vector<std::string> out;
    for (const auto& l : log->lines) {
      if (l.rfind("bulk_out", 0) == 0) out.push_back(l.substr(sizeof("bulk_out ep=0x01 ") - 1));
    }
    return out;
  }
};

RadioLinkParams Plain() {
  RadioLinkParams p;
  p.safelink = false;
  p.idle_poll_sleep_us = 0;
  return p;
}

RadioLinkParams Safe() {
  RadioLinkParams p;
  p.idle_poll_sleep_us = 0;
  return p;
}

TEST(RadioLink, SwitchingLinksSendsOnlyChangedSettings) {
  Rig rig;
  rig.log->responder = [](const Bytes&) { return Bytes{0x01}; };  // acked, empty
  RadioLink a(rig.radio, Uri("radio://0/80/2M/E7E7E7E701"), Plain());
  RadioLink b(rig.radio, Uri("radio://0/80/2M/E7E7E7E702"), Plain());
  RadioLink c(rig.radio, Uri("radio://0/90/1M/E7E7E7E702"), Plain());
  const crtp::Packet stop = P({0x7C, 0x00});

  ASSERT_EQ(a.Send(stop), LinkOutcome::kOk);
  EXPECT_EQ(rig.log->Take(), (std::vector<std::string>{
                                 "ctrl 0x40 req=0x01 value=80 index=0 data=",
                                 "ctrl 0x40 req=0x02 value=0 index=0 data=e7e7e7e701",
                                 "bulk_out ep=0x01 7c00",
                                 "bulk_in ep=0x81 -> 01",
                             }));
  ASSERT_EQ(b.Send(stop), LinkOutcome::kOk);  // same channel and rate: address only
  EXPECT_EQ(rig.log->Take(), (std::vector<std::string>{
                                 "ctrl 0x40 req=0x02 value=0 index=0 data=e7e7e7e702",
                                 "bulk_out ep=0x01 7c00",
                                 "bulk_in ep=0x81 -> 01",
                             }));
  ASSERT_EQ(c.Send(stop), LinkOutcome::kOk);  // same address: channel and rate only
  EXPECT_EQ(rig.log->Take(), (std::vector<std::string>{
                                 "ctrl 0x40 req=0x01 value=90 index=0 data=",
                                 "ctrl 0x40 req=0x03 value=1 index=0 data=",
                                 "bulk_out ep=0x01 7c00",
                                 "bulk_in ep=0x81 -> 01",
                             }));
  ASSERT_EQ(c.Send(stop), LinkOutcome::kOk);  // nothing changed: no vendor request
  EXPECT_EQ(rig.log->CountPrefix("ctrl"), 0u);
  rig.log->Take();
  ASSERT_EQ(a.Send(stop), LinkOutcome::kOk);
  EXPECT_EQ(rig.log->CountPrefix("ctrl"), 3u);  // channel, rate, address all differ
}

TEST(RadioLink, LinksOnTwoThreadsAlwaysSendWithTheirOwnAddress) {
  Rig rig;
  rig.log->responder = [](const Bytes&) { return Bytes{0x01}; };
  RadioLink a(rig.radio, Uri("radio://0/80/2M/E7E7E7E70A"), Plain());
  RadioLink b(rig.radio, Uri("radio://0/80/2M/E7E7E7E70B"), Plain());
  const auto run = [](RadioLink* link, std::uint8_t tag) {
    for (int i = 0; i < 200; ++i) EXPECT_EQ(link->Send(P({0x7C, tag})), LinkOutcome::kOk);
  };
  std::thread ta(run, &a, std::uint8_t{0x0A});
  std::thread tb(run, &b, std::uint8_t{0x0B});
  ta.join();
  tb.join();
  // Replay the log: each frame's tag must equal the last address byte set.
  std::string address;
  int frames = 0;
  for (const auto& line : rig.log->lines) {
    if (line.rfind("ctrl 0x40 req=0x02", 0) == 0) address = line.substr(line.size() - 2);
    if (line.rfind("bulk_out", 0) == 0) {
      ++frames;
      EXPECT_EQ(line.substr(line.size() - 2), address) << line;
    }
  }
  EXPECT_EQ(frames, 400);
}

TEST(RadioLink, SafelinkBitsToggleAndDuplicatesAreDropped) {
  Rig rig;
  rig.log->script = {
      {0x01, 0xFF, 0x05, 0x01},  // handshake echoed
      {0x01, 0x00, 0x61},        // data, bit 2 = 0 = down: taken, down -> 1
      {0x01, 0x00, 0x61},        // same data again, bit 2 = 0 != down: duplicate
      {0x01, 0x04, 0x62},        // bit 2 = 1 = down: taken, down -> 0
      {0x01, 0xF7},              // empty ack with the stale bit: dropped, not counted
  };
  RadioLink link(rig.radio, Uri("radio://0/80/2M/E7E7E7E7E7"), Safe());
  const crtp::Packet stop = P({0x7C, 0x00});
  ASSERT_EQ(link.Send(stop), LinkOutcome::kOk);
  EXPECT_TRUE(link.safelink_active());
  ASSERT_EQ(link.Send(stop), LinkOutcome::kOk);
  ASSERT_EQ(link.Send(stop), LinkOutcome::kOk);
  ASSERT_EQ(link.Send(stop), LinkOutcome::kOk);
  // Headers: (7C & F3) | up<<3 | down<<2 with up toggling on every ack.
  EXPECT_EQ(rig.Bulk(), (std::vector<std::string>{"ff0501", "7000", "7c00", "7400", "7800"}));
  EXPECT_EQ(link.counters().rejected, 1u);
  crtp::Packet got;
  ASSERT_EQ(link.Receive(&got, 0), LinkOutcome::kOk);
  EXPECT_EQ(got.header(), 0x00);
  EXPECT_EQ(got[0], 0x61);
  ASSERT_EQ(link.Receive(&got, 0), LinkOutcome::kOk);
  EXPECT_EQ(got.header(), 0x00);  // link bit cleared on delivery
  EXPECT_EQ(got[0], 0x62);
  EXPECT_EQ(link.queued(), 0u);
}

TEST(RadioLink, RetriesAnUnackedPacketThenSucceeds) {
  Rig rig;
  rig.log->script = {{0x01, 0xFF, 0x05, 0x01}, {0x00}, {0x00}, {0x21, 0xF3}};
  RadioLink link(rig.radio, Uri("radio://0/80/2M/E7E7E7E7E7"), Safe());
  ASSERT_EQ(link.Send(P({0x7C, 0x00})), LinkOutcome::kOk);
  // Resent unchanged: same sequence bits, so the Crazyflie keeps one copy.
  EXPECT_EQ(rig.Bulk(), (std::vector<std::string>{"ff0501", "7000", "7000", "7000"}));
  const LinkCounters c = link.counters();
  EXPECT_EQ(c.packets_sent, 1u);
  EXPECT_EQ(c.attempts, 4u);  // handshake + 3 tries
  EXPECT_EQ(c.acked, 2u);
  EXPECT_EQ(c.send_failures, 0u);
  EXPECT_EQ(link.consecutive_unacked(), 0);
}

TEST(RadioLink, SendGivesUpAfterMaxTries) {
  Rig rig;
  rig.log->responder = [](const Bytes&) { return Bytes{0x00}; };
  RadioLink link(rig.radio, Uri("radio://0/80/2M"), Plain());
  EXPECT_EQ(link.Send(P({0x7C, 0x00})), LinkOutcome::kError);
  const LinkCounters c = link.counters();
  EXPECT_EQ(c.attempts, 10u);
  EXPECT_EQ(c.acked, 0u);
  EXPECT_EQ(c.send_failures, 1u);
  EXPECT_FALSE(link.lost());
}

TEST(RadioLink, LostAfter100UnackedTransmissions) {
  Rig rig;
  rig.log->responder = [](const Bytes&) { return Bytes{0x00}; };
  RadioLink link(rig.radio, Uri("radio://0/80/2M"), Plain());
  for (int i = 0; i < 9; ++i) EXPECT_EQ(link.Send(P({0x7C, 0x00})), LinkOutcome::kError);
  EXPECT_EQ(link.consecutive_unacked(), 90);
  EXPECT_FALSE(link.lost());
  EXPECT_EQ(link.Send(P({0x7C, 0x00})), LinkOutcome::kError);
  EXPECT_TRUE(link.lost());
  // Latches: one ack does not bring it back (the connection layer reconnects).
  rig.log->responder = [](const Bytes&) { return Bytes{0x01}; };
  EXPECT_EQ(link.Send(P({0x7C, 0x00})), LinkOutcome::kOk);
  EXPECT_TRUE(link.lost());
}

TEST(RadioLink, UnackedAcrossSendsAndPollsCountTowardsLoss) {
  Rig rig;
  rig.log->responder = [](const Bytes&) { return Bytes{0x00}; };
  RadioLinkParams p = Plain();
  p.lost_after_unacked = 5;
  RadioLink link(rig.radio, Uri("radio://0/80/2M"), p);
  crtp::Packet got;
  for (int i = 0; i < 4; ++i) EXPECT_EQ(link.Receive(&got, 0), LinkOutcome::kTimeout);
  EXPECT_FALSE(link.lost());
  EXPECT_EQ(link.Receive(&got, 0), LinkOutcome::kTimeout);
  EXPECT_TRUE(link.lost());
  EXPECT_EQ(link.counters().polls, 5u);
}

TEST(RadioLink, ReceivePollsWithNullPacketsAndSkipsEmptyAcks) {
  Rig rig;
  FakeCrazyflie cf;
  rig.log->responder = [&cf](const Bytes& out) { return cf.Answer(out); };
  RadioLink link(rig.radio, Uri("radio://0/80/2M"), Safe());
  crtp::Packet got;
  EXPECT_EQ(link.Receive(&got, 0), LinkOutcome::kTimeout);  // only an empty ack came back
  cf.tx.push_back({0x50, 0x02, 0x01});                      // log reply, port 5
  ASSERT_EQ(link.Receive(&got, 200), LinkOutcome::kOk);
  EXPECT_EQ(got.header(), 0x50);
  ASSERT_EQ(got.size(), 2u);
  EXPECT_EQ(got[1], 0x01);
  // Polls are null packets with the safelink bits: F3 | up<<3 | down<<2.
  const auto bulk = rig.Bulk();
  ASSERT_GE(bulk.size(), 3u);
  EXPECT_EQ(bulk[0], "ff0501");
  EXPECT_EQ(bulk[1], "f3");
  EXPECT_EQ(bulk[2], "ff");
  const LinkCounters c = link.counters();
  EXPECT_EQ(c.polls, c.attempts - 1);  // all but the handshake
  EXPECT_EQ(c.packets_received, 1u);
  EXPECT_EQ(c.rejected, 0u);
}

TEST(RadioLink, ReceiveTimesOutWhileThePeerIsSilent) {
  Rig rig;
  FakeCrazyflie cf;
  rig.log->responder = [&cf](const Bytes& out) { return cf.Answer(out); };
  RadioLinkParams p = Safe();
  p.idle_poll_sleep_us = 500;
  RadioLink link(rig.radio, Uri("radio://0/80/2M"), p);
  crtp::Packet got;
  EXPECT_EQ(link.Receive(&got, 5), LinkOutcome::kTimeout);
  EXPECT_GE(link.counters().polls, 1u);
  EXPECT_EQ(link.counters().packets_received, 0u);
}

TEST(RadioLink, ExactlyOnceBothWaysWhenAcksGetLost) {
  Rig rig;
  FakeCrazyflie cf;
  rig.log->responder = [&cf](const Bytes& out) { return cf.Answer(out); };
  RadioLink link(rig.radio, Uri("radio://0/80/2M"), Safe());
  ASSERT_EQ(link.Send(P({0x7C, 0x00})), LinkOutcome::kOk);
  cf.tx.push_back({0x00, 0x41});  // console "A"
  cf.tx.push_back({0x00, 0x42});  // console "B"
  // The Crazyflie takes the next packet but its ack (carrying "A") is lost.
  cf.lose_ack_after_rx = 1;
  ASSERT_EQ(link.Send(P({0x7C, 0x01})), LinkOutcome::kOk);
  cf.drop_acks = 2;  // and two transmissions never reach it
  ASSERT_EQ(link.Send(P({0x7C, 0x02})), LinkOutcome::kOk);
  ASSERT_EQ(cf.rx.size(), 3u);  // each uplink packet once, despite the resends
  EXPECT_EQ(cf.rx[1][1], 0x01);
  EXPECT_EQ(cf.rx[2][1], 0x02);
  std::vector<std::uint8_t> console;
  crtp::Packet got;
  while (link.Receive(&got, 0) == LinkOutcome::kOk) console.push_back(got[0]);
  EXPECT_EQ(console, (std::vector<std::uint8_t>{0x41, 0x42}));  // each downlink packet once
  EXPECT_EQ(link.counters().rejected, 0u);
}

TEST(RadioLink, HandshakeWithoutEchoFallsBackToPlainPackets) {
  Rig rig;
  rig.log->responder = [](const Bytes&) { return Bytes{0x01}; };  // old firmware: plain acks
  RadioLink link(rig.radio, Uri("radio://0/80/2M"), Safe());
  ASSERT_EQ(link.Send(P({0x7C, 0x00})), LinkOutcome::kOk);
  EXPECT_FALSE(link.safelink_active());
  const auto bulk = rig.Bulk();
  ASSERT_EQ(bulk.size(), 11u);  // 10 handshake tries, then the packet as cflib builds it
  EXPECT_EQ(bulk.back(), "7c00");
}

TEST(RadioLink, SilentPeerLeavesHandshakePendingUntilItAnswers) {
  Rig rig;
  FakeCrazyflie cf;
  bool powered = false;
  rig.log->responder = [&](const Bytes& out) { return powered ? cf.Answer(out) : Bytes{0x00}; };
  RadioLink link(rig.radio, Uri("radio://0/80/2M"), Safe());
  EXPECT_EQ(link.Send(P({0x7C, 0x00})), LinkOutcome::kError);
  EXPECT_EQ(link.counters().attempts, 10u);  // the handshake tries only
  powered = true;
  ASSERT_EQ(link.Send(P({0x7C, 0x00})), LinkOutcome::kOk);
  EXPECT_TRUE(link.safelink_active());
  EXPECT_EQ(cf.rx.size(), 1u);
}

TEST(RadioLink, UsbFailureIsAnErrorWithAReason) {
  Rig rig;  // nothing scripted: every bulk IN times out
  RadioLink link(rig.radio, Uri("radio://0/80/2M"), Plain());
  EXPECT_EQ(link.Send(P({0x7C, 0x00})), LinkOutcome::kError);
  EXPECT_EQ(link.counters().send_failures, 1u);
  EXPECT_FALSE(link.last_error().empty());
  crtp::Packet got;
  EXPECT_EQ(link.Receive(&got, 0), LinkOutcome::kError);
}

TEST(RadioLink, FailedTransfersCountTowardsLoss) {
  Rig rig;  // an unplugged dongle: every bulk IN fails
  RadioLinkParams p = Plain();
  p.lost_after_unacked = 3;
  RadioLink link(rig.radio, Uri("radio://0/80/2M"), p);
  for (int i = 0; i < 3; ++i) EXPECT_EQ(link.Send(P({0x7C, 0x00})), LinkOutcome::kError);
  EXPECT_TRUE(link.lost());
  EXPECT_EQ(link.counters().attempts, 3u);  // a failed transfer is not retried
}

TEST(RadioLink, QueueKeepsTheNewestWhenNobodyReads) {
  Rig rig;
  rig.log->script = {{0x01, 0x00, 0x01}, {0x01, 0x00, 0x02}, {0x01, 0x00, 0x03}};
  RadioLinkParams p = Plain();
  p.max_queued = 2;
  RadioLink link(rig.radio, Uri("radio://0/80/2M"), p);
  for (int i = 0; i < 3; ++i) ASSERT_EQ(link.Send(P({0x7C, 0x00})), LinkOutcome::kOk);
  EXPECT_EQ(link.counters().rejected, 1u);
  crtp::Packet got;
  ASSERT_EQ(link.Receive(&got, 0), LinkOutcome::kOk);
  EXPECT_EQ(got[0], 0x02);
}

TEST(RadioLink, MalformedAckPayloadIsRejected) {
  Rig rig;
  Bytes too_long(33, 0x00);  // 32 payload bytes: not a CRTP packet
  too_long[0] = 0x01;
  rig.log->script = {too_long};
  RadioLink link(rig.radio, Uri("radio://0/80/2M"), Plain());
  ASSERT_EQ(link.Send(P({0x7C, 0x00})), LinkOutcome::kOk);
  EXPECT_EQ(link.counters().rejected, 1u);
  EXPECT_EQ(link.queued(), 0u);
}

TEST(RadioLink, LatencyIsMeasuredPerExchange) {
  Rig rig;
  rig.log->responder = [](const Bytes&) { return Bytes{0x01}; };
  RadioLink link(rig.radio, Uri("radio://0/80/2M"), Plain());
  EXPECT_EQ(link.mean_latency_s(), 0.0);  // nothing exchanged yet
  for (int i = 0; i < 5; ++i) ASSERT_EQ(link.Send(P({0x7C, 0x00})), LinkOutcome::kOk);
  EXPECT_EQ(link.exchanges(), 5u);
  EXPECT_GE(link.last_latency_s(), 0.0);
  EXPECT_LT(link.mean_latency_s(), 1.0);  // a fake answers in microseconds
  EXPECT_DOUBLE_EQ(link.mean_latency_s(), link.latency_sum_s() / 5.0);
}

TEST(RadioLink, NotOpenWithoutARadio) {
  RadioLink link(nullptr, Uri("radio://0/80/2M"));
  EXPECT_FALSE(link.ok());
  EXPECT_EQ(link.Send(P({0x7C, 0x00})), LinkOutcome::kError);
  crtp::Packet got;
  EXPECT_EQ(link.Receive(&got, 0), LinkOutcome::kError);
  EXPECT_EQ(link.uri(), "radio://0/80/2M/E7E7E7E7E7");
}

}  // namespace
}  // namespace sblimp::link
