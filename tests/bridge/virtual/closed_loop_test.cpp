// Closed loop without Bullet: core's rigid-body model is the world, the
// virtual Crazyflie flies it from its IMU and extpose packets, commanded
// over CRTP like a real one.

#include <gtest/gtest.h>

#include <cmath>

#include "sblimp/core/rigid_body_model.h"
#include "test_util.h"

namespace sblimp::virtual_cf {
namespace {

using namespace test;  // NOLINT

constexpr std::int64_t kPhysicsNs = 1 * kMs;   // world step
constexpr std::int64_t kControlNs = 2 * kMs;   // IMU and firmware step, 500 Hz
constexpr std::int64_t kMocapNs = 8 * kMs;     // extpose, 125 Hz
constexpr std::int64_t kCommandNs = 100 * kMs; // setpoints, 10 Hz

class World {
 public:
  explicit World(const core::VehicleParams& v = {}) : model_(v), cf_(Believing(v)) {
    x_.p_W_m = Eigen::Vector3d(0, 0, 1);
  }
  static VirtualCrazyflieParams Believing(const core::VehicleParams& v) {
    VirtualCrazyflieParams p;
    p.believed = v;
    return p;
  }

  /// Runs until t_end_ns, sending `command` every 100 ms; calls
  /// observe(t, state) after every control step.
  template <typename Observe>
  void Run(std::int64_t t_end_ns, const crtp::Message& command, Observe observe) {
    for (; t_ns_ < t_end_ns; t_ns_ += kPhysicsNs) {
      Replies out;
      if (t_ns_ % kControlNs == 0) {
        core::RigidBodyDerivative dx;
        ASSERT_TRUE(model_.Derivative(x_, u_, env_, &dx).ok());
        const Eigen::Vector3d g_W(0, 0, model_.params().body.gravity_mps2);
        // The accelerometer reads the specific force in the body frame.
        cf_.OnImu(x_.w_B_radps, x_.q_WB.conjugate() * (dx.v_dot_mps2 + g_W), t_ns_);
      }
      if (t_ns_ % kMocapNs == 0) {
        const auto& q = x_.q_WB;
        cf_.HandlePacket(
            Up(crtp::ExtPose{static_cast<float>(x_.p_W_m.x()), static_cast<float>(x_.p_W_m.y()),
                             static_cast<float>(x_.p_W_m.z()), static_cast<float>(q.x()),
                             static_cast<float>(q.y()), static_cast<float>(q.z()),
                             static_cast<float>(q.w())}),
            t_ns_, &out);
      }
      if (t_ns_ % kCommandNs == 0) cf_.HandlePacket(Up(command), t_ns_, &out);
      if (t_ns_ % kControlNs == 0) {
        const Actuation a = cf_.Step(t_ns_);
        u_ = a.thrust_N;
        observe(t_ns_, x_, a);
      }
      core::RigidBodyState next;
      ASSERT_TRUE(model_.EulerStep(x_, u_, env_, kPhysicsNs * 1e-9, &next).ok());
      x_ = next;
    }
  }

  VirtualCrazyflie& cf() { return cf_; }

