// The flight computer in closed loop: truth from core::VehicleModel
// (explicit Euler, 1 ms), measured by physics' mocap and IMU models, flown
// by FlightComputer::Tick every 1 ms on its own estimate.
#include "sblimp/core/flight_computer.h"

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <memory>
#include <new>

#include "sblimp/physics/sensors.h"


#include "allocation_counter.h"  // tests/support

namespace sblimp::core {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr std::int64_t kMsNs = 1'000'000;
constexpr std::int64_t kSNs = 1'000'000'000;

// One blimp: truth, sensors, flight computer.
struct ClosedLoop {
  explicit ClosedLoop(const Eigen::Vector3d& start_W_m,
                      const FlightComputerParams& fp = FlightComputerParams{},
                      const VehicleParams& truth_params = VehicleParams{}, std::uint64_t seed = 1)
      : model(std::make_unique<VehicleModel>(truth_params)),
        imu(physics::ImuParams{}, seed, 1),
        mocap(physics::MocapParams{}, seed, 1),
        fc(fp) {
    x.p_W_m = start_W_m;
    // Rotors spun up to the true hover thrust.
    VelocityController c(truth_params);
    ControlOutput hover;
    EXPECT_TRUE(c.Update(x, VelocitySetpoint{}, &hover));
    x.thrust_N = hover.u_N;
  }

  // Sensors see the truth at t, the flight computer ticks, the truth moves.
  void Step() {
    RigidBodyDerivative dx;
    EXPECT_TRUE(model->Derivative(x, out.thrust_N, Environment{}, &dx));
    physics::ImuSample is;
    bool produced = false;
    EXPECT_TRUE(imu.Update(t_ns, x, dx.v_dot_mps2, &is, &produced));
    if (produced) {
      const ImuMeasurement m{is.stamp_ns, is.gyro_B_radps, is.accel_B_mps2};
      EXPECT_TRUE(fc.OnImu(m));
      if (twin) {
        EXPECT_TRUE(twin->OnImu(m));
      }
    }
    physics::MocapSample ms;
    EXPECT_TRUE(mocap.Update(t_ns, x, &ms, &produced));
    if (produced && mocap_on) {
      const PoseMeasurement m{ms.capture_ns, ms.p_W_m, ms.q_WB, ms.tracking_valid};
      (void)fc.OnMocap(m);
      if (twin) (void)twin->OnMocap(m);
    }
    EXPECT_TRUE(fc.Tick(t_ns, &out));
    if (twin) {
      EXPECT_TRUE(twin->TickCommand(t_ns, &twin_out));
      if (t_ns % (100 * kMsNs) == 0) twin->CompleteEstimate(t_ns, &twin_out);
    }
    EXPECT_TRUE(model->EulerStep(x, out.thrust_N, Environment{}, 1e-3, &x));
    t_ns += kMsNs;
  }
  template <typename F>
  void Fly(double seconds, F each) {
    const int n = static_cast<int>(std::lround(seconds * 1000));
    for (int k = 0; k < n; ++k) {
      Step();
      each();
    }
  }
  void Fly(double seconds) {
    Fly(seconds, [] {});
  }
  double t_s() const { return static_cast<double>(t_ns) * 1e-9; }

