// The bridge's Connection (cflib's connect sequence: probe, TOCs, param
// writes, log blocks) against the virtual Crazyflie server over loopback
// UDP: what sblimp-sim's software-in-the-loop runs do.

#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include "sblimp/connection/connection.h"
#include "sblimp/virtual_cf/server.h"
#include "test_util.h"

namespace sblimp::virtual_cf {
namespace {

using namespace test;  // NOLINT

TEST(VirtualCrazyflieConnection, BridgeConnectsWritesParamsAndReceivesTelemetry) {
  VirtualCrazyflieServer server({"127.0.0.1", 0});
  ASSERT_TRUE(server.ok()) << server.error();
  connection::ConnectionOptions o;
  o.controller = 2;
  o.toc_cache = false;
  o.param_writes = {{"sblimp.kv", 0.2}};
  connection::Connection c(o, connection::Connection::FactoryFor(
                                  link::LinkUri{link::UdpUri{"127.0.0.1", server.port()}}));
  int estimates = 0, batteries = 0;
  float z_m = 0;
  c.set_estimate_callback([&](const connection::EstimateSample& s) {
    ++estimates;
    z_m = s.p_m[2];
  });
  c.set_battery_callback([&](const connection::BatterySample&) { ++batteries; });

  // One clock for the world and the bridge: steady time since the start.
  const auto t0 = std::chrono::steady_clock::now();
  auto now = [&] {
    return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now() -
                                                                t0)
        .count();
  };
  std::int64_t next_tick_ns = 0, connected_ns = -1;
  while (now() < 10 * kS && (connected_ns < 0 || now() < connected_ns + 1500 * kMs)) {
    const std::int64_t t = now();
    if (t >= next_tick_ns) {
      server.OnImu(Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, 9.81), t);
      (void)server.Step(t);
      next_tick_ns = t + 2 * kMs;
    }
    c.Poll(t);
    if (c.state() == connection::State::kConnected) {
      if (connected_ns < 0) {
        connected_ns = t;
        EXPECT_TRUE(c.SendSetpoint(crtp::VelocityWorld{0, 0, 0, 0}, t, 5 * kS));
      }
      EXPECT_TRUE(c.SendNow(crtp::ExtPose{0, 0, 1.25f, 0, 0, 0, 1}));
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  ASSERT_GE(connected_ns, 0) << c.status().reason;
  const auto st = c.status();
  EXPECT_EQ(st.protocol_version, 12);
  EXPECT_EQ(st.blocks_active, 4);
  EXPECT_TRUE(st.warnings.empty()) << st.warnings.front();
  EXPECT_GT(estimates, 10);
  EXPECT_GT(batteries, 0);
  EXPECT_NEAR(z_m, 1.25f, 0.01f);
  const auto vc = server.counters();
  EXPECT_EQ(vc.rejected, 0u);
  EXPECT_EQ(vc.stage, Stage::kFlying);
  server.With([](const VirtualCrazyflie& v) {
    EXPECT_EQ(v.ParamValueOf(FindParam("stabilizer", "controller")), 2);
    EXPECT_NEAR(v.believed().gains.k_vxy_Nspm, 0.2, 1e-6);
  });
}

// Over UDP there are no acks: the link quality is the share of null packets
// the peer echoes (CrazySim's plugin does; this server when asked to), and
// -1, "not measurable", when the peer does not echo. Never a made-up 1.000.
connection::Status RunConnected(VirtualCrazyflieServer& server, std::int64_t for_ns) {
  connection::ConnectionOptions o;
  o.toc_cache = false;
  o.log_imu = o.log_battery = false;
  connection::Connection c(o, connection::Connection::FactoryFor(
                                  link::LinkUri{link::UdpUri{"127.0.0.1", server.port()}}));
  const auto t0 = std::chrono::steady_clock::now();
  auto now = [&] {
    return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now() -
                                                                t0)
        .count();
  };
  std::int64_t connected_ns = -1;
  while (now() < 20 * kS && (connected_ns < 0 || now() < connected_ns + for_ns)) {
    const std::int64_t t = now();
    (void)server.Step(t);
    c.Poll(t);
    if (connected_ns < 0 && c.state() == connection::State::kConnected) {
      connected_ns = t;
      // Keep it busy: a setpoint re-sent every 100 ms leaves no idle time
      // for keepalives, so only the echo probes measure the link.
      EXPECT_TRUE(c.SendSetpoint(crtp::VelocityWorld{0, 0, 0, 0}, t, 60 * kS));
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  EXPECT_GE(connected_ns, 0) << c.status().reason;
  return c.status();
}

TEST(VirtualCrazyflieConnection, UdpLinkQualityIsTheNullEchoShare) {
  VirtualCrazyflieServer echoing({"127.0.0.1", 0}, VirtualCrazyflieParams{}, true);
  ASSERT_TRUE(echoing.ok()) << echoing.error();
  const connection::Status st = RunConnected(echoing, 3 * kS);
  EXPECT_EQ(st.link.ack_source, connection::AckSource::kNullEchoes);
  EXPECT_GE(st.link.ack_rate, 0.5);  // loopback loses nothing; a busy machine may skew a window
  EXPECT_LE(st.link.ack_rate, 1.0);
  EXPECT_GE(st.link.echo_rtt_s, 0.0);
  EXPECT_GT(st.link.tx_packets_per_s, 5.0);  // 10 setpoints/s at least
  EXPECT_GT(st.counters.echo_probes, 2u);
  EXPECT_EQ(st.link.counters.acked, 0u);
}

TEST(VirtualCrazyflieConnection, UdpLinkQualityIsUnknownWhenThePeerDoesNotEcho) {
  VirtualCrazyflieServer silent({"127.0.0.1", 0});
  ASSERT_TRUE(silent.ok()) << silent.error();
  const connection::Status st = RunConnected(silent, 3 * kS);
  EXPECT_EQ(st.link.ack_source, connection::AckSource::kNone);
  EXPECT_EQ(st.link.ack_rate, -1.0);
  EXPECT_GT(st.link.rx_packets_per_s, 5.0);  // the estimate blocks stream
}

}  // namespace
}  // namespace sblimp::virtual_cf
