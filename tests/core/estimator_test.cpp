// The pose estimator (error-state EKF + lift observer) against truth from
// core::VehicleModel, measured by the real sensor models of physics/.
//
// Built twice: core_estimator_test (label unit: the fast facts) and, with
// SBLIMP_ESTIMATOR_CONSISTENCY, core_estimator_consistency_test (label
// paper: 30 seeds x 60 s NEES, Release only).
#include "sblimp/core/estimator.h"

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <new>
#include <vector>

#include "sblimp/core/controller.h"
#include "sblimp/core/trajectory.h"
#include "sblimp/physics/random.h"
#include "sblimp/physics/sensors.h"


#include "allocation_counter.h"  // tests/support

namespace sblimp::core {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr std::int64_t kMsNs = 1'000'000;

ImuMeasurement ToCore(const physics::ImuSample& s) {
  return ImuMeasurement{s.stamp_ns, s.gyro_B_radps, s.accel_B_mps2};
}
PoseMeasurement ToCore(const physics::MocapSample& s) {
  return PoseMeasurement{s.capture_ns, s.p_W_m, s.q_WB, s.tracking_valid};
}

// Truth flown by the tracking controller on the true state (explicit
// Euler, 1 ms), sensed by the physics sensor models.
struct Truth {
  Truth(const VehicleParams& p, const TrajectorySpec& spec, const physics::ImuParams& ip,
        const physics::MocapParams& mp, std::uint64_t seed)
      : model(p), controller(p), imu(ip, seed, 1), mocap(mp, seed, 1) {
    EXPECT_TRUE(Trajectory::Create(spec, &trajectory));
    TrajectorySample ref;
    EXPECT_TRUE(trajectory.Sample(0, &ref));
    x.p_W_m = ref.p_W_m;
    x.v_W_mps = ref.v_W_mps;
    x.q_WB = Eigen::AngleAxisd(ref.yaw_rad, Eigen::Vector3d::UnitZ());
    ControlOutput out;
    EXPECT_TRUE(controller.Update(x, ref, &out));
    x.thrust_N = out.u_N;  // start with the rotors spun up
  }

  // One 1 ms step at t_ns: sensors see the truth at t_ns, then it moves.
  void Step() {
    TrajectorySample ref;
    EXPECT_TRUE(trajectory.Sample(static_cast<double>(t_ns) * 1e-9, &ref));
    ControlOutput out;
    EXPECT_TRUE(controller.Update(x, ref, &out));
    u_N = out.u_N;
    RigidBodyDerivative dx;
    EXPECT_TRUE(model.Derivative(x, u_N, Environment{}, &dx));
    physics::ImuSample is;
    EXPECT_TRUE(imu.Update(t_ns, x, dx.v_dot_mps2, &is, &have_imu));
    if (have_imu) imu_sample = ToCore(is);
    physics::MocapSample ms;
    EXPECT_TRUE(mocap.Update(t_ns, x, &ms, &have_pose));
    if (have_pose) pose_sample = ToCore(ms);
    truth_at_sample = x;
    EXPECT_TRUE(model.EulerStep(x, u_N, Environment{}, 1e-3, &x));
    t_ns += kMsNs;
  }

