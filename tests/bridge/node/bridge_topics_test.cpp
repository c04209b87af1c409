// The bridge's topic seam: what goes up the radio from the agent's and the
// mocap's samples, and what comes back, in SI units and our frames.
#include "sblimp/bridge/bridge_topics.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <variant>

#include "sblimp/crtp/codec.h"
#include "sblimp/crtp/quantize.h"
#include "sblimp/crtp/text.h"

namespace sblimp::bridge {
namespace {

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();

TEST(BridgeTopics, VelocitySetpointBecomesVelocityWorldInDegreesPerSecond) {
  sblimp_VelocitySetpoint in{};
  in.v_WB_W = {0.1, -0.2, 0.05};
  in.yaw_rad = 1.0;  // not carried: the firmware integrates the rate
  in.yaw_rate_radps = 10.0 * M_PI / 180.0;
  const auto m = ToVelocityWorld(in);
  ASSERT_TRUE(m);
  // Byte for byte what cflib's send_velocity_world_setpoint(0.1, -0.2, 0.05, 10) sends.
  const auto packet = crtp::Encode(*m);
  ASSERT_TRUE(packet);
  EXPECT_EQ(crtp::FormatPacket(packet.value()), "7C | 08cdcccc3dcdcc4cbecdcc4c3d00002041");
  in.v_WB_W.y = kNan;
  EXPECT_FALSE(ToVelocityWorld(in));
  in.v_WB_W.y = 0;
  in.yaw_rate_radps = INFINITY;
  EXPECT_FALSE(ToVelocityWorld(in));
}

TEST(BridgeTopics, FullStateIsQuantizedAsCflibDoes) {
  sblimp_FullStateSetpoint in{};
  in.p_WB = {1.2345, -0.5, 1.0};
  in.v_WB_W = {0.1, 0, 0};
  in.q_WB = {1, 0, 0, 0};
  const auto m = ToFullState(in);
  ASSERT_TRUE(m);
  const auto& f = std::get<crtp::FullState>(*m);
  EXPECT_EQ(f.p_mm[0], 1234);  // truncated toward zero
  EXPECT_EQ(f.p_mm[1], -500);
  EXPECT_EQ(f.v_mm_s[0], 100);
  in.p_WB.x = 40.0;  // 40 000 mm does not fit int16
  EXPECT_FALSE(ToFullState(in));
  in.p_WB.x = kNan;
  EXPECT_FALSE(ToFullState(in));
}

TEST(BridgeTopics, OnlyTrackedFinitePosesGoUp) {
  sblimp_MocapPose in{};
  in.p_WB = {1, 2, 0.5};
  in.q_WB = {1, 0, 0, 0};
  in.tracking_valid = true;
  const auto m = ToExtPose(in);
  ASSERT_TRUE(m);
  const auto& e = std::get<crtp::ExtPose>(*m);
  EXPECT_FLOAT_EQ(e.x_m, 1);
  EXPECT_FLOAT_EQ(e.qw, 1);
  const auto packed = ToPackedPose(in, 0x07);
  ASSERT_TRUE(packed);
  const auto& p = std::get<crtp::PackedExtPose>(*packed);
  ASSERT_EQ(p.items.size(), 1u);
  EXPECT_EQ(p.items[0].id, 0x07);
  EXPECT_EQ(p.items[0].y_mm, 2000);
  in.tracking_valid = false;
  EXPECT_FALSE(ToExtPose(in));
  EXPECT_FALSE(ToPackedPose(in, 1));
  in.tracking_valid = true;
  in.q_WB.x = kNan;
  EXPECT_FALSE(ToExtPose(in));
}

TEST(BridgeTopics, ImuLogBecomesSiUnits) {
  connection::ImuSample s;
  s.accel_g = {0, 0, 1};
  s.gyro_dps = {180, 0, -90};
  sblimp_Imu out{};
  ToImu(3, 1234, s, &out);
  EXPECT_EQ(out.vehicle_id, 3);
  EXPECT_EQ(out.header.stamp_ns, 1234);
  EXPECT_DOUBLE_EQ(out.accel_B.z, 9.80665);
  EXPECT_NEAR(out.gyro_B.x, M_PI, 1e-6);
  EXPECT_NEAR(out.gyro_B.z, -M_PI / 2, 1e-6);
}

TEST(BridgeTopics, OnboardEstimateReordersTheQuaternion) {
  connection::EstimateSample s;
  s.firmware_ms = 70000;
  s.p_m = {1, 2, 3};
  s.q_xyzw = {0.1f, 0.2f, 0.3f, 0.9f};
  const float gyro[3] = {0, 0, 57.29578f};
  sblimp_OnboardEstimate out{};
  ToOnboardEstimate(2, 5, s, gyro, &out);
  EXPECT_EQ(out.firmware_time_ms, 70000u);
  EXPECT_FLOAT_EQ(static_cast<float>(out.q_WB.w), 0.9f);
  EXPECT_FLOAT_EQ(static_cast<float>(out.q_WB.x), 0.1f);
  EXPECT_NEAR(out.w_WB_B.z, 1.0, 1e-5);
}

TEST(BridgeTopics, StateOfChargeFollowsTheFirmwareCurve) {
  EXPECT_EQ(StateOfCharge(2.9), 0);
  EXPECT_EQ(StateOfCharge(kNan), 0);
  EXPECT_EQ(StateOfCharge(4.25), 1);
  EXPECT_NEAR(StateOfCharge(3.89), 0.4, 1e-12);
  EXPECT_NEAR(StateOfCharge(3.905), 0.45, 1e-9);
  double last = 0;
  for (double v = 3.0; v <= 4.2; v += 0.01) {
    EXPECT_GE(StateOfCharge(v), last);
    last = StateOfCharge(v);
  }
}

TEST(BridgeTopics, LinkStatusReportsAckRateAndLatency) {
  connection::Status s;
  s.state = connection::State::kConnected;
  s.uri = "radio://0/80/2M/E7E7E7E701";
  s.link.ack_rate = 0.93;
  s.link.retries = 12;
  s.link.rtt_s = 0.004;
  s.link.ack_source = connection::AckSource::kRadioAcks;
  s.link.tx_packets_per_s = 120;
  s.link.rx_packets_per_s = 140;
  s.counters.decode_errors = 3;
  sblimp_LinkStatus out{};
  ToLinkStatus(1, 9, s, &out);
  EXPECT_TRUE(out.link_up);
  EXPECT_TRUE(out.radio_acks);
  EXPECT_EQ(out.tx_packets_per_s, 120);
  EXPECT_EQ(out.rx_packets_per_s, 140);
  EXPECT_EQ(out.decode_errors, 3u);
  EXPECT_DOUBLE_EQ(out.ack_rate, 0.93);
  EXPECT_EQ(out.retries, 12u);
  EXPECT_DOUBLE_EQ(out.latency_s, 0.004);
  EXPECT_STREQ(out.uri, "radio://0/80/2M/E7E7E7E701");
  s.state = connection::State::kLost;
  ToLinkStatus(1, 9, s, &out);
  EXPECT_FALSE(out.link_up);
  EXPECT_EQ(out.ack_rate, 0);
  // UDP with a peer that does not echo: not measurable, said as -1, not 1.
  s.state = connection::State::kConnected;
  s.link.ack_rate = -1;
  s.link.ack_source = connection::AckSource::kNone;
  s.link.rtt_s = -1;
  s.link.echo_rtt_s = 0.0007;
  ToLinkStatus(1, 9, s, &out);
  EXPECT_EQ(out.ack_rate, -1);
  EXPECT_FALSE(out.radio_acks);
  EXPECT_DOUBLE_EQ(out.latency_s, 0.0007);
  s.uri = std::string(300, 'x');  // longer than the IDL bound: truncated, terminated
  ToLinkStatus(1, 9, s, &out);
  EXPECT_EQ(std::string(out.uri).size(), sizeof out.uri - 1);
}

TEST(BridgeTopics, ClockOffsetTakesTheLeastDelayedPoseAndFollowsDrift) {
  ClockOffset c;
  EXPECT_FALSE(c.known());
  EXPECT_EQ(c.ToSwarm(100), 100);  // CLOCK_REALTIME until a pose
  // Sim time 5 s arriving at local 1000 s, with 2 ms and then 1 ms delay.
  c.Observe(5'000'000'000, 1000'002'000'000);
  c.Observe(5'010'000'000, 1000'011'000'000);
  EXPECT_EQ(c.offset_ns(), 5'010'000'000 - 1000'011'000'000);
  // A later, more delayed pose only nudges it.
  const std::int64_t before = c.offset_ns();
  c.Observe(5'020'000'000, 1000'031'000'000);
  EXPECT_LT(c.offset_ns(), before);
  EXPECT_GT(c.offset_ns(), before - 1'000'000);
}

}  // namespace
}  // namespace sblimp::bridge
