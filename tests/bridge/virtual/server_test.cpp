// The virtual Crazyflie over loopback UDP, with link::UdpTransport as the
// client: what cflib's udp driver would see from CrazySim.

#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include "sblimp/link/udp_transport.h"
#include "sblimp/virtual_cf/server.h"
#include "test_util.h"

namespace sblimp::virtual_cf {
namespace {

using namespace test;  // NOLINT

link::UdpUri Loopback(std::uint16_t port) { return link::UdpUri{"127.0.0.1", port}; }

crtp::Packet RoundTrip(link::UdpTransport* client, const crtp::Message& m) {
  EXPECT_EQ(client->Send(Up(m)), link::LinkOutcome::kOk);
  crtp::Packet reply;
  EXPECT_EQ(client->Receive(&reply, 2000), link::LinkOutcome::kOk) << crtp::KindName(m);
  return reply;
}

TEST(VirtualCrazyflieServer, VersionProbeRoundTrip) {
  VirtualCrazyflieServer server(Loopback(0));
  ASSERT_TRUE(server.ok()) << server.error();
  ASSERT_NE(server.port(), 0);
  EXPECT_EQ(server.uri(), "udp://127.0.0.1:" + std::to_string(server.port()));
  link::UdpTransport client(Loopback(server.port()));
  ASSERT_TRUE(client.ok()) << client.error();
  const auto reply = RoundTrip(&client, crtp::ProtocolVersionRequest{});
  EXPECT_EQ(Down<crtp::ProtocolVersionReply>(reply).version, 12);
  EXPECT_EQ(server.server_counters().datagrams_received, 1u);
  EXPECT_EQ(server.server_counters().datagrams_sent, 1u);
}

TEST(VirtualCrazyflieServer, TocItemRoundTrip) {
  VirtualCrazyflieServer server(Loopback(0));
  ASSERT_TRUE(server.ok()) << server.error();
  link::UdpTransport client(Loopback(server.port()));
  const int vbat = FindLogVar("pm", "vbat");
  const auto item = Down<crtp::LogTocItem>(
      RoundTrip(&client, crtp::LogTocItemRequest{static_cast<std::uint16_t>(vbat)}));
  EXPECT_EQ(item.id, vbat);
  EXPECT_EQ(item.group, N("pm"));
  EXPECT_EQ(item.name, N("vbat"));
  EXPECT_EQ(item.type, static_cast<std::uint8_t>(crtp::LogType::kFloat));
  const int kv = FindParam("sblimp", "kv");
  const auto param = Down<crtp::ParamTocItem>(
      RoundTrip(&client, crtp::ParamTocItemRequest{static_cast<std::uint16_t>(kv)}));
  EXPECT_EQ(param.name, N("kv"));
}

TEST(VirtualCrazyflieServer, StepSendsDueLogDataAndFlies) {
  VirtualCrazyflieServer server(Loopback(0));
  ASSERT_TRUE(server.ok()) << server.error();
  link::UdpTransport client(Loopback(server.port()));
  crtp::LogCreateBlock create;
  create.block_id = 1;
  (void)create.entries.push_back(Entry("pm", "vbat"));
  EXPECT_EQ(Down<crtp::LogControlReply>(RoundTrip(&client, create)).error_code, 0);
  EXPECT_EQ(Down<crtp::LogControlReply>(RoundTrip(&client, crtp::LogStartBlock{1, 1})).error_code,
            0);
  // The world's clock drives everything: IMU, steps, log periods.
  server.OnImu(Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, 9.81), 0);
  (void)server.Step(5 * kMs);
  (void)server.Step(10 * kMs);
  crtp::Packet data;
  ASSERT_EQ(client.Receive(&data, 2000), link::LinkOutcome::kOk);
  const auto log = Down<crtp::LogData>(data);
  EXPECT_EQ(log.block_id, 1);
  EXPECT_NEAR(F32(log.values.data()), 4.1f, 1e-3f);