  VehicleModel model;
  TrackingController controller;
  Trajectory trajectory;
  physics::ImuModel imu;
  physics::MocapModel mocap;
  RigidBodyState x;
  RigidBodyState truth_at_sample;  // the truth the samples of the last Step measured
  Eigen::Vector4d u_N = Eigen::Vector4d::Zero();
  std::int64_t t_ns = 0;
  bool have_imu = false, have_pose = false;
  ImuMeasurement imu_sample;
  PoseMeasurement pose_sample;
};

HoverSpec Hover() {
  HoverSpec h;
  h.p_W_m = {0, 0, 1};
  return h;
}

// Runs `seconds` of truth into the estimator; `each` is called after every
// step with (truth, estimator).
template <typename F>
void Fly(Truth* truth, PoseEstimator* est, double seconds, F each) {
  const int steps = static_cast<int>(std::lround(seconds * 1000));
  for (int k = 0; k < steps; ++k) {
    truth->Step();
    if (truth->have_imu) {
      EXPECT_TRUE(est->OnImu(truth->imu_sample));
    }
    if (truth->have_pose) (void)est->OnPose(truth->pose_sample);
    each(*truth, *est);
  }
}
[[maybe_unused]] void Fly(Truth* truth, PoseEstimator* est, double seconds) {
  Fly(truth, est, seconds, [](const Truth&, const PoseEstimator&) {});
}

[[maybe_unused]] double AttitudeError_rad(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  return QuaternionLog(a.conjugate() * b).norm();
}

// Wilson-Hilferty: the p quantile of chi-square with k dof (z the normal
// quantile), accurate to < 0.1 % for k in the hundreds.
[[maybe_unused]] double ChiSquareQuantile(double k, double z) {
  const double h = 2.0 / (9.0 * k);
  return k * std::pow(1.0 - h + z * std::sqrt(h), 3);
}

#ifndef SBLIMP_ESTIMATOR_CONSISTENCY

TEST(EstimatorParams, DefaultsAreValidAndBadFieldsAreNamed) {
  EXPECT_TRUE(EstimatorParams{}.Validate());
  EstimatorParams p;
  p.gate_chi2 = kNaN;
  EXPECT_STREQ(p.Validate().field(), "estimator.gate_chi2");
  p = EstimatorParams{};
  p.mocap_position_noise_m = 0;
  EXPECT_STREQ(p.Validate().field(), "estimator.mocap_position_noise_m");
  p = EstimatorParams{};
  p.ring_capacity = 2;
  EXPECT_STREQ(p.Validate().field(), "estimator.ring_capacity");
  EXPECT_THROW(PoseEstimator(p, VehicleParams{}), std::invalid_argument);
}

TEST(PoseEstimator, UninitialisedHasNoEstimate) {
  PoseEstimator est(EstimatorParams{}, VehicleParams{});
  EstimatorOutput out;
  EXPECT_FALSE(est.Estimate(0, &out));
  EXPECT_EQ(est.StatusAt(0), EstimatorStatus::kUninitialised);
  // IMU alone never initialises.
  EXPECT_TRUE(est.OnImu(ImuMeasurement{1000, {}, {0, 0, 9.81}}));
  EXPECT_FALSE(est.Estimate(2000, &out));
}

TEST(PoseEstimator, StaticHoverConverges) {
  Truth truth(VehicleParams{}, Hover(), physics::ImuParams{}, physics::MocapParams{}, 7);
  PoseEstimator est(EstimatorParams{}, VehicleParams{});
  Fly(&truth, &est, 0.02);  // the first pose: initialised, not yet converged
  EXPECT_EQ(est.StatusAt(truth.t_ns), EstimatorStatus::kConverging);
  Fly(&truth, &est, 0.18);
  Fly(&truth, &est, 9.8);
  EstimatorOutput out;
  ASSERT_TRUE(est.Estimate(truth.t_ns, &out));
  EXPECT_EQ(out.status, EstimatorStatus::kOk);
  EXPECT_LT((out.state.p_W_m - truth.x.p_W_m).norm(), 2e-3);
  EXPECT_LT((out.state.v_W_mps - truth.x.v_W_mps).norm(), 0.01);
  EXPECT_LT(AttitudeError_rad(out.state.q_WB, truth.x.q_WB), 0.2 * kDegToRad);
  EXPECT_GT(est.counters().pose_fused, 1190);
  // The 99.9 % gate drops about one good pose in a thousand.
  EXPECT_LE(est.counters().pose_rejected_gated, 5);
}

TEST(PoseEstimator, EstimatesGyroBias) {
  physics::ImuParams ip;
  ip.initial_gyro_bias_B_radps = {0.02, -0.015, 0.01};
  ip.gyro_bias_walk_radps_per_sqrts = 0;
  Truth truth(VehicleParams{}, Hover(), ip, physics::MocapParams{}, 11);
  PoseEstimator est(EstimatorParams{}, VehicleParams{});
  Fly(&truth, &est, 20);
  EstimatorOutput out;
  ASSERT_TRUE(est.Estimate(truth.t_ns, &out));
  EXPECT_LT((out.gyro_bias_B_radps - ip.initial_gyro_bias_B_radps).norm(), 1e-3)
      << out.gyro_bias_B_radps.transpose();
  EXPECT_LT(AttitudeError_rad(out.state.q_WB, truth.x.q_WB), 0.1 * kDegToRad);
}

// Two poses can fall into one 10 ms IMU interval of the radio profile
// (100 Hz); the second must start from the first's posterior.
TEST(PoseEstimator, RadioImuProfileConverges) {
  CircleSpec c;
  c.center_W_m = {0, 0, 1};
  c.speed_mps = 0.1;
  Truth truth(VehicleParams{}, c, physics::ImuParams::Radio(), physics::MocapParams{}, 17);
  PoseEstimator est(EstimatorParams{}, VehicleParams{});
  double p2 = 0;
  int n = 0;
  Fly(&truth, &est, 20, [&](const Truth& t, const PoseEstimator& e) {
    if (t.t_ns > 5'000'000'000 && t.have_imu) {
      p2 += e.ErrorAgainst(t.truth_at_sample.p_W_m, {}, {}, {}, {}).head<3>().squaredNorm();
      ++n;
    }
  });
  EstimatorOutput out;
  ASSERT_TRUE(est.Estimate(truth.t_ns, &out));
  EXPECT_EQ(out.status, EstimatorStatus::kOk);
  EXPECT_LT(std::sqrt(p2 / n), 5e-4);
  EXPECT_LT((out.state.v_W_mps - truth.x.v_W_mps).norm(), 0.01);
  EXPECT_EQ(est.counters().reinitialisations, 0);
  EXPECT_LE(est.counters().pose_rejected_gated, 10);
}

// An IMU slower to arrive than mocap (20 ms against 8 ms): poses newer than
// every IMU sample move the state forward to their capture time.
TEST(PoseEstimator, ImuLaterThanMocapStillConverges) {
  physics::ImuParams ip;
  ip.latency_ns = 20 * kMsNs;
  Truth truth(VehicleParams{}, Hover(), ip, physics::MocapParams{}, 19);
  PoseEstimator est(EstimatorParams{}, VehicleParams{});
  Fly(&truth, &est, 10);
  EstimatorOutput out;
  ASSERT_TRUE(est.Estimate(truth.t_ns, &out));
  EXPECT_EQ(out.status, EstimatorStatus::kOk);
  EXPECT_LT((out.state.p_W_m - truth.x.p_W_m).norm(), 2e-3);
  EXPECT_GT(est.counters().pose_fused, 1100);
}

// Position RMS on a 0.3 m/s circle with poses fused at their capture time
// (compensated) or as if captured on delivery (not compensated).
double CircleRms_m(bool compensate) {
  CircleSpec c;
  c.center_W_m = {0, 0, 1};
  c.speed_mps = 0.3;
  Truth truth(VehicleParams{}, c, physics::ImuParams{}, physics::MocapParams{}, 5);
  PoseEstimator est(EstimatorParams{}, VehicleParams{});
  double sum2 = 0;
  int n = 0;
  for (int k = 0; k < 20000; ++k) {
    truth.Step();
    if (truth.have_imu) {
      EXPECT_TRUE(est.OnImu(truth.imu_sample));
    }
    if (truth.have_pose) {
      PoseMeasurement pose = truth.pose_sample;
      if (!compensate) pose.capture_ns += truth.mocap.params().latency_ns;
      (void)est.OnPose(pose);
    }
    if (k >= 5000 && truth.have_imu) {
      sum2 += (est.ErrorAgainst(truth.truth_at_sample.p_W_m, {}, {}, {}, {}).head<3>()).squaredNorm();
      ++n;
    }
  }
  return std::sqrt(sum2 / n);
}

TEST(PoseEstimator, LatencyCompensationBeatsNone) {
  const double with = CircleRms_m(true), without = CircleRms_m(false);
  std::printf("circle 0.3 m/s position RMS: compensated %.3f mm, uncompensated %.3f mm\n",
              with * 1e3, without * 1e3);
  EXPECT_LT(with, 0.5 * without);
  EXPECT_LT(with, 1e-3);
}

// A hovering filter, converged, for the rejection tests.
struct Converged {
  Converged() : truth(VehicleParams{}, Hover(), physics::ImuParams{}, physics::MocapParams{}, 3),
                est(EstimatorParams{}, VehicleParams{}) {
    Fly(&truth, &est, 5);
  }
  Truth truth;
  PoseEstimator est;
};

TEST(PoseEstimator, RejectsOutlierByGate) {
  Converged c;
  const std::int64_t gated0 = c.est.counters().pose_rejected_gated;
  EstimatorOutput before, after;
  ASSERT_TRUE(c.est.Estimate(c.truth.t_ns, &before));
  PoseMeasurement outlier{c.truth.t_ns - 2 * kMsNs, c.truth.x.p_W_m + Eigen::Vector3d(0.2, 0, 0),
                          c.truth.x.q_WB, true};
  const Status s = c.est.OnPose(outlier);
  EXPECT_FALSE(s);
  EXPECT_STREQ(s.field(), "pose");
  EXPECT_EQ(c.est.counters().pose_rejected_gated - gated0, 1);
  ASSERT_TRUE(c.est.Estimate(c.truth.t_ns, &after));
  EXPECT_LT((after.state.p_W_m - before.state.p_W_m).norm(), 1e-4);
  // An attitude outlier too (10 deg).
  outlier.p_W_m = c.truth.x.p_W_m;
  outlier.q_WB = c.truth.x.q_WB * Eigen::AngleAxisd(10 * kDegToRad, Eigen::Vector3d::UnitX());
  outlier.capture_ns += kMsNs;
  EXPECT_FALSE(c.est.OnPose(outlier));
  EXPECT_EQ(c.est.counters().pose_rejected_gated - gated0, 2);
  // And the filter carries on.
  Fly(&c.truth, &c.est, 1);
  EXPECT_EQ(c.est.StatusAt(c.truth.t_ns), EstimatorStatus::kOk);
  EXPECT_LE(c.est.counters().pose_rejected_gated - gated0, 3);
}

TEST(PoseEstimator, RejectsNonFiniteAndCountsIt) {
  Converged c;
  const std::int64_t t = c.truth.t_ns;
  PoseMeasurement bad{t - kMsNs, {kNaN, 0, 1}, Eigen::Quaterniond::Identity(), true};
  Status s = c.est.OnPose(bad);
  EXPECT_FALSE(s);
  EXPECT_STREQ(s.field(), "pose.p_W_m");
  bad.p_W_m = {0, 0, 1};
  bad.q_WB.w() = kNaN;
  EXPECT_STREQ(c.est.OnPose(bad).field(), "pose.q_WB");
  bad.q_WB = Eigen::Quaterniond(0, 0, 0, 0);
  EXPECT_STREQ(c.est.OnPose(bad).reason(), "zero norm");
  EXPECT_EQ(c.est.counters().pose_rejected_non_finite, 3);

  ImuMeasurement imu{t + kMsNs, {kNaN, 0, 0}, {0, 0, 9.81}};
  EXPECT_STREQ(c.est.OnImu(imu).field(), "imu.gyro_B_radps");
  imu.gyro_B_radps.setZero();
  imu.accel_B_mps2.z() = std::numeric_limits<double>::infinity();
  EXPECT_STREQ(c.est.OnImu(imu).field(), "imu.accel_B_mps2");
  EXPECT_EQ(c.est.counters().imu_rejected_non_finite, 2);
  // Out of order.
  imu.accel_B_mps2.z() = 9.81;
  imu.stamp_ns = t - 100 * kMsNs;
  EXPECT_STREQ(c.est.OnImu(imu).field(), "imu.stamp_ns");
  EXPECT_EQ(c.est.counters().imu_rejected_out_of_order, 1);

  EstimatorOutput out;
  ASSERT_TRUE(c.est.Estimate(t, &out));
  EXPECT_TRUE(out.state.p_W_m.allFinite());
  EXPECT_LT((out.state.p_W_m - c.truth.x.p_W_m).norm(), 2e-3);
}

TEST(PoseEstimator, RejectsInvalidTrackingAndTooOldPoses) {
  Converged c;
  const std::int64_t t = c.truth.t_ns;
  PoseMeasurement p{t - kMsNs, c.truth.x.p_W_m, c.truth.x.q_WB, false};
  EXPECT_STREQ(c.est.OnPose(p).field(), "pose.tracking_valid");
  EXPECT_EQ(c.est.counters().pose_rejected_tracking_invalid, 1);
  p.tracking_valid = true;
  p.capture_ns = t - 1000 * kMsNs;  // a second old: outside the 128 ms ring
  EXPECT_STREQ(c.est.OnPose(p).field(), "pose.capture_ns");
  EXPECT_EQ(c.est.counters().pose_rejected_too_old, 1);
}

TEST(PoseEstimator, DeadReckonsWithoutPosesAndRecovers) {
  Converged c;
  for (int k = 0; k < 500; ++k) {  // 0.5 s of IMU only
    c.truth.Step();
    if (c.truth.have_imu) {
      ASSERT_TRUE(c.est.OnImu(c.truth.imu_sample));
    }
  }
  EstimatorOutput out;
  ASSERT_TRUE(c.est.Estimate(c.truth.t_ns, &out));
  EXPECT_EQ(out.status, EstimatorStatus::kDeadReckoning);
  EXPECT_LT((out.state.p_W_m - c.truth.x.p_W_m).norm(), 0.02);
  Fly(&c.truth, &c.est, 2);
  EXPECT_EQ(c.est.StatusAt(c.truth.t_ns), EstimatorStatus::kOk);
}

TEST(PoseEstimator, ResetReturnsToUninitialisedAndReinitialises) {
  Converged c;
  c.est.Reset();
  EstimatorOutput out;
  EXPECT_FALSE(c.est.Estimate(c.truth.t_ns, &out));
  EXPECT_EQ(c.est.StatusAt(c.truth.t_ns), EstimatorStatus::kUninitialised);
  Fly(&c.truth, &c.est, 5);
  ASSERT_TRUE(c.est.Estimate(c.truth.t_ns, &out));
  EXPECT_EQ(out.status, EstimatorStatus::kOk);
}

TEST(PoseEstimator, ReinitialisesAfterTheMocapOriginMoves) {
  Converged c;
  // Every pose from now on is 0.5 m off: gated, then taken as the truth.
  for (int k = 0; k < 3000; ++k) {
    c.truth.Step();
    if (c.truth.have_imu) {
      ASSERT_TRUE(c.est.OnImu(c.truth.imu_sample));
    }
    if (c.truth.have_pose) {
      PoseMeasurement p = c.truth.pose_sample;
      p.p_W_m.x() += 0.5;
      (void)c.est.OnPose(p);
    }
  }
  EXPECT_EQ(c.est.counters().reinitialisations, 1);
  EstimatorOutput out;
  ASSERT_TRUE(c.est.Estimate(c.truth.t_ns, &out));
  EXPECT_NEAR(out.state.p_W_m.x() - c.truth.x.p_W_m.x(), 0.5, 2e-3);
}

TEST(PoseEstimator, LiftObserverFindsTwoGramsOfLostBuoyancy) {
  VehicleParams truth_params;
  truth_params.buoyancy.f_b_N -= 0.002 * 9.81;
  Truth truth(truth_params, Hover(), physics::ImuParams{}, physics::MocapParams{}, 13);
  PoseEstimator est(EstimatorParams{}, VehicleParams{});  // believes the nominal lift
  EXPECT_DOUBLE_EQ(est.buoyancy_N(), VehicleParams{}.buoyancy.f_b_N);
  Fly(&truth, &est, 10, [](const Truth& t, PoseEstimator& e) {
    EXPECT_TRUE(e.SetThrustCommand(t.u_N, true));
  });
  EstimatorOutput out;
  ASSERT_TRUE(est.Estimate(truth.t_ns, &out));
  std::printf("buoyancy estimate %.5f N, truth %.5f N\n", out.buoyancy_N,
              truth_params.buoyancy.f_b_N);
  EXPECT_NEAR(out.buoyancy_N, truth_params.buoyancy.f_b_N, 1e-3);
  EXPECT_NEAR(out.buoyancy_correction_N, -0.002 * 9.81, 1e-3);
  EXPECT_FALSE(est.SetThrustCommand(Eigen::Vector4d::Constant(kNaN), true));
}

TEST(PoseEstimator, LiftObserverFreezesOnTheGround) {
  Converged c;
  const double before = c.est.buoyancy_N();
  ASSERT_TRUE(c.est.SetThrustCommand(Eigen::Vector4d::Zero(), false));
  Fly(&c.truth, &c.est, 1);  // thrust is being applied, but "not airborne"
  EXPECT_DOUBLE_EQ(c.est.buoyancy_N(), before);
}

// The covariance is propagated only when read. Two filters get the same
// samples: one reads its covariance after every sample (the eager order),
// the other only at the poses' fuses, so its ring fills past the last
// read during a mocap dropout, and poses newer than every IMU sample move
// its state forward. Every state, gain and covariance must agree bit for
// bit: the laziness changes when the work is done, never its result.
void ExpectLazyCovarianceIsEager(const physics::ImuParams& ip, int ring_capacity) {
  EstimatorParams ep;
  ep.ring_capacity = ring_capacity;
  CircleSpec c;
  c.center_W_m = {0, 0, 1};
  c.speed_mps = 0.3;
  Truth truth(VehicleParams{}, c, ip, physics::MocapParams{}, 23);
  PoseEstimator eager(ep, VehicleParams{}), lazy(ep, VehicleParams{});
  const auto same = [](const PoseEstimator& a, const PoseEstimator& b, std::int64_t now) {
    EstimatorOutput oa, ob;
    ASSERT_EQ(a.EstimateState(now, &oa).ok(), b.EstimateState(now, &ob).ok());
    EXPECT_EQ(oa.state.p_W_m, ob.state.p_W_m);
    EXPECT_EQ(oa.state.v_W_mps, ob.state.v_W_mps);
    EXPECT_EQ(oa.state.q_WB.coeffs(), ob.state.q_WB.coeffs());
    EXPECT_EQ(oa.gyro_bias_B_radps, ob.gyro_bias_B_radps);
    EXPECT_EQ(oa.accel_bias_B_mps2, ob.accel_bias_B_mps2);
  };
  int dropped = 0;
  for (int k = 0; k < 6000; ++k) {
    truth.Step();
    const bool dropout = truth.t_ns > 3'000'000'000 && truth.t_ns < 3'400'000'000;
    if (truth.have_imu) {
      ASSERT_TRUE(eager.OnImu(truth.imu_sample));
      ASSERT_TRUE(lazy.OnImu(truth.imu_sample));
      (void)eager.covariance();
    }
    if (truth.have_pose && dropout) ++dropped;
    if (truth.have_pose && !dropout) {
      ASSERT_EQ(eager.OnPose(truth.pose_sample).ok(), lazy.OnPose(truth.pose_sample).ok());
      (void)eager.covariance();
    }
    if (k % 50 == 0) {
      same(eager, lazy, truth.t_ns);
      if (::testing::Test::HasFailure()) return;
    }
  }
  EXPECT_GT(dropped, 40) << "the dropout outlasts the ring";
  same(eager, lazy, truth.t_ns);
  EXPECT_EQ(eager.covariance(), lazy.covariance());
  EXPECT_EQ(eager.StatusAt(truth.t_ns), EstimatorStatus::kOk);
  EXPECT_EQ(lazy.StatusAt(truth.t_ns), EstimatorStatus::kOk);
  EXPECT_EQ(eager.counters().pose_fused, lazy.counters().pose_fused);
  EXPECT_GT(lazy.counters().pose_fused, 600);
}

TEST(PoseEstimator, LazyCovarianceIsBitForBitTheEagerOne) {
  ExpectLazyCovarianceIsEager(physics::ImuParams{}, 64);
}

TEST(PoseEstimator, LazyCovarianceIsEagerWithASmallRingAndImuLaterThanMocap) {
  physics::ImuParams ip;
  ip.latency_ns = 20 * kMsNs;  // poses newer than every IMU sample move the state
  ExpectLazyCovarianceIsEager(ip, 8);
}

TEST(PoseEstimator, AllocatesNothingPerSample) {
  Converged c;
  const long before = sblimp::test::Allocations();
  EstimatorOutput out;
  Fly(&c.truth, &c.est, 0.5, [&](const Truth& t, PoseEstimator& e) {
    EXPECT_TRUE(e.Estimate(t.t_ns, &out));
  });
  EXPECT_EQ(sblimp::test::Allocations() - before, 0);
}

#else  // SBLIMP_ESTIMATOR_CONSISTENCY

// NEES over seeds: with the true noise figures given to the filter, the
// average of e^T P^-1 e over N seeds times N is chi-square with N dim dof
// at every step. Per seed, the true gyro and accel biases are drawn from
// the filter's initial sigmas.
struct ConsistencyResult {
  double share_in_band = 0;
  double mean_nees = 0;
  double band_lo = 0, band_hi = 0;
  double p_rms_m = 0, v_rms_mps = 0;
  int dim = 0;
};

ConsistencyResult Consistency(const TrajectorySpec& spec, bool accel_bias, int seeds,
                              double seconds) {
  EstimatorParams ep;
  ep.estimate_accel_bias = accel_bias;
  const int check_every_ms = 10;
  const int steps = static_cast<int>(std::lround(seconds * 1000));
  std::vector<double> nees_sum(static_cast<std::size_t>(steps / check_every_ms + 1), 0.0);
  double p2 = 0, v2 = 0;
  long n_err = 0;
  int dim = 0;
  for (int seed = 0; seed < seeds; ++seed) {
    physics::Rng rng(1000 + static_cast<std::uint64_t>(seed));
    physics::ImuParams ip;
    for (int i = 0; i < 3; ++i) {
      ip.initial_gyro_bias_B_radps[i] = ep.initial_gyro_bias_sigma_radps * rng.Normal();
      if (accel_bias) ip.accel_bias_B_mps2[i] = ep.initial_accel_bias_sigma_mps2 * rng.Normal();
    }
    Truth truth(VehicleParams{}, spec, ip, physics::MocapParams{}, 100 + seed);
    PoseEstimator est(ep, VehicleParams{});
    dim = est.error_state_dim();
    for (int k = 0; k < steps; ++k) {
      truth.Step();
      if (truth.have_imu) {
      EXPECT_TRUE(est.OnImu(truth.imu_sample));
    }
      if (truth.have_pose) (void)est.OnPose(truth.pose_sample);
      if (k % check_every_ms != 0 || !est.initialised()) continue;
      // The newest filter state is at the last IMU stamp (<= 1 ms ago);
      // compare against the truth at that stamp.
      if (est.state_stamp_ns() != truth.t_ns - kMsNs) continue;
      const auto& xt = truth.truth_at_sample;
      const ErrorStateVector e = est.ErrorAgainst(xt.p_W_m, xt.v_W_mps, xt.q_WB,
                                                  truth.imu.gyro_bias_B_radps(),
                                                  truth.imu.params().accel_bias_B_mps2);
      const Eigen::MatrixXd P = est.covariance().topLeftCorner(dim, dim);
      const Eigen::VectorXd ed = e.head(dim);
      nees_sum[static_cast<std::size_t>(k / check_every_ms)] += ed.dot(P.ldlt().solve(ed));
      if (k >= 5000) {
        p2 += e.segment<3>(0).squaredNorm();
        v2 += e.segment<3>(3).squaredNorm();
        ++n_err;
      }
    }
  }
  ConsistencyResult r;
  r.dim = dim;
  const double dof = static_cast<double>(seeds * dim);
  r.band_lo = ChiSquareQuantile(dof, -1.959964) / seeds;
  r.band_hi = ChiSquareQuantile(dof, 1.959964) / seeds;
  int checked = 0, inside = 0;
  double sum = 0;
  // Checked: every step after the first 5 s (initial transient).
  for (std::size_t i = static_cast<std::size_t>(5000 / check_every_ms); i < nees_sum.size(); ++i) {
    if (nees_sum[i] == 0) continue;
    const double avg = nees_sum[i] / seeds;
    ++checked;
    sum += avg;
    if (avg >= r.band_lo && avg <= r.band_hi) ++inside;
  }
  r.share_in_band = checked ? static_cast<double>(inside) / checked : 0;
  r.mean_nees = checked ? sum / checked : 0;
  r.p_rms_m = std::sqrt(p2 / static_cast<double>(n_err));
  r.v_rms_mps = std::sqrt(v2 / static_cast<double>(n_err));
  return r;
}

void Report(const char* what, const ConsistencyResult& r) {
  std::printf("%s: dim %d, mean NEES %.2f, band [%.2f, %.2f], in band %.1f %%, "
              "p RMS %.3f mm, v RMS %.3f mm/s\n",
              what, r.dim, r.mean_nees, r.band_lo, r.band_hi, 100 * r.share_in_band,
              r.p_rms_m * 1e3, r.v_rms_mps * 1e3);
}

TEST(PoseEstimatorConsistency, HoverNeesInBandOver30Seeds) {
  const ConsistencyResult r = Consistency(Hover(), true, 30, 60);
  Report("hover, 15 states", r);
  EXPECT_GE(r.share_in_band, 0.9);
  EXPECT_LT(r.p_rms_m, 0.01);
  EXPECT_LT(r.v_rms_mps, 0.01);
}

TEST(PoseEstimatorConsistency, SlowCircleNeesInBand) {
  CircleSpec c;
  c.center_W_m = {0, 0, 1};
  c.speed_mps = 0.1;
  const ConsistencyResult r = Consistency(c, false, 30, 60);
  Report("circle 0.1 m/s, 12 states", r);
  EXPECT_GE(r.share_in_band, 0.9);
  EXPECT_LT(r.p_rms_m, 0.01);
  EXPECT_LT(r.v_rms_mps, 0.01);
}

#endif

}  // namespace
}  // namespace sblimp::core
