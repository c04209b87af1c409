// The Bullet world against core's 3-D model: flight without contacts, the
// free pendulum, determinism, and rejected input.
#include "sblimp/physics/world.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>

#include "sblimp/core/controller.h"
#include "sblimp/core/trajectory.h"

namespace sblimp::physics {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kRadToDeg = 180.0 / core::kPi;

double AngleBetween_deg(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  return a.angularDistance(b) * kRadToDeg;
}

TEST(World, EmptyWorldStepsAndCountsTime) {
  World world;
  EXPECT_DOUBLE_EQ(world.dt_s(), 1e-3);
  ASSERT_TRUE(world.StepN(250).ok());
  EXPECT_EQ(world.steps(), 250);
  EXPECT_EQ(world.time_ns(), 250'000'000);
  EXPECT_TRUE(world.BlimpIds().empty());
}

TEST(World, NeutralBlimpAtRestStaysAtRest) {
  core::VehicleParams p;
  p.buoyancy.f_b_N = p.body.mass_kg * p.body.gravity_mps2;
  World world;
  BlimpInit init;
  init.p_W_m = {1, 2, 3};
  ASSERT_TRUE(world.AddBlimp(7, p, init).ok());
  ASSERT_TRUE(world.StepN(1000).ok());
  core::RigidBodyState x;
  ASSERT_TRUE(world.GetState(7, &x).ok());
  EXPECT_EQ(x.p_W_m, init.p_W_m);
  EXPECT_EQ(x.v_W_mps, Eigen::Vector3d::Zero());
  EXPECT_EQ(x.w_B_radps, Eigen::Vector3d::Zero());
}

// Fact 1: with no contact, a Bullet blimp flies what core's model flies.
// Both fly the paper's 1 m circle at 0.1 m/s for 60 s, each closed around
// its own state by the same TrackingController (believed = true). Bullet
// integrates semi-implicitly (v first, then p and q with the new v); core's
// EulerStep explicitly: the gap is O(dt) in the state, bounded because the
// closed loop is stable.
struct FlightGap {
  double max_position_m = 0;
  double max_attitude_deg = 0;
  double max_tracking_m = 0;
};

FlightGap FlyCircleBothWays(const core::VehicleParams& p, double duration_s,
                            const Eigen::Vector3d& wind_W_mps = Eigen::Vector3d::Zero()) {
  core::CircleSpec circle;
  circle.center_W_m = {0, 0, 1.5};
  circle.plane = core::CirclePlane::kXY;
  core::Trajectory traj;
  EXPECT_TRUE(core::Trajectory::Create(circle, &traj).ok());
  core::TrajectorySample ref;
  EXPECT_TRUE(traj.Sample(0, &ref).ok());

  const core::TrackingController ctrl(p);
  const core::VehicleModel model(p);
  World world;
  BlimpInit init;
  init.p_W_m = ref.p_W_m;
  init.v_W_mps = ref.v_W_mps;
  EXPECT_TRUE(world.AddBlimp(1, p, init).ok());
  EXPECT_TRUE(world.SetWind(wind_W_mps).ok());
  core::RigidBodyState xc;
  xc.p_W_m = ref.p_W_m;
  xc.v_W_mps = ref.v_W_mps;

  FlightGap gap;
  core::Environment env;
  env.wind_W_mps = wind_W_mps;
  const auto n = static_cast<std::int64_t>(std::llround(duration_s / world.dt_s()));
  for (std::int64_t k = 0; k < n; ++k) {
    EXPECT_TRUE(traj.Sample(static_cast<double>(k) * world.dt_s(), &ref).ok());
    core::RigidBodyState xb;
    EXPECT_TRUE(world.GetState(1, &xb).ok());
    gap.max_position_m = std::max(gap.max_position_m, (xb.p_W_m - xc.p_W_m).norm());
    gap.max_attitude_deg = std::max(gap.max_attitude_deg, AngleBetween_deg(xb.q_WB, xc.q_WB));
    gap.max_tracking_m = std::max(gap.max_tracking_m, (xb.p_W_m - ref.p_W_m).norm());

    core::ControlOutput ub, uc;
    EXPECT_TRUE(ctrl.Update(xb, ref, &ub).ok());
    EXPECT_TRUE(ctrl.Update(xc, ref, &uc).ok());
    EXPECT_TRUE(world.SetRotorCommand(1, ub.u_N).ok());
    EXPECT_TRUE(world.Step().ok());
    core::RigidBodyState next;
    EXPECT_TRUE(model.EulerStep(xc, uc.u_N, env, world.dt_s(), &next).ok());
    xc = next;
  }
  return gap;
}

TEST(World, FliesTheCircleAsCoreDoes) {
  const FlightGap gap = FlyCircleBothWays(core::VehicleParams{}, 60.0);
  RecordProperty("max_position_gap_m", std::to_string(gap.max_position_m));
  RecordProperty("max_attitude_gap_deg", std::to_string(gap.max_attitude_deg));
  std::printf("circle 60 s: position gap %.3g m, attitude gap %.3g deg, tracking %.3g m\n",
              gap.max_position_m, gap.max_attitude_deg, gap.max_tracking_m);
  EXPECT_LT(gap.max_position_m, 0.01);
  EXPECT_LT(gap.max_attitude_deg, 0.1);
  EXPECT_LT(gap.max_tracking_m, 0.05);  // and it really flies the circle
}

TEST(World, AddedMassFliesAsCoreDoes) {
  core::VehicleParams p;
  p.added_mass.enabled = true;
  const FlightGap gap = FlyCircleBothWays(p, 20.0);
  std::printf("circle 20 s, added mass: position gap %.3g m, attitude gap %.3g deg\n",
              gap.max_position_m, gap.max_attitude_deg);
  EXPECT_LT(gap.max_position_m, 0.01);
  EXPECT_LT(gap.max_attitude_deg, 0.1);
}

TEST(World, FliesInWindAsCoreDoes) {
  const FlightGap gap = FlyCircleBothWays(core::VehicleParams{}, 20.0, {0.05, -0.03, 0.01});
  std::printf("circle 20 s, wind: position gap %.3g m, attitude gap %.3g deg, tracking %.3g m\n",
              gap.max_position_m, gap.max_attitude_deg, gap.max_tracking_m);
  EXPECT_LT(gap.max_position_m, 0.01);
  EXPECT_LT(gap.max_attitude_deg, 0.1);
}

// The gyroscopic term: Bullet's own is switched off and the world applies
// core's -w x J w, so a blimp spinning about all three axes (J_zz != J_xx)
// turns as core's does. Free rotation is only neutrally stable, so the
// integrators' O(dt) difference (Bullet turns with the new rate, core's
// Euler with the old one, and Bullet carries w in W, core in B) adds up
// instead of decaying: halving dt must halve the gap.
struct SpinGap {
  double attitude_deg = 0;
  double rate_radps = 0;
};

SpinGap SpinBothWays(std::int64_t step_ns) {
  core::VehicleParams p;
  p.buoyancy.f_b_N = p.body.mass_kg * p.body.gravity_mps2;
  WorldParams wp;
  wp.step_ns = step_ns;
  World world(wp);
  BlimpInit init;
  init.p_W_m = {0, 0, 2};
  init.w_B_radps = {0.4, -0.3, 1.5};
  EXPECT_TRUE(world.AddBlimp(1, p, init).ok());
  const core::VehicleModel model(p);
  core::RigidBodyState xc;
  xc.p_W_m = init.p_W_m;
  xc.w_B_radps = init.w_B_radps;
  SpinGap gap;
  const auto n = static_cast<std::int64_t>(std::llround(10.0 / world.dt_s()));
  for (std::int64_t k = 0; k < n; ++k) {
    core::RigidBodyState xb, next;
    EXPECT_TRUE(world.GetState(1, &xb).ok());
    gap.attitude_deg = std::max(gap.attitude_deg, AngleBetween_deg(xb.q_WB, xc.q_WB));
    gap.rate_radps = std::max(gap.rate_radps, (xb.w_B_radps - xc.w_B_radps).norm());
    EXPECT_TRUE(world.Step().ok());
    EXPECT_TRUE(model.EulerStep(xc, Eigen::Vector4d::Zero(), {}, world.dt_s(), &next).ok());
    xc = next;
  }
  return gap;
}

TEST(World, SpinsAsCoreDoes) {
  const SpinGap g1 = SpinBothWays(1'000'000);
  const SpinGap g2 = SpinBothWays(500'000);
  std::printf("spin 10 s at up to 1.6 rad/s: dt 1 ms: attitude gap %.3g deg, rate gap %.3g rad/s; "
              "dt 0.5 ms: %.3g deg, %.3g rad/s\n",
              g1.attitude_deg, g1.rate_radps, g2.attitude_deg, g2.rate_radps);
  EXPECT_LT(g1.attitude_deg, 0.2);
  EXPECT_LT(g1.rate_radps, 1e-2);
  EXPECT_NEAR(g2.attitude_deg / g1.attitude_deg, 0.5, 0.05);  // first order: a scheme gap
  EXPECT_NEAR(g2.rate_radps / g1.rate_radps, 0.5, 0.05);
}

// Fact 2: neutrally buoyant, rotors off, no quadratic drag, released at
// 20 deg of pitch, the blimp is the damped pendulum
//   J theta'' = -d_tau theta' - f_b L_b sin(theta)
// (rotation about the COM only: the net force is zero).
TEST(World, SwingsAsTheDampedPendulum) {
  core::VehicleParams p;
  p.buoyancy.f_b_N = p.body.mass_kg * p.body.gravity_mps2;
  p.drag.drag_coefficient = 0;
  World world;
  BlimpInit init;
  init.p_W_m = {0, 0, 2};
  const double theta0 = 20.0 * core::kDegToRad;
  init.q_WB = Eigen::AngleAxisd(theta0, Eigen::Vector3d::UnitY());
  ASSERT_TRUE(world.AddBlimp(3, p, init).ok());

  // Reference: RK4 at dt/10. Bullet's semi-implicit Euler lags it by about
  // half a step, dt/2 * |theta'|max = 0.5 ms * 1.5 rad/s = 0.044 deg: that
  // integrator-order gap, not a model difference, is what the bound admits.
  const double J = p.body.J_yy_kgm2, d = p.drag.rotational_Nms;
  const double k = p.buoyancy.f_b_N * p.body.L_b_m;
  auto f = [&](double th, double om) { return (-d * om - k * std::sin(th)) / J; };
  double th = theta0, om = 0;
  const int sub = 10;
  const double h = world.dt_s() / sub;

  double max_err_deg = 0;
  double min_pitch_deg = 90;
  for (int step = 0; step <= 6000; ++step) {
    core::RigidBodyState x;
    ASSERT_TRUE(world.GetState(3, &x).ok());
    const Eigen::Matrix3d R = x.q_WB.toRotationMatrix();
    const double pitch = std::atan2(R(0, 2), R(2, 2));
    max_err_deg = std::max(max_err_deg, std::abs(pitch - th) * kRadToDeg);
    min_pitch_deg = std::min(min_pitch_deg, pitch * kRadToDeg);
    ASSERT_TRUE(world.Step().ok());
    for (int i = 0; i < sub; ++i) {
      const double k1t = om, k1o = f(th, om);
      const double k2t = om + 0.5 * h * k1o, k2o = f(th + 0.5 * h * k1t, om + 0.5 * h * k1o);
      const double k3t = om + 0.5 * h * k2o, k3o = f(th + 0.5 * h * k2t, om + 0.5 * h * k2o);
      const double k4t = om + h * k3o, k4o = f(th + h * k3t, om + h * k3o);
      th += h / 6 * (k1t + 2 * k2t + 2 * k3t + k4t);
      om += h / 6 * (k1o + 2 * k2o + 2 * k3o + k4o);
    }
  }
  std::printf("pendulum 6 s: max pitch error %.3g deg (first swing to %.2f deg)\n", max_err_deg,
              min_pitch_deg);
  EXPECT_LT(max_err_deg, 0.05);
  // It swung through, and decayed on the way (0.5 1/s over half a period:
  // to about -14 deg, not -20).
  EXPECT_LT(min_pitch_deg, -12.0);
  EXPECT_GT(min_pitch_deg, -16.0);
}

// Fact 5: same calls, same bits. Three blimps, every obstacle kind, wind,
// contacts, 10 s.
void BuildBusyWorld(World* w) {
  ASSERT_TRUE(w->AddFloor(0.0, Material{0.5, 0.8}).ok());
  ASSERT_TRUE(w->AddCeiling(3.0, Material{0.5, 0.8}).ok());
  PlaneSpec wall;
  wall.normal_W = {-1, 0, 0};
  wall.offset_m = -2.0;  // x = 2
  ASSERT_TRUE(w->AddPlane(wall).ok());
  BoxSpec box;
  box.pose.p_W_m = {-1.5, 0, 0.5};
  box.half_extents_m = {0.3, 0.3, 0.5};
  ASSERT_TRUE(w->AddBox(box).ok());
  CylinderSpec cyl;
  cyl.pose.p_W_m = {0, 1.5, 1.5};
  cyl.radius_m = 0.1;
  cyl.half_height_m = 1.5;
  ASSERT_TRUE(w->AddCylinder(cyl).ok());
  WindowFrameSpec window;
  window.pose.p_W_m = {0, -1.5, 1.25};
  window.pose.q_WO = Eigen::AngleAxisd(core::kPi / 2, Eigen::Vector3d::UnitZ());
  ASSERT_TRUE(w->AddWindowFrame(window).ok());
  ASSERT_TRUE(w->SetWind({0.05, -0.02, 0}).ok());
  const core::VehicleParams p;
  for (BlimpId id = 0; id < 3; ++id) {
    BlimpInit init;
    init.p_W_m = {-0.8 + 0.8 * id, 0.0, 1.2 + 0.3 * id};
    init.v_W_mps = {0.6 - 0.5 * id, 0.3 * (id == 1 ? -1 : 1), 0};
    init.q_WB = Eigen::AngleAxisd(0.1 * id, Eigen::Vector3d(1, 1, 0).normalized());
    ASSERT_TRUE(w->AddBlimp(id, p, init).ok());
    ASSERT_TRUE(w->SetRotorCommand(id, Eigen::Vector4d(0.01, 0.02, 0.015, 0.012 + 0.001 * id)).ok());
  }
}

TEST(World, IsDeterministic) {
  World a, b;
  BuildBusyWorld(&a);
  BuildBusyWorld(&b);
  std::vector<ContactEvent> ca, cb;
  ASSERT_TRUE(a.StepN(10'000, &ca).ok());
  ASSERT_TRUE(b.StepN(10'000, &cb).ok());
  std::printf("determinism: %zu contact events in 10 s\n", ca.size());
  EXPECT_GT(ca.size(), 0u);  // the run is not trivially contact-free
  ASSERT_EQ(ca.size(), cb.size());
  for (std::size_t i = 0; i < ca.size(); ++i) {
    EXPECT_EQ(ca[i].step, cb[i].step);
    EXPECT_EQ(std::memcmp(ca[i].point_W_m.data(), cb[i].point_W_m.data(), 3 * sizeof(double)), 0);
    EXPECT_EQ(std::memcmp(&ca[i].impulse_Ns, &cb[i].impulse_Ns, sizeof(double)), 0);
  }
  for (BlimpId id = 0; id < 3; ++id) {
    core::RigidBodyState xa, xb;
    ASSERT_TRUE(a.GetState(id, &xa).ok());
    ASSERT_TRUE(b.GetState(id, &xb).ok());
    EXPECT_EQ(std::memcmp(xa.p_W_m.data(), xb.p_W_m.data(), 3 * sizeof(double)), 0);
    EXPECT_EQ(std::memcmp(xa.v_W_mps.data(), xb.v_W_mps.data(), 3 * sizeof(double)), 0);
    EXPECT_EQ(std::memcmp(xa.q_WB.coeffs().data(), xb.q_WB.coeffs().data(), 4 * sizeof(double)), 0);
    EXPECT_EQ(std::memcmp(xa.w_B_radps.data(), xb.w_B_radps.data(), 3 * sizeof(double)), 0);
    EXPECT_EQ(std::memcmp(xa.thrust_N.data(), xb.thrust_N.data(), 4 * sizeof(double)), 0);
    EXPECT_TRUE(xa.p_W_m.allFinite());
  }
}

// Fact 6: bad input is refused with a named field, never a crash.
TEST(World, RejectsBadInput) {
  EXPECT_THROW(World(WorldParams{0}), std::invalid_argument);
  WorldParams bad_threshold;
  bad_threshold.restitution_threshold_mps = kNaN;
  EXPECT_THROW(World{bad_threshold}, std::invalid_argument);
  WorldParams bad_margin;
  bad_margin.gondola_margin_m = 0;
  EXPECT_THROW(World{bad_margin}, std::invalid_argument);

  World world;
  const core::VehicleParams p;
  ASSERT_TRUE(world.AddBlimp(1, p, BlimpInit{}).ok());
  EXPECT_STREQ(world.AddBlimp(1, p, BlimpInit{}).field(), "id");

  core::VehicleParams nan_params;
  nan_params.body.mass_kg = kNaN;
  EXPECT_STREQ(world.AddBlimp(2, nan_params, BlimpInit{}).field(), "true_params");
  BlimpInit nan_init;
  nan_init.v_W_mps.y() = kNaN;
  EXPECT_STREQ(world.AddBlimp(2, p, nan_init).field(), "init.v_W_mps");
  BlimpInit zero_q;
  zero_q.q_WB.coeffs().setZero();
  EXPECT_STREQ(world.AddBlimp(2, p, zero_q).field(), "init.q_WB");
  BlimpInit bad_material;
  bad_material.material.restitution = 2;
  EXPECT_STREQ(world.AddBlimp(2, p, bad_material).field(), "material.restitution");
  BlimpInit bad_gondola_material;
  bad_gondola_material.gondola_material.restitution = -0.1;
  EXPECT_STREQ(world.AddBlimp(2, p, bad_gondola_material).field(),
               "gondola_material.restitution");
  bad_gondola_material.gondola_material = Material{0.5, kNaN};
  EXPECT_STREQ(world.AddBlimp(2, p, bad_gondola_material).field(), "gondola_material.friction");
  core::VehicleParams flat_gondola;  // valid for core, thinner than the margin
  flat_gondola.gondola.half_height_m = 0.002;
  EXPECT_STREQ(world.AddBlimp(2, flat_gondola, BlimpInit{}).field(), "true_params.gondola");
  EXPECT_EQ(world.BlimpIds().size(), 1u);

  EXPECT_STREQ(world.SetRotorCommand(99, Eigen::Vector4d::Zero()).field(), "id");
  const Eigen::Vector4d good(0.01, 0.01, 0.01, 0.01);
  ASSERT_TRUE(world.SetRotorCommand(1, good).ok());
  EXPECT_STREQ(world.SetRotorCommand(1, Eigen::Vector4d(0, kNaN, 0, 0)).field(), "thrust_N");
  EXPECT_STREQ(world.SetWind({kNaN, 0, 0}).field(), "wind_W_mps");
  core::RigidBodyState x;
  EXPECT_STREQ(world.GetState(99, &x).field(), "id");
  EXPECT_EQ(world.Model(99), nullptr);
  EXPECT_STREQ(world.StepN(-1).field(), "n");

  BoxSpec box;
  box.half_extents_m.x() = -1;
  EXPECT_FALSE(world.AddBox(box).ok());
  EXPECT_EQ(world.NumObstacles(), 0u);

  // The NaN command was refused: the good one is still flown.
  ASSERT_TRUE(world.StepN(200).ok());
  ASSERT_TRUE(world.GetState(1, &x).ok());
  EXPECT_TRUE(x.p_W_m.allFinite());
  EXPECT_NEAR(x.thrust_N[0], 0.01, 1e-4);  // the lag has converged to it
}

TEST(World, OverlapsReportsTouchingShapesWithoutStepping) {
  // Two balloons (0.4 m semi-axes in x) 0.7 m apart overlap; a third 3 m
  // away touches only the floor it sits in. Nothing moves.
  World world;
  const core::VehicleParams p;
  BlimpInit init;
  init.p_W_m = {0, 0, 1};
  ASSERT_TRUE(world.AddBlimp(1, p, init));
  init.p_W_m = {0.7, 0, 1};
  ASSERT_TRUE(world.AddBlimp(2, p, init));
  init.p_W_m = {3, 0, -p.body.L_b_m};  // the balloon's centre on the floor
  ASSERT_TRUE(world.AddBlimp(3, p, init));
  ObstacleId floor = 0;
  ASSERT_TRUE(world.AddFloor(0, Material{}, &floor));
  const std::vector<Overlap> overlaps = world.Overlaps();
  ASSERT_EQ(overlaps.size(), 2u);
  EXPECT_EQ(overlaps[0].a.kind, BodyRef::Kind::kBlimp);
  EXPECT_EQ(overlaps[0].a.id, 1u);
  EXPECT_EQ(overlaps[0].b.kind, BodyRef::Kind::kBlimp);
  EXPECT_EQ(overlaps[0].b.id, 2u);
  EXPECT_NEAR(overlaps[0].depth_m, 0.1, 0.02);  // 0.8 m of semi-axes at 0.7 m
  EXPECT_EQ(overlaps[0].part_a, VehiclePart::kBalloon);
  EXPECT_EQ(overlaps[0].part_b, VehiclePart::kBalloon);
  EXPECT_EQ(overlaps[1].a.id, 3u);
  EXPECT_EQ(overlaps[1].b.kind, BodyRef::Kind::kObstacle);
  EXPECT_EQ(overlaps[1].b.id, floor);
  // Its balloon is half in the floor, its gondola (L_b below the balloon's
  // centre) wholly: the deepest point, and the part, are the gondola's.
  EXPECT_EQ(overlaps[1].part_a, VehiclePart::kGondola);
  EXPECT_EQ(overlaps[1].part_b, VehiclePart::kNone);
  EXPECT_NEAR(overlaps[1].depth_m,
              p.body.L_b_m - p.gondola.center_z_m + p.gondola.half_height_m, 1e-6);
  EXPECT_EQ(world.steps(), 0);
  // Apart, nothing overlaps.
  World apart;
  init.p_W_m = {0, 0, 1};
  ASSERT_TRUE(apart.AddBlimp(1, p, init));
  init.p_W_m = {0.9, 0, 1};
  ASSERT_TRUE(apart.AddBlimp(2, p, init));
  EXPECT_TRUE(apart.Overlaps().empty());
}

}  // namespace
}  // namespace sblimp::physics