 private:
  core::VehicleModel model_;
  core::Environment env_;
  core::RigidBodyState x_;
  Eigen::Vector4d u_ = Eigen::Vector4d::Zero();
  std::int64_t t_ns_ = 0;
  VirtualCrazyflie cf_;
};

TEST(VirtualCrazyflieClosedLoop, TracksVelocityWorld) {
  World w;
  double max_err = 0, sum_err = 0;
  int n = 0;
  w.Run(8 * kS, crtp::VelocityWorld{0.1f, 0, 0, 0},
        [&](std::int64_t t, const core::RigidBodyState& x, const Actuation& a) {
          EXPECT_EQ(a.stage, Stage::kFlying);
          if (t < 5 * kS) return;
          const double err = (x.v_W_mps - Eigen::Vector3d(0.1, 0, 0)).norm();
          max_err = std::max(max_err, err);
          sum_err += err;
          ++n;
        });
  ASSERT_GT(n, 0);
  // The paper's controller leaves the drag to feedback: K_v/(K_v + D) of
  // the demand, about 9 mm/s short at 0.1 m/s.
  EXPECT_LT(sum_err / n, 0.015);
  EXPECT_LT(max_err, 0.012);
  EXPECT_GE(w.cf().estimator().counters().pose_fused, 990) << "every extpose fused";
  EXPECT_LE(w.cf().counters().control_rejected, 1u) << "at most the step before the first pose";
  EXPECT_EQ(w.cf().counters().pose_rejected, 0u);
  EXPECT_EQ(w.cf().counters().imu_rejected, 0u);
}

TEST(VirtualCrazyflieClosedLoop, HoverHoldsWithFullState) {
  World w;
  const auto hold = crtp::MakeFullState(crtp::FullStateSi{{0, 0, 1}, {}, {}, {0, 0, 0, 1}, {}});
  ASSERT_TRUE(hold.ok());
  double max_dev = 0;
  w.Run(10 * kS, hold.value(),
        [&](std::int64_t t, const core::RigidBodyState& x, const Actuation& a) {
          EXPECT_TRUE(a.armed);
          if (t < 3 * kS) return;
          max_dev = std::max(max_dev, (x.p_W_m - Eigen::Vector3d(0, 0, 1)).norm());
        });
  EXPECT_LT(max_dev, 0.005);
}

TEST(VirtualCrazyflieClosedLoop, YawFollowsTheIntegratedYawRate) {
  // Tangential tilt: enough yaw authority to turn (radial has ~0.2 mN m).
  core::VehicleParams v;
  v.geometry.tilt = core::TiltDirection::kTangential;
  World w(v);
  double unwrapped_rad = 0, last_rad = 0, at_6s_rad = 0;
  w.Run(10 * kS, crtp::VelocityWorld{0, 0, 0, 5.f},
        [&](std::int64_t t, const core::RigidBodyState& x, const Actuation&) {
          if (t == 6 * kS) at_6s_rad = unwrapped_rad;
          const double yaw = core::YawOf(x.q_WB);
          double d = yaw - last_rad;
          if (d > core::kPi) d -= 2 * core::kPi;
          if (d < -core::kPi) d += 2 * core::kPi;
          unwrapped_rad += d;
          last_rad = yaw;
        });
  // The setpoint turns at exactly 5 deg/s; the heading follows it the way
  // and at the pace the yaw PD allows (its slow pole is k_yaw / (k_rate +
  // d_rot), about 7 s, and it lags the ramp by d_rot r / k_yaw, ~25 deg).
  EXPECT_NEAR(w.cf().yaw_setpoint_rad() / core::kDegToRad, 50.0, 0.5);
  EXPECT_GT(unwrapped_rad / core::kDegToRad, 20.0);
  EXPECT_GT((unwrapped_rad - at_6s_rad) / 4.0 / core::kDegToRad, 3.0) << "still turning";
}

TEST(VirtualCrazyflieClosedLoop, SilenceLevelsOutThenLocks) {
  World w;
  // Fly, then stop sending setpoints (a Null packet every 100 ms instead).
  w.Run(2 * kS, crtp::VelocityWorld{0.1f, 0, 0, 0}, [](auto, const auto&, const auto&) {});
  Stage last = Stage::kFlying;
  double v_at_lock = 1;
  w.Run(5 * kS, crtp::NullPacket{},
        [&](std::int64_t t, const core::RigidBodyState& x, const Actuation& a) {
          // The last setpoint went out at 1.9 s.
          if (t >= 2400 * kMs && t < 3890 * kMs) {
            EXPECT_EQ(a.stage, Stage::kLevel) << t;
          }
          if (t >= 3900 * kMs) {
            EXPECT_EQ(a.stage, Stage::kLocked) << t;
          }
          if (last != Stage::kLocked && a.stage == Stage::kLocked) v_at_lock = x.v_W_mps.head<2>().norm();
          last = a.stage;
        });
  EXPECT_EQ(last, Stage::kLocked);
  EXPECT_LT(v_at_lock, 0.05) << "the level stage brings the blimp to rest";
}

}  // namespace
}  // namespace sblimp::virtual_cf