  std::unique_ptr<VehicleModel> model;
  physics::ImuModel imu;
  physics::MocapModel mocap;
  FlightComputer fc;
  RigidBodyState x;
  FlightComputerOutput out;
  std::int64_t t_ns = 0;
  bool mocap_on = true;
  // When set: fed the same samples, ticked by TickCommand alone, its
  // estimate completed only every 100 ms.
  FlightComputer* twin = nullptr;
  FlightComputerOutput twin_out;
};

TrajectorySpec HoverAt(const Eigen::Vector3d& p) {
  HoverSpec h;
  h.p_W_m = p;
  return h;
}

TEST(FlightComputerParams, DefaultsAreValidAndBadFieldsAreNamed) {
  EXPECT_TRUE(FlightComputerParams{}.Validate());
  FlightComputerParams p;
  p.geofence.margin_m = 10;
  EXPECT_STREQ(p.Validate().field(), "geofence.margin_m");
  EXPECT_THROW(FlightComputer{p}, std::invalid_argument);
  p = FlightComputerParams{};
  p.geofence.max_W_m.z() = -1;
  EXPECT_STREQ(p.Validate().field(), "geofence.max_W_m");
  p = FlightComputerParams{};
  p.geofence.min_W_m.x() = kNaN;
  EXPECT_STREQ(p.Validate().field(), "geofence.min_W_m");
  p = FlightComputerParams{};
  p.estimator.gate_chi2 = -1;
  EXPECT_STREQ(p.Validate().field(), "estimator.gate_chi2");
  p = FlightComputerParams{};
  p.supervisor.hold_after_s = kNaN;
  EXPECT_FALSE(p.Validate());
  p = FlightComputerParams{};
  p.believed.body.mass_kg = -1;
  EXPECT_STREQ(p.Validate().field(), "believed");
}

TEST(FlightComputer, NothingConnectedMeansMotorsOff) {
  FlightComputer fc{FlightComputerParams{}};
  FlightComputerOutput out;
  for (std::int64_t t = 0; t < 100 * kMsNs; t += kMsNs) ASSERT_TRUE(fc.Tick(t, &out));
  EXPECT_FALSE(out.armed);
  EXPECT_FALSE(out.has_estimate);
  EXPECT_EQ(out.thrust_N, Eigen::Vector4d::Zero());
  // A mission without any sensor data never takes off.
  ASSERT_TRUE(fc.SetMission(HoverAt({0, 0, 1}), 0));
  for (std::int64_t t = 100 * kMsNs; t < 200 * kMsNs; t += kMsNs) ASSERT_TRUE(fc.Tick(t, &out));
  EXPECT_FALSE(out.armed);
  EXPECT_EQ(out.thrust_N, Eigen::Vector4d::Zero());
  EXPECT_EQ(out.supervisor.state, SupervisorState::kArmed);
}

TEST(FlightComputer, RejectsBadInputAndCountsIt) {
  FlightComputer fc{FlightComputerParams{}};
  FlightComputerOutput out;
  ASSERT_TRUE(fc.Tick(10 * kMsNs, &out));
  EXPECT_STREQ(fc.Tick(5 * kMsNs, &out).field(), "now_ns");
  EXPECT_EQ(out.counters.ticks_rejected, 1);
  EXPECT_FALSE(fc.OnMocap(PoseMeasurement{0, {kNaN, 0, 0}, Eigen::Quaterniond::Identity(), true}));
  EXPECT_FALSE(fc.OnImu(ImuMeasurement{1, {0, kNaN, 0}, {0, 0, 9.81}}));
  CircleSpec bad;
  bad.radius_m = -1;
  EXPECT_STREQ(fc.SetMission(bad, 0).field(), "circle.radius_m");
  ASSERT_TRUE(fc.Tick(11 * kMsNs, &out));
  EXPECT_EQ(out.counters.mocap_rejected, 1);
  EXPECT_EQ(out.counters.imu_rejected, 1);
  EXPECT_EQ(out.counters.estimator.pose_rejected_non_finite, 1);
  EXPECT_EQ(out.counters.estimator.imu_rejected_non_finite, 1);
  EXPECT_FALSE(out.mission_active);
}

TEST(FlightComputer, HoversWithinOneCentimetre) {
  const Eigen::Vector3d p(0.5, -0.5, 1.2);
  ClosedLoop loop(p);
  ASSERT_TRUE(loop.fc.SetMission(HoverAt(p), 0));
  loop.Fly(5);
  EXPECT_EQ(loop.out.supervisor.state, SupervisorState::kFlying);
  EXPECT_TRUE(loop.out.armed);
  EXPECT_EQ(loop.out.estimate.status, EstimatorStatus::kOk);
  double sum = 0, max = 0, est_sum2 = 0;
  int n = 0;
  loop.Fly(25, [&] {
    const double e = (loop.x.p_W_m - p).norm();
    sum += e;
    max = std::max(max, e);
    est_sum2 += (loop.out.estimate.state.p_W_m - loop.x.p_W_m).squaredNorm();
    ++n;
  });
  std::printf("hover: mean position error %.2f mm, max %.2f mm, estimate RMS %.3f mm\n",
              1e3 * sum / n, 1e3 * max, 1e3 * std::sqrt(est_sum2 / n));
  EXPECT_LE(sum / n, 0.01);
  EXPECT_LT(max, 0.02);
  EXPECT_EQ(loop.out.counters.control_rejections, 0);
  EXPECT_EQ(loop.out.counters.geofence_ticks, 0);
}

TEST(FlightComputer, FliesTheOneMetreCircleAtTenCentimetresPerSecond) {
  CircleSpec c;
  c.center_W_m = {0, 0, 1};
  c.radius_m = 1;
  c.speed_mps = 0.1;
  Trajectory traj;
  ASSERT_TRUE(Trajectory::Create(c, &traj));
  ClosedLoop loop(Eigen::Vector3d(1, 0, 1));
  ASSERT_TRUE(loop.fc.SetMission(c, 0));
  double sum = 0, max = 0;
  int n = 0;
  loop.Fly(45, [&] {
    if (loop.t_s() < 5) return;
    TrajectorySample ref;
    ASSERT_TRUE(traj.Sample(loop.t_s() - 1e-3, &ref));  // the reference the last tick flew to
    const double e = (loop.x.p_W_m - ref.p_W_m).norm();
    sum += e;
    max = std::max(max, e);
    ++n;
  });
  std::printf("circle r 1 m at 0.1 m/s: mean error %.2f mm, max %.2f mm\n", 1e3 * sum / n,
              1e3 * max);
  EXPECT_LE(sum / n, 0.05);
  EXPECT_EQ(loop.out.supervisor.state, SupervisorState::kFlying);
}

TEST(FlightComputer, AbsorbsTwoGramsOfBuoyancyLoss) {
  const Eigen::Vector3d p(0, 0, 1);
  VehicleParams leaky;
  leaky.buoyancy.f_b_N -= 0.002 * 9.81;
  ClosedLoop loop(p);
  ASSERT_TRUE(loop.fc.SetMission(HoverAt(p), 0));
  loop.Fly(20);
  const double before_N = loop.out.estimate.buoyancy_N;
  loop.model = std::make_unique<VehicleModel>(leaky);  // the helium leaks at t = 20 s
  double peak = 0, late_max = 0, last_above_1cm_s = 20;
  loop.Fly(20, [&] {
    const double e = std::abs(loop.x.p_W_m.z() - p.z());
    peak = std::max(peak, e);
    if (e >= 0.01) last_above_1cm_s = loop.t_s();
    if (loop.t_s() > 35) late_max = std::max(late_max, e);
  });
  double steady_max = 0;
  loop.Fly(10, [&] { steady_max = std::max(steady_max, std::abs(loop.x.p_W_m.z() - p.z())); });
  std::printf("2 g buoyancy loss: lift estimate %.4f -> %.4f N (true %.4f), peak height error "
              "%.2f mm, under 1 cm again %.2f s after the leak, max after 15 s %.2f mm, max "
              "20..30 s after %.2f mm\n",
              before_N, loop.out.estimate.buoyancy_N, leaky.buoyancy.f_b_N, 1e3 * peak,
              last_above_1cm_s - 20, 1e3 * late_max, 1e3 * steady_max);
  EXPECT_LT(late_max, 0.01);   // back under 1 cm within 20 s (here: 15 s)
  EXPECT_LT(steady_max, 0.01);
  EXPECT_NEAR(loop.out.estimate.buoyancy_N, leaky.buoyancy.f_b_N, 1e-3);
}

TEST(FlightComputer, GeofenceHoldsInsideAndBringsTheBlimpBack) {
  FlightComputerParams fp;
  fp.geofence.min_W_m = {-1.5, -1.5, 0};
  fp.geofence.max_W_m = {1.5, 1.5, 2};
  fp.geofence.margin_m = 0.3;
  // Starts outside the fence, asked to hover further out still.
  ClosedLoop loop(Eigen::Vector3d(1.8, 0, 1), fp);
  ASSERT_TRUE(loop.fc.SetMission(HoverAt({3, 0, 1}), 0));
  loop.Fly(1);
  EXPECT_TRUE(loop.out.geofence_active);
  EXPECT_TRUE(loop.out.outside_geofence);
  EXPECT_LE(loop.out.reference.p_W_m.x(), 1.2 + 1e-12);
  loop.Fly(19);
  const double back_x = loop.x.p_W_m.x();
  EXPECT_NEAR(back_x, 1.2, 0.02);
  EXPECT_FALSE(loop.out.outside_geofence);
  double max_x = 0;
  // Then a mission that runs through the fence: it stops at the margin.
  WaypointsSpec w;
  w.points_W_m = {{0, 0, 1}, {0, 3, 1}};
  w.cruise_speed_mps = 0.2;
  ASSERT_TRUE(loop.fc.SetMission(w, loop.t_ns));
  loop.Fly(25, [&] { max_x = std::max(max_x, loop.x.p_W_m.y()); });
  std::printf("geofence: came back to x %.3f m; waypoints to y 3 m stopped at y %.3f m (max %.3f)\n",
              back_x, loop.x.p_W_m.y(), max_x);
  EXPECT_LT(max_x, 1.5);
  EXPECT_NEAR(loop.x.p_W_m.y(), 1.2, 0.03);
  EXPECT_GT(loop.out.counters.geofence_ticks, 0);
}

TEST(FlightComputer, EmergencyStopCutsThrustAndLatches) {
  const Eigen::Vector3d p(0, 0, 1);
  ClosedLoop loop(p);
  ASSERT_TRUE(loop.fc.SetMission(HoverAt(p), 0));
  loop.Fly(3);
  ASSERT_TRUE(loop.out.armed);
  loop.fc.SetEmergencyStop(true);
  loop.Step();
  EXPECT_EQ(loop.out.thrust_N, Eigen::Vector4d::Zero());
  EXPECT_FALSE(loop.out.armed);
  EXPECT_EQ(loop.out.supervisor.state, SupervisorState::kEmergencyStop);
  EXPECT_EQ(loop.out.supervisor.last_reason, TransitionReason::kEmergencyStopRequested);
  // Released, a new mission, fresh data: still off (latched).
  loop.fc.SetEmergencyStop(false);
  ASSERT_TRUE(loop.fc.SetMission(HoverAt(p), loop.t_ns));
  bool ever_armed = false;
  loop.Fly(1, [&] { ever_armed |= loop.out.armed || loop.out.thrust_N != Eigen::Vector4d::Zero(); });
  EXPECT_FALSE(ever_armed);
  EXPECT_EQ(loop.out.supervisor.state, SupervisorState::kEmergencyStop);
  // A reset while asserted is ignored; released and reset: idle, then the
  // mission may fly again.
  loop.fc.SetEmergencyStop(true);
  loop.fc.ResetSupervisor();
  loop.Step();
  EXPECT_EQ(loop.out.supervisor.state, SupervisorState::kEmergencyStop);
  loop.fc.SetEmergencyStop(false);
  loop.fc.ResetSupervisor();
  loop.Step();
  EXPECT_EQ(loop.out.supervisor.state, SupervisorState::kIdle);
  EXPECT_FALSE(loop.out.armed);
}

TEST(FlightComputer, LosingMocapHoldsLevelThenCutsTheMotors) {
  const Eigen::Vector3d p(0, 0, 1);
  ClosedLoop loop(p);
  ASSERT_TRUE(loop.fc.SetMission(HoverAt(p), 0));
  loop.Fly(3);
  loop.mocap_on = false;
  loop.Fly(0.3);
  EXPECT_EQ(loop.out.estimate.status, EstimatorStatus::kDeadReckoning);
  EXPECT_EQ(loop.out.supervisor.state, SupervisorState::kFlying);
  loop.Fly(0.3);
  EXPECT_EQ(loop.out.supervisor.state, SupervisorState::kHold);
  EXPECT_TRUE(loop.out.armed);
  EXPECT_GT(loop.out.thrust_N.sum(), 0);
  loop.Fly(1.5);
  EXPECT_EQ(loop.out.supervisor.state, SupervisorState::kMotorsOffLatched);
  EXPECT_EQ(loop.out.thrust_N, Eigen::Vector4d::Zero());
}

TEST(FlightComputer, LandTurnsTheMotorsOff) {
  const Eigen::Vector3d p(0, 0, 1);
  ClosedLoop loop(p);
  ASSERT_TRUE(loop.fc.SetMission(HoverAt(p), 0));
  loop.Fly(2);
  ASSERT_TRUE(loop.out.armed);
  loop.fc.Land();
  loop.Step();
  EXPECT_EQ(loop.out.supervisor.state, SupervisorState::kIdle);
  EXPECT_EQ(loop.out.thrust_N, Eigen::Vector4d::Zero());
  EXPECT_FALSE(loop.out.mission_active);
}

// A land order flies down a straight line at 0.1 m/s to its point on the
// fence's floor, then turns the motors off there.
TEST(FlightComputer, LandAtFliesDownToTheFloorThenTurnsTheMotorsOff) {
  const Eigen::Vector3d p(0.3, -0.2, 1.2);
  ClosedLoop loop(p);
  ASSERT_TRUE(loop.fc.SetMission(HoverAt(p), 0));
  loop.Fly(3);
  ASSERT_TRUE(loop.out.armed);
  const GeofenceParams& fence = loop.fc.params().geofence;
  const Eigen::Vector3d target(0.0, 0.1, fence.min_W_m.z() + fence.margin_m);
  loop.fc.LandAt(target.x(), target.y(), loop.t_ns);
  EXPECT_TRUE(loop.fc.landing());
  const double path_m = (p - target).norm();  // 0.95 m: 9.5 s at 0.1 m/s
  double max_speed_mps = 0, landed_s = -1, max_off_path_m = 0;
  loop.Fly(path_m / FlightComputer::kLandSpeed_mps + 10, [&] {
    if (landed_s < 0 && !loop.out.armed) landed_s = loop.t_s();
    if (!loop.out.armed) return;
    max_speed_mps = std::max(max_speed_mps, loop.x.v_W_mps.norm());
    // Distance from the straight line between start and target.
    const Eigen::Vector3d d = (target - p).normalized();
    const Eigen::Vector3d r = loop.x.p_W_m - p;
    max_off_path_m = std::max(max_off_path_m, (r - r.dot(d) * d).norm());
  });
  std::printf("land: %.2f m in %.1f s, top speed %.3f m/s, at most %.1f mm off the line\n", path_m,
              landed_s - 3, max_speed_mps, 1e3 * max_off_path_m);
  ASSERT_GT(landed_s, 0) << "the motors never went off";
  EXPECT_FALSE(loop.fc.landing());
  EXPECT_EQ(loop.out.supervisor.state, SupervisorState::kIdle);
  EXPECT_FALSE(loop.out.mission_active);
  // Off within 5 cm of the point, after the path's time at 0.1 m/s.
  EXPECT_GT(landed_s - 3, 0.9 * path_m / FlightComputer::kLandSpeed_mps);
  EXPECT_LT(max_speed_mps, 1.5 * FlightComputer::kLandSpeed_mps);
  EXPECT_LT(max_off_path_m, 0.05);
}

TEST(FlightComputer, StopAndHoldHoldsWhereItIsForTwoSecondsThenTurnsTheMotorsOff) {
  CircleSpec c;
  c.center_W_m = Eigen::Vector3d(0, 0, 1.2);
  c.radius_m = 1.0;
  c.speed_mps = 0.1;
  ClosedLoop loop(Eigen::Vector3d(1.0, 0, 1.2));
  ASSERT_TRUE(loop.fc.SetMission(c, 0));
  loop.Fly(5);
  ASSERT_TRUE(loop.out.armed);
  const Eigen::Vector3d here = loop.out.estimate.state.p_W_m;
  const std::int64_t stop_ns = loop.t_ns;
  loop.fc.StopAndHold(stop_ns);
  EXPECT_TRUE(loop.fc.stopping());
  double max_drift_m = 0;
  std::int64_t off_ns = -1;
  loop.Fly(3, [&] {
    if (off_ns < 0 && !loop.out.armed) off_ns = loop.t_ns;
    if (loop.out.armed) max_drift_m = std::max(max_drift_m, (loop.x.p_W_m - here).norm());
  });
  std::printf("stop: held within %.1f mm for %.3f s\n", 1e3 * max_drift_m,
              static_cast<double>(off_ns - stop_ns) * 1e-9);
  EXPECT_LT(max_drift_m, 0.04);  // it was moving at 0.1 m/s (27 mm here)
  // Off on the first tick kStopHold_ns after the order (one tick a ms).
  EXPECT_GE(off_ns - stop_ns, FlightComputer::kStopHold_ns);
  EXPECT_LE(off_ns - stop_ns, FlightComputer::kStopHold_ns + kMsNs);
  EXPECT_FALSE(loop.fc.stopping());
}

// A new mission cancels a landing under way: the blimp flies it, and the
// landing's end never turns the motors off.
TEST(FlightComputer, ANewMissionCancelsALandingUnderWay) {
  const Eigen::Vector3d p(0, 0, 1.0);
  ClosedLoop loop(p);
  ASSERT_TRUE(loop.fc.SetMission(HoverAt(p), 0));
  loop.Fly(2);
  loop.fc.LandAt(0, 0, loop.t_ns);
  loop.Fly(2);
  ASSERT_TRUE(loop.fc.landing());
  ASSERT_TRUE(loop.fc.SetMission(HoverAt(Eigen::Vector3d(0, 0, 0.8)), loop.t_ns));
  EXPECT_FALSE(loop.fc.landing());
  loop.Fly(15);
  EXPECT_TRUE(loop.out.armed);
  EXPECT_NEAR(loop.x.p_W_m.z(), 0.8, 0.02);
}

// The agent sends TickCommand's command before CompleteEstimate: the
// command must not depend on whether, or when, the estimate is completed.
TEST(FlightComputer, TickCommandGivesTicksCommandBitForBit) {
  CircleSpec c;
  c.center_W_m = {0, 0, 1};
  c.radius_m = 1;
  c.speed_mps = 0.3;
  ClosedLoop loop(Eigen::Vector3d(1, 0, 1));
  FlightComputer twin{FlightComputerParams{}};
  loop.twin = &twin;
  ASSERT_TRUE(loop.fc.SetMission(c, 0));
  ASSERT_TRUE(twin.SetMission(c, 0));
  int compared = 0, flying = 0;
  const auto compare = [&] {
    ASSERT_EQ(loop.out.thrust_N, loop.twin_out.thrust_N) << "at " << loop.t_s() << " s";
    ASSERT_EQ(loop.out.armed, loop.twin_out.armed);
    ASSERT_EQ(loop.out.supervisor.state, loop.twin_out.supervisor.state);
    ASSERT_EQ(loop.out.estimate.state.p_W_m, loop.twin_out.estimate.state.p_W_m);
    ++compared;
    if (loop.out.supervisor.state == SupervisorState::kFlying) ++flying;
  };
  loop.Fly(8, compare);
  loop.mocap_on = false;  // into hold: the estimator dead-reckons
  loop.Fly(0.8, compare);
  EXPECT_EQ(loop.out.supervisor.state, SupervisorState::kHold);
  EXPECT_EQ(loop.out.estimate.status, EstimatorStatus::kDeadReckoning);
  EXPECT_EQ(compared, 8800);
  EXPECT_GT(flying, 7000);
  twin.CompleteEstimate(loop.t_ns - kMsNs, &loop.twin_out);
  EXPECT_EQ(loop.out.estimate.covariance_diag, loop.twin_out.estimate.covariance_diag);
  EXPECT_EQ(loop.twin_out.estimate.status, EstimatorStatus::kDeadReckoning);
}

TEST(FlightComputer, TickAllocatesNothing) {
  const Eigen::Vector3d p(0, 0, 1);
  ClosedLoop loop(p);
  ASSERT_TRUE(loop.fc.SetMission(HoverAt(p), 0));
  loop.Fly(2);
  const long before = sblimp::test::Allocations();
  loop.Fly(0.5);
  EXPECT_EQ(sblimp::test::Allocations() - before, 0);
}

}  // namespace
}  // namespace sblimp::core
