// What the firmware does with a blimp, written once (onboard.h): the
// command watchdog's stages at their exact boundaries in sim time,
// recovery, the latched lock and rejected input; the hover thrust, in
// closed form and through the controller, held equal; the lift
// feedforward's sign. And the rotors as a physical system (motors.h).
#include "sblimp/core/onboard.h"
#include "sblimp/core/motors.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>

namespace sblimp::core {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr std::int64_t kMs = 1'000'000;

const Eigen::Vector4d kCmd(0.02, 0.03, 0.04, 0.05);

struct Probe {
  WatchdogStage stage;
  Eigen::Vector4d rotor_N;
};

Probe At(CommandWatchdog* w, std::int64_t t_ns) {
  Probe p{};
  EXPECT_TRUE(w->Update(t_ns, &p.rotor_N).ok());
  p.stage = w->stage();
  return p;
}

TEST(Watchdog, HoverThrustFromParameters) {
  VehicleParams v;  // m 0.06 kg, f_b 0.55 N, eta 45 deg
  const double expected = (0.06 * 9.81 - 0.55) / (4 * std::cos(core::kPi / 4));
  EXPECT_NEAR(LevelHoverThrust_N(v), expected, 1e-15);
  EXPECT_NEAR(LevelHoverThrust_N(v), 0.013647, 1e-6);
  v.buoyancy.f_b_N = 0.7;  // the balloon alone lifts it: clamp at u_min
  EXPECT_EQ(LevelHoverThrust_N(v), 0.0);
  v.buoyancy.f_b_N = 0.0;  // too heavy: clamp at u_max
  EXPECT_EQ(LevelHoverThrust_N(v), 0.15);
}

TEST(Watchdog, NothingConnectedMeansRotorsOff) {
  CommandWatchdog w(WatchdogParams{}, VehicleParams{});
  const Probe p = At(&w, 5'000 * kMs);
  EXPECT_EQ(p.stage, WatchdogStage::kIdle);
  EXPECT_EQ(p.rotor_N, Eigen::Vector4d::Zero());
}

TEST(Watchdog, StagesAtExactBoundaries) {
  CommandWatchdog w(WatchdogParams{}, VehicleParams{});
  const std::int64_t t0 = 3 * kMs;  // the command arrives at 3 ms
  ASSERT_TRUE(w.OnCommand(t0, kCmd).ok());
  const Eigen::Vector4d hover = Eigen::Vector4d::Constant(w.hover_thrust_N());

  Probe p = At(&w, t0);
  EXPECT_EQ(p.stage, WatchdogStage::kCommanded);
  EXPECT_EQ(p.rotor_N, kCmd);
  p = At(&w, t0 + 499 * kMs);
  EXPECT_EQ(p.stage, WatchdogStage::kCommanded);
  EXPECT_EQ(p.rotor_N, kCmd);
  p = At(&w, t0 + 500 * kMs - 1);
  EXPECT_EQ(p.stage, WatchdogStage::kCommanded);
  p = At(&w, t0 + 500 * kMs);
  EXPECT_EQ(p.stage, WatchdogStage::kLevelHover);
  EXPECT_EQ(p.rotor_N, hover);
  p = At(&w, t0 + 1999 * kMs);
  EXPECT_EQ(p.stage, WatchdogStage::kLevelHover);
  EXPECT_EQ(p.rotor_N, hover);
  p = At(&w, t0 + 2000 * kMs - 1);
  EXPECT_EQ(p.stage, WatchdogStage::kLevelHover);
  p = At(&w, t0 + 2000 * kMs);
  EXPECT_EQ(p.stage, WatchdogStage::kLocked);
  EXPECT_EQ(p.rotor_N, Eigen::Vector4d::Zero());
  p = At(&w, t0 + 60'000 * kMs);
  EXPECT_EQ(p.stage, WatchdogStage::kLocked);
}

TEST(Watchdog, EveryMillisecondStepAgreesWithTheBoundaries) {
  CommandWatchdog w(WatchdogParams{}, VehicleParams{});
  ASSERT_TRUE(w.OnCommand(0, kCmd).ok());
  for (std::int64_t ms = 0; ms <= 2500; ++ms) {
    const Probe p = At(&w, ms * kMs);
    const WatchdogStage expected = ms < 500    ? WatchdogStage::kCommanded
                                   : ms < 2000 ? WatchdogStage::kLevelHover
                                               : WatchdogStage::kLocked;
    ASSERT_EQ(p.stage, expected) << ms << " ms";
  }
}

TEST(Watchdog, FreshCommandRestoresFromLevelHover) {
  CommandWatchdog w(WatchdogParams{}, VehicleParams{});
  ASSERT_TRUE(w.OnCommand(0, kCmd).ok());
  EXPECT_EQ(At(&w, 1500 * kMs).stage, WatchdogStage::kLevelHover);
  const Eigen::Vector4d next(0.1, 0.1, 0.1, 0.1);
  ASSERT_TRUE(w.OnCommand(1500 * kMs, next).ok());
  Probe p = At(&w, 1500 * kMs);
  EXPECT_EQ(p.stage, WatchdogStage::kCommanded);
  EXPECT_EQ(p.rotor_N, next);
  // The ages restart from the fresh command.
  EXPECT_EQ(At(&w, 1999 * kMs).stage, WatchdogStage::kCommanded);
  EXPECT_EQ(At(&w, 2000 * kMs).stage, WatchdogStage::kLevelHover);
  EXPECT_EQ(At(&w, 3499 * kMs).stage, WatchdogStage::kLevelHover);
  EXPECT_EQ(At(&w, 3500 * kMs).stage, WatchdogStage::kLocked);
}

TEST(Watchdog, LockedStaysStoppedUntilReset) {
  CommandWatchdog w(WatchdogParams{}, VehicleParams{});
  ASSERT_TRUE(w.OnCommand(0, kCmd).ok());
  EXPECT_EQ(At(&w, 2000 * kMs).stage, WatchdogStage::kLocked);
  ASSERT_TRUE(w.OnCommand(2100 * kMs, kCmd).ok());  // refused, as the firmware's lock
  EXPECT_EQ(w.refused_while_locked(), 1);
  Probe p = At(&w, 2100 * kMs);
  EXPECT_EQ(p.stage, WatchdogStage::kLocked);
  EXPECT_EQ(p.rotor_N, Eigen::Vector4d::Zero());
  w.Reset();  // the reboot
  EXPECT_EQ(w.stage(), WatchdogStage::kIdle);
  ASSERT_TRUE(w.OnCommand(2200 * kMs, kCmd).ok());
  p = At(&w, 2200 * kMs);
  EXPECT_EQ(p.stage, WatchdogStage::kCommanded);
  EXPECT_EQ(p.rotor_N, kCmd);
}

TEST(Watchdog, LockIsLatchedEvenWithoutUpdatesDuringTheSilence) {
  CommandWatchdog w(WatchdogParams{}, VehicleParams{});
  ASSERT_TRUE(w.OnCommand(0, kCmd).ok());
  // No Update for 2 s: the next command finds the vehicle locked.
  ASSERT_TRUE(w.OnCommand(2000 * kMs, kCmd).ok());
  EXPECT_EQ(w.stage(), WatchdogStage::kLocked);
  EXPECT_EQ(At(&w, 2000 * kMs).rotor_N, Eigen::Vector4d::Zero());
}

TEST(Watchdog, NonFiniteCommandIsRejectedAndTheLastOneStays) {
  CommandWatchdog w(WatchdogParams{}, VehicleParams{});
  ASSERT_TRUE(w.OnCommand(0, kCmd).ok());
  const auto s = w.OnCommand(400 * kMs, Eigen::Vector4d(0.1, kNaN, 0.1, 0.1));
  EXPECT_FALSE(s.ok());
  EXPECT_STREQ(s.field(), "thrust_N");
  const auto inf = w.OnCommand(400 * kMs, Eigen::Vector4d::Constant(
                                              std::numeric_limits<double>::infinity()));
  EXPECT_STREQ(inf.field(), "thrust_N");
  // The rejected command did not refresh the age.
  Probe p = At(&w, 499 * kMs);
  EXPECT_EQ(p.rotor_N, kCmd);
  EXPECT_EQ(At(&w, 500 * kMs).stage, WatchdogStage::kLevelHover);
}

TEST(Watchdog, TimeGoingBackwardsIsRejected) {
  CommandWatchdog w(WatchdogParams{}, VehicleParams{});
  ASSERT_TRUE(w.OnCommand(100 * kMs, kCmd).ok());
  Eigen::Vector4d u;
  EXPECT_STREQ(w.Update(99 * kMs, &u).field(), "now_ns");
  EXPECT_STREQ(w.OnCommand(50 * kMs, kCmd).field(), "now_ns");
}

TEST(Watchdog, ValidateNamesEachBadField) {
  EXPECT_TRUE(WatchdogParams{}.Validate().ok());
  WatchdogParams p;
  p.level_after_ns = 0;
  EXPECT_STREQ(p.Validate().field(), "level_after_ns");
  p.level_after_ns = -5;
  EXPECT_STREQ(p.Validate().field(), "level_after_ns");
  p = {};
  p.stop_after_ns = p.level_after_ns;
  EXPECT_STREQ(p.Validate().field(), "stop_after_ns");
  EXPECT_THROW(CommandWatchdog(p, VehicleParams{}), std::invalid_argument);
  VehicleParams bad;
  bad.body.mass_kg = kNaN;
  EXPECT_THROW(CommandWatchdog(WatchdogParams{}, bad), std::invalid_argument);
}

TEST(Watchdog, ThresholdsAreParameters) {
  WatchdogParams p;
  p.level_after_ns = 100 * kMs;
  p.stop_after_ns = 300 * kMs;
  CommandWatchdog w(p, VehicleParams{});
  ASSERT_TRUE(w.OnCommand(0, kCmd).ok());
  EXPECT_EQ(At(&w, 99 * kMs).stage, WatchdogStage::kCommanded);
  EXPECT_EQ(At(&w, 100 * kMs).stage, WatchdogStage::kLevelHover);
  EXPECT_EQ(At(&w, 300 * kMs).stage, WatchdogStage::kLocked);
  EXPECT_STREQ(ToString(WatchdogStage::kLocked), "locked");
}

TEST(Watchdog, StageForAgeAtItsExactBoundaries) {
  const WatchdogParams p;  // 500 ms, 2000 ms
  EXPECT_EQ(StageForAge(-1 * kMs, p), WatchdogStage::kCommanded);  // valid until later
  EXPECT_EQ(StageForAge(p.level_after_ns - 1, p), WatchdogStage::kCommanded);
  EXPECT_EQ(StageForAge(p.level_after_ns, p), WatchdogStage::kLevelHover);
  EXPECT_EQ(StageForAge(p.stop_after_ns - 1, p), WatchdogStage::kLevelHover);
  EXPECT_EQ(StageForAge(p.stop_after_ns, p), WatchdogStage::kLocked);
}

// The world's level hover is the closed form; the flight computer and the
// virtual Crazyflie hold level through the controller. They are one thrust,
// at every yaw and for vehicles light and heavy.
TEST(Hover, TheClosedFormAndTheControllersLevelHoldAgree) {
  for (const double f_b_N : {0.45, 0.55, 0.58}) {
    VehicleParams v;
    v.buoyancy.f_b_N = f_b_N;
    const VelocityController inner(v);
    for (const double yaw_rad : {0.0, 0.7, -2.5}) {
      Eigen::Vector4d u;
      ASSERT_TRUE(HoldLevel(inner, yaw_rad, 0.0, &u));
      for (int i = 0; i < 4; ++i)
        EXPECT_NEAR(u[i], LevelHoverThrust_N(v), 1e-12) << "f_b " << f_b_N << " yaw " << yaw_rad;
    }
  }
}

// More lift than believed (a positive correction) must push down: the
// thrust drops by the correction shared over four tilted rotors.
TEST(Hover, TheLiftFeedforwardCancelsTheObserversCorrection) {
  const VehicleParams v;
  const VelocityController inner(v);
  const double correction_N = 0.004;
  EXPECT_DOUBLE_EQ(LiftFeedforward_mps2(correction_N, v.body.mass_kg), -correction_N / 0.06);
  Eigen::Vector4d plain, lighter;
  ASSERT_TRUE(HoldLevel(inner, 0.0, 0.0, &plain));
  ASSERT_TRUE(HoldLevel(inner, 0.0, LiftFeedforward_mps2(correction_N, v.body.mass_kg), &lighter));
  const double cos_eta = std::cos(v.geometry.eta_deg * kDegToRad);
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(plain[i] - lighter[i], correction_N / (4 * cos_eta), 1e-12);
}

TEST(Hover, ARefusedHoldGivesZeroThrust) {
  const VelocityController inner{VehicleParams{}};
  Eigen::Vector4d u = Eigen::Vector4d::Constant(1.0);
  EXPECT_FALSE(HoldLevel(inner, kNaN, 0.0, &u));
  EXPECT_EQ(u, Eigen::Vector4d::Zero());
}

TEST(Motors, TheLagApproachesTheClampedCommandAndAFastOneReachesIt) {
  VehicleRotors r;  // [0, 0.15] N, tau 30 ms
  const Eigen::Vector4d thrust(0.01, 0.01, 0.01, 0.01), cmd(0.2, -0.1, 0.05, 0.01);
  EXPECT_EQ(ClampToRotorLimits(r, cmd), Eigen::Vector4d(0.15, 0.0, 0.05, 0.01));
  const Eigen::Vector4d rate = MotorLagRate_Nps(r, thrust, cmd);
  EXPECT_NEAR(rate[0], (0.15 - 0.01) / 0.03, 1e-12);
  EXPECT_NEAR(rate[1], (0.0 - 0.01) / 0.03, 1e-12);
  EXPECT_EQ(rate[3], 0.0);
  const Eigen::Vector4d next = EulerStepMotorLag_N(r, thrust, cmd, 1e-3);
  EXPECT_NEAR(next[0], 0.01 + 1e-3 * (0.15 - 0.01) / 0.03, 1e-15);
  // A step at least as long as the lag lands on the clamped command.
  EXPECT_EQ(EulerStepMotorLag_N(r, thrust, cmd, 0.03), ClampToRotorLimits(r, cmd));
  r.tau_motor_s = 0;  // no lag at all
  EXPECT_EQ(MotorLagRate_Nps(r, thrust, cmd), Eigen::Vector4d::Zero());
  EXPECT_EQ(EulerStepMotorLag_N(r, thrust, cmd, 1e-3), ClampToRotorLimits(r, cmd));
  // The observer's exact gain: 1 - e^-1 after one time constant, 1 without a lag.
  EXPECT_NEAR(MotorLagGain(0.03, 0.03), 1.0 - std::exp(-1.0), 1e-15);
  EXPECT_EQ(MotorLagGain(0.0, 1e-3), 1.0);
}

}  // namespace
}  // namespace sblimp::core