  // A setpoint over the wire arms the motors at the next Step.
  ASSERT_EQ(client.Send(Up(crtp::VelocityWorld{0, 0, 0, 0})), link::LinkOutcome::kOk);
  for (int i = 0; i < 200 && server.counters().count<crtp::VelocityWorld>() == 0; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  const Actuation a = server.Step(11 * kMs);
  EXPECT_EQ(a.stage, Stage::kFlying);
  EXPECT_TRUE(a.armed);
}

TEST(VirtualCrazyflieServer, RebootLeavesTheLockedStage) {
  VirtualCrazyflieServer server(Loopback(0));
  ASSERT_TRUE(server.ok()) << server.error();
  link::UdpTransport client(Loopback(server.port()));
  (void)server.Step(0);
  ASSERT_EQ(client.Send(Up(crtp::EmergencyStop{})), link::LinkOutcome::kOk);
  for (int i = 0; i < 200 && server.counters().count<crtp::EmergencyStop>() == 0; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  EXPECT_EQ(server.Step(1 * kMs).stage, Stage::kEmergencyStop);
  server.Reboot();
  EXPECT_EQ(server.Step(2 * kMs).stage, Stage::kIdle);
  EXPECT_EQ(server.counters().packets, 0u);
  // Still reachable on the same socket.
  EXPECT_EQ(Down<crtp::ProtocolVersionReply>(RoundTrip(&client, crtp::ProtocolVersionRequest{})).version,
            12);
}

TEST(VirtualCrazyflieServer, BadDatagramsAreCounted) {
  VirtualCrazyflieServer server(Loopback(0));
  ASSERT_TRUE(server.ok()) << server.error();
  link::UdpTransport client(Loopback(server.port()));
  // Port 1 is unassigned: counted by the vehicle, unanswered.
  crtp::Packet odd(crtp::MakeHeader(static_cast<crtp::Port>(1), 0));
  ASSERT_EQ(client.Send(odd), link::LinkOutcome::kOk);
  // The version probe behind it is still answered.
  const auto reply = RoundTrip(&client, crtp::ProtocolVersionRequest{});
  EXPECT_EQ(Down<crtp::ProtocolVersionReply>(reply).version, 12);
  EXPECT_EQ(server.counters().unknown_port, 1u);
}

TEST(VirtualCrazyflieServer, NullProbeIsAnsweredOnlyWhenAsked) {
  VirtualCrazyflieServer quiet(Loopback(0));
  VirtualCrazyflieServer scannable(Loopback(0), VirtualCrazyflieParams{}, true);
  ASSERT_TRUE(quiet.ok() && scannable.ok());
  link::UdpTransport a(Loopback(quiet.port())), b(Loopback(scannable.port()));
  ASSERT_EQ(a.Send(Up(crtp::NullPacket{})), link::LinkOutcome::kOk);
  ASSERT_EQ(b.Send(Up(crtp::NullPacket{})), link::LinkOutcome::kOk);
  // The transport counts an empty null reply as the echo of its null packet
  // (UDP's only link-quality measure) and does not return it.
  crtp::Packet reply;
  for (int i = 0; i < 200 && b.counters().echo_replies == 0; ++i)
    EXPECT_EQ(b.Receive(&reply, 10), link::LinkOutcome::kTimeout);
  EXPECT_EQ(b.counters().echo_replies, 1u);
  EXPECT_EQ(a.Receive(&reply, 100), link::LinkOutcome::kTimeout);
  EXPECT_EQ(a.counters().echo_replies, 0u);
  EXPECT_EQ(quiet.counters().count<crtp::NullPacket>(), 1u);
}

TEST(VirtualCrazyflieServer, BindFailureIsAClearError) {
  VirtualCrazyflieServer first(Loopback(0));
  ASSERT_TRUE(first.ok()) << first.error();
  VirtualCrazyflieServer second(Loopback(first.port()));
  EXPECT_FALSE(second.ok());
  EXPECT_NE(second.error().find("bind"), std::string::npos) << second.error();
  EXPECT_EQ(second.port(), 0);
  // Its vehicle still steps (the simulator need not special-case it).
  EXPECT_EQ(second.Step(0).stage, Stage::kIdle);

  // An address this machine does not have (TEST-NET-1).
  VirtualCrazyflieServer foreign(link::UdpUri{"192.0.2.1", 0});
  EXPECT_FALSE(foreign.ok());
  EXPECT_NE(foreign.error().find("bind"), std::string::npos) << foreign.error();
}

TEST(VirtualCrazyflieServer, StartsAndStopsCleanly) {
  for (int i = 0; i < 20; ++i) {
    VirtualCrazyflieServer server(Loopback(0));
    ASSERT_TRUE(server.ok()) << server.error();
  }
}

}  // namespace
}  // namespace sblimp::virtual_cf
