// The commander watchdog and the stops, in passed-in time (docs/crtp.md
// "Firmware behaviour on silence"): 500 ms -> level and hold, 2 s ->
// locked until a reboot, stop -> off, emergency stop -> latched off.

#include <gtest/gtest.h>

#include "test_util.h"

namespace sblimp::virtual_cf {
namespace {

using namespace test;  // NOLINT

void Send(VirtualCrazyflie* cf, const crtp::Message& m, std::int64_t now_ns) {
  Replies out;
  cf->HandlePacket(Up(m), now_ns, &out);
  EXPECT_TRUE(out.empty());
}

// A vehicle that knows where it is (level at rest at 1 m), IMU to t_ns.
void Localize(VirtualCrazyflie* cf, std::int64_t until_ns) {
  Send(cf, crtp::ExtPose{0, 0, 1, 0, 0, 0, 1}, 0);
  for (std::int64_t t = 0; t <= until_ns; t += 10 * kMs)
    cf->OnImu(Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, 9.81), t);
}

TEST(VirtualCrazyflieWatchdog, IdleUntilTheFirstSetpoint) {
  VirtualCrazyflie cf;
  const Actuation a = cf.Step(0);
  EXPECT_EQ(a.stage, Stage::kIdle);
  EXPECT_FALSE(a.armed);
  EXPECT_EQ(a.thrust_N, Eigen::Vector4d::Zero());
}

TEST(VirtualCrazyflieWatchdog, LevelsAfter500msAndLocksAfter2s) {
  VirtualCrazyflie cf;
  Localize(&cf, 10 * kMs);
  Send(&cf, crtp::VelocityWorld{0.1f, 0, 0, 0}, 0);
  Actuation a = cf.Step(100 * kMs);
  EXPECT_EQ(a.stage, Stage::kFlying);
  EXPECT_TRUE(a.armed);
  EXPECT_GT(a.thrust_N.sum(), 0);
  EXPECT_EQ(cf.Step(499 * kMs).stage, Stage::kFlying);
  a = cf.Step(500 * kMs);
  EXPECT_EQ(a.stage, Stage::kLevel);
  EXPECT_TRUE(a.armed);
  EXPECT_GT(a.thrust_N.sum(), 0) << "holding, not falling";
  EXPECT_EQ(cf.Step(1999 * kMs).stage, Stage::kLevel);
  a = cf.Step(2000 * kMs);
  EXPECT_EQ(a.stage, Stage::kLocked);
  EXPECT_FALSE(a.armed);
  EXPECT_EQ(a.thrust_N, Eigen::Vector4d::Zero());
  // Locked until a reboot: fresh setpoints change nothing.
  Send(&cf, crtp::VelocityWorld{0.1f, 0, 0, 0}, 2100 * kMs);
  EXPECT_EQ(cf.Step(2110 * kMs).stage, Stage::kLocked);
  EXPECT_EQ(cf.counters().stage, Stage::kLocked);
  // A reboot (a new vehicle) flies again.
  VirtualCrazyflie rebooted;
  Send(&rebooted, crtp::VelocityWorld{0.1f, 0, 0, 0}, 0);
  EXPECT_EQ(rebooted.Step(10 * kMs).stage, Stage::kFlying);
}

TEST(VirtualCrazyflieWatchdog, FreshSetpointsLeaveTheLevelStage) {
  VirtualCrazyflie cf;
  Localize(&cf, 10 * kMs);
  Send(&cf, crtp::VelocityWorld{0, 0, 0, 0}, 0);
  EXPECT_EQ(cf.Step(600 * kMs).stage, Stage::kLevel);
  Send(&cf, crtp::VelocityWorld{0, 0, 0, 0}, 700 * kMs);
  EXPECT_EQ(cf.Step(710 * kMs).stage, Stage::kFlying);
}

TEST(VirtualCrazyflieWatchdog, LevelWithoutEstimateGivesHoverThrust) {
  VirtualCrazyflie cf;
  Send(&cf, crtp::VelocityWorld{0, 0, 0, 0}, 0);
  const Actuation a = cf.Step(600 * kMs);
  EXPECT_EQ(a.stage, Stage::kLevel);
  // The rotors carry m g - f_b along world z (45 deg tilt: sum * cos 45).
  const core::VehicleParams v;
  const double lift_needed_N = v.body.mass_kg * v.body.gravity_mps2 - v.buoyancy.f_b_N;
  EXPECT_NEAR(a.thrust_N.sum() * std::cos(v.geometry.eta_deg * core::kDegToRad), lift_needed_N,
              2e-3);
}

TEST(VirtualCrazyflieWatchdog, StopTurnsTheMotorsOffUntilTheNextSetpoint) {
  VirtualCrazyflie cf;
  Localize(&cf, 10 * kMs);
  Send(&cf, crtp::VelocityWorld{0, 0, 0, 0}, 0);
  EXPECT_TRUE(cf.Step(10 * kMs).armed);
  Send(&cf, crtp::Stop{}, 20 * kMs);
  Actuation a = cf.Step(30 * kMs);
  EXPECT_EQ(a.stage, Stage::kStopped);
  EXPECT_FALSE(a.armed);
  EXPECT_EQ(a.thrust_N, Eigen::Vector4d::Zero());
  // Stopped is not flying: silence after it does not lock.
  EXPECT_EQ(cf.Step(3 * kS).stage, Stage::kStopped);
  Send(&cf, crtp::VelocityWorld{0, 0, 0, 0}, 3 * kS);
  EXPECT_EQ(cf.Step(3 * kS + 10 * kMs).stage, Stage::kFlying);
}

TEST(VirtualCrazyflieWatchdog, EmergencyStopLatches) {
  VirtualCrazyflie cf;
  Localize(&cf, 10 * kMs);
  Send(&cf, crtp::VelocityWorld{0, 0, 0, 0}, 0);
  EXPECT_TRUE(cf.Step(10 * kMs).armed);
  Send(&cf, crtp::EmergencyStop{}, 20 * kMs);
  Actuation a = cf.Step(30 * kMs);
  EXPECT_EQ(a.stage, Stage::kEmergencyStop);
  EXPECT_FALSE(a.armed);
  Send(&cf, crtp::VelocityWorld{0, 0, 0, 0}, 40 * kMs);
  EXPECT_EQ(cf.Step(50 * kMs).stage, Stage::kEmergencyStop);
}

TEST(VirtualCrazyflieWatchdog, UnfedEmergencyStopWatchdogStopsTheMotors) {
  VirtualCrazyflie cf;
  Send(&cf, crtp::EmergencyStopWatchdog{}, 0);
  for (std::int64_t t = 0; t < 1000 * kMs; t += 100 * kMs) {
    Send(&cf, crtp::VelocityWorld{0, 0, 0, 0}, t);
    EXPECT_EQ(cf.Step(t + 1 * kMs).stage, Stage::kFlying) << t;
  }
  Send(&cf, crtp::VelocityWorld{0, 0, 0, 0}, 1000 * kMs);
  EXPECT_EQ(cf.Step(1000 * kMs).stage, Stage::kEmergencyStop);
}

TEST(VirtualCrazyflieWatchdog, NotifySetpointStopHandsTheSetpointToTheWatchdog) {
  VirtualCrazyflie cf;
  Send(&cf, crtp::VelocityWorld{0, 0, 0, 0}, 0);
  Send(&cf, crtp::NotifySetpointStop{100}, 50 * kMs);
  EXPECT_EQ(cf.Step(149 * kMs).stage, Stage::kFlying);
  EXPECT_EQ(cf.Step(150 * kMs).stage, Stage::kLevel);
  EXPECT_EQ(cf.Step(1650 * kMs).stage, Stage::kLocked);
}

TEST(VirtualCrazyflieWatchdog, StabilizerStopParamTurnsTheMotorsOff) {
  VirtualCrazyflie cf;
  Send(&cf, crtp::VelocityWorld{0, 0, 0, 0}, 0);
  EXPECT_TRUE(cf.Step(1 * kMs).armed);
  Replies out;
  cf.HandlePacket(Up(crtp::ParamSetByName{N("stabilizer"), N("stop"), crtp::ParamType::kUint8,
                                          crtp::MakeParamUint(crtp::ParamType::kUint8, 1).value()}),
                  2 * kMs, &out);
  EXPECT_EQ(cf.Step(3 * kMs).stage, Stage::kStopped);
}

}  // namespace
}  // namespace sblimp::virtual_cf
