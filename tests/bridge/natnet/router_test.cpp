// MocapRouter: rigid bodies to vehicles, the frame conversion to W, latency
// stamping on the host clock, and what is counted instead of published
// (unknown bodies, absent vehicles, non-finite and duplicate bodies).
// Frames come from the test-side wire writer through the real decoder, as
// they would from the network.
#include "sblimp/natnet/router.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <memory>
#include <stdexcept>

#include "natnet_writer.h"
#include "sblimp/natnet/decoder.h"
#include "sblimp/natnet/replay.h"

namespace sblimp::natnet {
namespace {

using testing::WireFrame;
using testing::WireRigidBody;

constexpr std::int64_t kReceiptNs = 1'700'000'000'000'000'000;  // some CLOCK_REALTIME
constexpr Version kV41{4, 1, 0, 0};
constexpr double kHalfPi = 1.57079632679489661923;

WireRigidBody Body(std::int32_t id, float x, float y, float z) {
  WireRigidBody b;
  b.id = id;
  b.x = x;
  b.y = y;
  b.z = z;
  b.mean_error = 0.0005f;
  return b;
}

std::unique_ptr<Frame> Decode(const WireFrame& wire) {
  const testing::Written w = testing::WriteFrame(wire, true);
  auto frame = std::make_unique<Frame>();
  const DecodeStatus s = DecodeFrame(w.bytes.data(), w.bytes.size(), kV41, frame.get());
  EXPECT_TRUE(s.ok()) << Describe(s);
  return frame;
}

RouterOptions ZUp() {
  RouterOptions o;
  o.up = UpAxis::kZ;
  return o;
}

TEST(MocapRouter, MapsRigidBodiesToTheirVehicles) {
  // Vehicle 7 is rigid body 3, vehicle 2 is rigid body 12: the map, not the
  // ids, decides.
  MocapRouter router({{3, 7}, {12, 2}}, ZUp());
  WireFrame wire;
  wire.frame_number = 41;
  wire.rigid_bodies = {Body(12, 1, 2, 3), Body(3, -1, 0.5f, 2)};
  const RoutedFrame& out = router.Route(*Decode(wire), kReceiptNs);
  ASSERT_EQ(out.slots.size(), 2u);
  EXPECT_EQ(out.slots[0].vehicle_id, 7);
  EXPECT_EQ(out.slots[0].rigid_body_id, 3);
  ASSERT_TRUE(out.slots[0].present);
  EXPECT_EQ(out.slots[0].p_W_m, Eigen::Vector3d(-1, 0.5, 2));
  EXPECT_EQ(out.slots[1].vehicle_id, 2);
  ASSERT_TRUE(out.slots[1].present);
  EXPECT_EQ(out.slots[1].p_W_m, Eigen::Vector3d(1, 2, 3));
  EXPECT_TRUE(out.slots[1].tracking_valid);
  EXPECT_DOUBLE_EQ(out.slots[1].marker_error_m, static_cast<double>(0.0005f));
  EXPECT_EQ(out.frame_number, 41u);
  EXPECT_EQ(out.index, 0u);
  EXPECT_EQ(router.vehicle_counters()[0].poses, 1u);
  EXPECT_EQ(router.counters().unknown_bodies, 0u);
}

TEST(MocapRouter, ConvertsAYUpStreamToZUpWorld) {
  RouterOptions o;  // Motive's default: y up
  MocapRouter router({{1, 1}}, o);
  WireFrame wire;
  WireRigidBody b = Body(1, 0.5f, 1.0f, 3.0f);  // 1 m above the floor in M
  // Turned +90 deg about the mocap up axis (y): a yaw of +90 deg in W.
  const float h = static_cast<float>(std::sqrt(0.5));
  b.qx = 0;
  b.qy = h;
  b.qz = 0;
  b.qw = h;
  wire.rigid_bodies = {b};
  const RoutedFrame& out = router.Route(*Decode(wire), kReceiptNs);
  ASSERT_TRUE(out.slots[0].present);
  // x_W = x_M, y_W = -z_M, z_W = y_M.
  EXPECT_EQ(out.slots[0].p_W_m, Eigen::Vector3d(0.5, -3.0, 1.0));
  const Eigen::Matrix3d R = out.slots[0].q_WB.toRotationMatrix();
  EXPECT_NEAR(std::atan2(R(1, 0), R(0, 0)), kHalfPi, 1e-6);
  EXPECT_NEAR((R * Eigen::Vector3d::UnitZ() - Eigen::Vector3d::UnitZ()).norm(), 0.0, 1e-6);
}

TEST(MocapRouter, StampsReceiptAndSubtractsTheMeasuredSystemLatency) {
  RouterOptions o = ZUp();
  o.clock_frequency_hz = 1'000'000;  // 1 tick = 1 us
  MocapRouter router({{1, 1}}, o);
  WireFrame wire;
  wire.rigid_bodies = {Body(1, 0, 0, 1)};
  wire.mid_exposure = 1000;
  wire.data_received = 5000;
  wire.transmit = 7500;  // system 6.5 ms, software 2.5 ms
  const RoutedFrame& out = router.Route(*Decode(wire), kReceiptNs);
  EXPECT_EQ(out.stamp_ns, kReceiptNs);
  EXPECT_EQ(out.latency_source, LatencySource::kSystem);
  EXPECT_EQ(out.latency_ns, 6'500'000);
  EXPECT_EQ(out.capture_ns, kReceiptNs - 6'500'000);
}

TEST(MocapRouter, UsesTheSoftwareLatencyWithoutMidExposure) {
  RouterOptions o = ZUp();
  o.clock_frequency_hz = 1'000'000;
  MocapRouter router({{1, 1}}, o);
  WireFrame wire;
  wire.rigid_bodies = {Body(1, 0, 0, 1)};
  wire.mid_exposure = 0;  // USB cameras, playback
  wire.data_received = 5000;
  wire.transmit = 7500;
  const RoutedFrame& out = router.Route(*Decode(wire), kReceiptNs);
  EXPECT_EQ(out.latency_source, LatencySource::kSoftware);
  EXPECT_EQ(out.capture_ns, kReceiptNs - 2'500'000);
}

TEST(MocapRouter, FallsBackToTheDefaultLatency) {
  RouterOptions o = ZUp();
  o.default_latency_ns = 12'000'000;
  MocapRouter router({{1, 1}}, o);
  WireFrame wire;
  wire.rigid_bodies = {Body(1, 0, 0, 1)};
  wire.mid_exposure = 1000;
  wire.data_received = 5000;
  wire.transmit = 7500;
  // No server clock: ticks mean nothing.
  const RoutedFrame& a = router.Route(*Decode(wire), kReceiptNs);
  EXPECT_EQ(a.latency_source, LatencySource::kDefault);
  EXPECT_EQ(a.capture_ns, kReceiptNs - 12'000'000);
  // A clock, but a latency of 7.5 s: not believed.
  router.set_clock_frequency_hz(1000);
  const RoutedFrame& b = router.Route(*Decode(wire), kReceiptNs + 10'000'000);
  EXPECT_EQ(b.latency_source, LatencySource::kDefault);
  EXPECT_EQ(b.latency_ns, 12'000'000);
  EXPECT_EQ(router.counters().latency_implausible, 1u);
  EXPECT_EQ(router.counters().latency_default, 2u);
}

TEST(MocapRouter, KeepsStampsIncreasingWhenTheHostClockStepsBack) {
  MocapRouter router({{1, 1}}, ZUp());
  WireFrame wire;
  wire.rigid_bodies = {Body(1, 0, 0, 1)};
  const auto frame = Decode(wire);
  EXPECT_EQ(router.Route(*frame, kReceiptNs).stamp_ns, kReceiptNs);
  EXPECT_EQ(router.Route(*frame, kReceiptNs - 5'000'000).stamp_ns, kReceiptNs + 1);
  EXPECT_EQ(router.counters().clock_steps_back, 1u);
  EXPECT_EQ(router.Route(*frame, kReceiptNs + 9).index, 2u);
}

TEST(MocapRouter, PeriodFromTheFrameTimestamps) {
  RouterOptions o = ZUp();
  o.default_period_ns = 4'000'000;
  MocapRouter router({{1, 1}}, o);
  WireFrame wire;
  wire.rigid_bodies = {Body(1, 0, 0, 1)};
  wire.timestamp_s = 10.0;
  EXPECT_EQ(router.Route(*Decode(wire), kReceiptNs).period_ns, 4'000'000);  // first: default
  wire.timestamp_s = 10.01;
  EXPECT_NEAR(static_cast<double>(router.Route(*Decode(wire), kReceiptNs + 1).period_ns), 1e7, 2);
  wire.timestamp_s = 9.0;  // Motive restarted: no period from that
  EXPECT_EQ(router.Route(*Decode(wire), kReceiptNs + 2).period_ns, 4'000'000);
}

TEST(MocapRouter, CountsUnknownBodiesAndMissingVehicles) {
  MocapRouter router({{1, 1}, {2, 2}}, ZUp());
  WireFrame wire;
  wire.rigid_bodies = {Body(1, 0, 0, 1), Body(99, 0, 0, 1), Body(100, 0, 0, 1)};
  const RoutedFrame& out = router.Route(*Decode(wire), kReceiptNs);
  EXPECT_TRUE(out.slots[0].present);
  EXPECT_FALSE(out.slots[1].present);
  EXPECT_EQ(router.counters().unknown_bodies, 2u);
  EXPECT_EQ(router.vehicle_counters()[1].missing, 1u);
  EXPECT_EQ(router.vehicle_counters()[0].missing, 0u);
  // An empty frame: nothing connected, every vehicle missing, no error.
  const RoutedFrame& empty = router.Route(*Decode(WireFrame{}), kReceiptNs + 1);
  EXPECT_FALSE(empty.slots[0].present);
  EXPECT_EQ(router.vehicle_counters()[0].missing, 1u);
  EXPECT_EQ(router.vehicle_counters()[1].missing, 2u);
  EXPECT_EQ(router.counters().frames, 2u);
}

TEST(MocapRouter, PublishesUntrackedBodiesFlaggedInvalid) {
  MocapRouter router({{1, 1}}, ZUp());
  WireFrame wire;
  WireRigidBody b = Body(1, 0, 0, 1);
  b.params = 0;  // Motive lost it
  wire.rigid_bodies = {b};
  const RoutedFrame& out = router.Route(*Decode(wire), kReceiptNs);
  ASSERT_TRUE(out.slots[0].present);
  EXPECT_FALSE(out.slots[0].tracking_valid);
  EXPECT_EQ(router.vehicle_counters()[0].untracked, 1u);
}

TEST(MocapRouter, RejectsNonFiniteAndNonUnitBodies) {
  MocapRouter router({{1, 1}, {2, 2}, {3, 3}}, ZUp());
  WireFrame wire;
  WireRigidBody nan = Body(1, std::numeric_limits<float>::quiet_NaN(), 0, 1);
  WireRigidBody inf = Body(2, 0, 0, 1);
  inf.mean_error = std::numeric_limits<float>::infinity();
  WireRigidBody skew = Body(3, 0, 0, 1);
  skew.qw = 2;  // |q| = 2: not a rotation
  wire.rigid_bodies = {nan, inf, skew};
  const RoutedFrame& out = router.Route(*Decode(wire), kReceiptNs);
  for (const VehicleSlot& s : out.slots) EXPECT_FALSE(s.present) << s.vehicle_id;
  EXPECT_EQ(router.counters().rejected_non_finite, 2u);
  EXPECT_EQ(router.counters().rejected_not_unit, 1u);
  EXPECT_EQ(router.counters().rejected(), 3u);
  for (const VehicleCounters& v : router.vehicle_counters()) {
    EXPECT_EQ(v.rejected, 1u);
    EXPECT_EQ(v.missing, 0u);  // seen, not absent
    EXPECT_EQ(v.poses, 0u);
  }
}

TEST(MocapRouter, RejectsBothBodiesOfADuplicatedId) {
  MocapRouter router({{1, 1}}, ZUp());
  WireFrame wire;
  wire.rigid_bodies = {Body(1, 0, 0, 1), Body(1, 5, 5, 1)};
  const RoutedFrame& out = router.Route(*Decode(wire), kReceiptNs);
  EXPECT_FALSE(out.slots[0].present);
  EXPECT_EQ(router.counters().rejected_duplicate, 2u);
}

TEST(MocapRouter, RoutesReplayFramesLikeLiveOnes) {
  ReplaySource replay;
  ReplayError e;
  ASSERT_TRUE(ReplaySource::Parse(
      std::string(kReplayCsvHeader) + "\n0,4,1,2,3,1,0,0,0,1\n0.005,4,1,2,3.5,1,0,0,0,0\n", &replay,
      &e))
      << Describe(e);
  MocapRouter router({{4, 9}}, ZUp());
  Frame frame;
  ASSERT_TRUE(replay.GetFrame(1, &frame));
  const RoutedFrame& out = router.Route(frame, kReceiptNs);
  ASSERT_TRUE(out.slots[0].present);
  EXPECT_EQ(out.slots[0].vehicle_id, 9);
  EXPECT_EQ(out.slots[0].p_W_m, Eigen::Vector3d(1, 2, 3.5));
  EXPECT_FALSE(out.slots[0].tracking_valid);
  EXPECT_EQ(out.frame_number, 1u);
}

TEST(MocapRouter, RefusesAMapWithDuplicatesOrNoVehicle) {
  EXPECT_THROW(MocapRouter({}, ZUp()), std::invalid_argument);
  EXPECT_THROW(MocapRouter({{1, 1}, {1, 2}}, ZUp()), std::invalid_argument);
  EXPECT_THROW(MocapRouter({{1, 1}, {2, 1}}, ZUp()), std::invalid_argument);
  RouterOptions bad = ZUp();
  bad.default_latency_ns = -1;
  EXPECT_THROW(MocapRouter({{1, 1}}, bad), std::invalid_argument);
  bad = ZUp();
  bad.default_period_ns = 0;
  EXPECT_THROW(MocapRouter({{1, 1}}, bad), std::invalid_argument);
}

TEST(LatencyStats, NearestRankQuantiles) {
  LatencyStats stats;
  EXPECT_EQ(stats.Quantile(0.5), 0);  // none
  for (int i = 100; i >= 1; --i) stats.Add(i * 1000);
  EXPECT_EQ(stats.count(), 100u);
  EXPECT_EQ(stats.Quantile(0.50), 50'000);
  EXPECT_EQ(stats.Quantile(0.99), 99'000);
  EXPECT_EQ(stats.Quantile(1.0), 100'000);
  EXPECT_EQ(stats.Quantile(0.0), 1'000);
}

}  // namespace
}  // namespace sblimp::natnet
