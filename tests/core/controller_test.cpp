// The SBlimp controllers against the paper's own equations and claims.
#include "sblimp/core/controller.h"

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <new>
#include <utility>
#include <vector>


#include "allocation_counter.h"  // tests/support

namespace sblimp::core {
namespace {

constexpr double kDt = 1e-3;

// ---------------------------------------------------------------- planar ---

struct PlanarLoop {
  explicit PlanarLoop(const PlanarParams& p = PlanarParams{}) : plant(p), controller(p) {}
  // One step: controller on the true state, then explicit Euler.
  PlanarControlOutput Step(PlanarState* x, const Eigen::Vector2d& v_d, double dt = kDt) const {
    PlanarControlOutput out;
    EXPECT_TRUE(controller.Update(*x, PlanarVelocitySetpoint{v_d}, &out));
    EXPECT_TRUE(plant.EulerStep(*x, out.u_N, dt, x));
    return out;
  }
  // The closed loop as one vector field, for higher-order integrators.
  Status ClosedLoop(const PlanarState& x, const Eigen::Vector2d& v_d, PlanarDerivative* dx) const {
    PlanarControlOutput out;
    const Status s = controller.Update(x, PlanarVelocitySetpoint{v_d}, &out);
    return s ? plant.Derivative(x, out.u_N, dx) : s;
  }
  PlanarPlant plant;
  PlanarVelocityController controller;
};

Eigen::Vector2d Gain(const PlanarParams& p) { return {p.gains.k_vx_Nspm, p.gains.k_vz_Nspm}; }
Eigen::Vector2d Drag(const PlanarParams& p) { return {p.drag.x_Nspm, p.drag.z_Nspm}; }
// v_inf = K v_d / (K + D), per axis: where eq. 2DposDynamics settles.
Eigen::Vector2d SteadyVelocity(const PlanarParams& p, const Eigen::Vector2d& v_d) {
  return Gain(p).cwiseProduct(v_d).cwiseQuotient(Gain(p) + Drag(p));
}

TEST(PlanarVelocityController, EulerStepMatchesTheExactDiscreteSolution) {
  // docs/model.md slip 4: v_n = v_inf + (v_0 - v_inf) (1 - (k + d) dt / m)^n.
  const PlanarParams p;
  const PlanarLoop loop(p);
  const Eigen::Vector2d v_d(0.05, 0.02), v0(-0.03, 0.01);
  const Eigen::Vector2d k = Gain(p), d = Drag(p);
  const Eigen::Vector2d v_inf = SteadyVelocity(p, v_d);
  PlanarState x;
  x.v_W_mps = v0;
  x.theta_rad = 0.3;  // swinging: the translational loop must not care
  for (int n = 1; n <= 5000; ++n) {
    const auto out = loop.Step(&x, v_d);
    ASSERT_FALSE(out.saturation.saturated());
    for (int i = 0; i < 2; ++i) {
      const double exact =
          v_inf[i] + (v0[i] - v_inf[i]) * std::pow(1 - (k[i] + d[i]) * kDt / p.body.mass_kg, n);
      ASSERT_NEAR(x.v_W_mps[i], exact, 1e-9) << "axis " << i << " step " << n;
    }
  }
}

// Max velocity error against the continuous solution (corrected eq. velsol)
// over [0, T] under RK4 or Euler at step dt.
double VelsolError(bool rk4, double dt) {
  const PlanarParams p;
  const PlanarLoop loop(p);
  const Eigen::Vector2d v_d(0.05, 0.02), v0(-0.03, 0.01);
  const Eigen::Vector2d k = Gain(p), d = Drag(p);
  const Eigen::Vector2d v_inf = SteadyVelocity(p, v_d);
  PlanarState x;
  x.v_W_mps = v0;
  x.theta_rad = 0.3;
  const auto f = [&](const PlanarState& s, PlanarDerivative* dx) {
    return loop.ClosedLoop(s, v_d, dx);
  };
  double worst = 0;
  const int steps = static_cast<int>(std::lround(0.5 / dt));
  for (int n = 1; n <= steps; ++n) {
    if (rk4) {
      EXPECT_TRUE(Rk4Step(f, x, dt, &x));
    } else {
      PlanarDerivative dx;
      EXPECT_TRUE(f(x, &dx));
      x = Advance(x, dx, dt);
    }
    for (int i = 0; i < 2; ++i) {
      const double exact =
          v_inf[i] + (v0[i] - v_inf[i]) * std::exp(-(k[i] + d[i]) * n * dt / p.body.mass_kg);
      worst = std::max(worst, std::abs(x.v_W_mps[i] - exact));
    }
  }
  return worst;
}

TEST(PlanarVelocityController, HigherOrderStepConvergesToTheContinuousSolution) {
  const double e1 = VelsolError(true, 0.02), e2 = VelsolError(true, 0.01),
               e3 = VelsolError(true, 0.005);
  EXPECT_NEAR(std::log2(e1 / e2), 4.0, 0.35);
  EXPECT_NEAR(std::log2(e2 / e3), 4.0, 0.35);
  EXPECT_LT(e3, 1e-7);
  const double euler1 = VelsolError(false, 0.002), euler2 = VelsolError(false, 0.001);
  EXPECT_NEAR(std::log2(euler1 / euler2), 1.0, 0.1);
}

// The equilibrium pitch under a constant velocity command (docs/model.md slip 5):
// c (cos th F_x + sin th F_z) = f_b L_b sin th, so
// tan th* = c F_x / (f_b L_b - c F_z), with F the steady demanded force.
double EquilibriumPitch(const PlanarParams& p, const Eigen::Vector2d& v_d) {
  const Eigen::Vector2d k = Gain(p);
  const Eigen::Vector2d v_inf = SteadyVelocity(p, v_d);
  const double fx = k.x() * (v_d.x() - v_inf.x());
  const double fz =
      p.body.mass_kg * p.body.gravity_mps2 - p.buoyancy.f_b_N + k.y() * (v_d.y() - v_inf.y());
  const double c = MakePlanarAllocation(p.geometry).coupling_c_m;
  return std::atan2(c * fx, p.buoyancy.f_b_N * p.body.L_b_m - c * fz);
}

TEST(PlanarVelocityController, EquilibriumPitchAtTenCentimetresPerSecond) {
  EXPECT_NEAR(EquilibriumPitch(PlanarParams{}, {0.1, 0}) / kDegToRad, 0.014, 0.0005);  // docs/model.md
  EXPECT_EQ(EquilibriumPitch(PlanarParams{}, {0, 0}), 0.0);
}

TEST(PlanarVelocityController, PitchConvergesFromAnyTiltWithTheClampOn) {
  const PlanarParams p;
  const PlanarLoop loop(p);
  for (const Eigen::Vector2d& v_d : {Eigen::Vector2d(0, 0), Eigen::Vector2d(0.1, 0)}) {
    const double theta_star = EquilibriumPitch(p, v_d);
    for (double theta0 = -1.55; theta0 <= 1.56; theta0 += 0.31) {
      SCOPED_TRACE(testing::Message() << "theta0 " << theta0 << " v_d " << v_d.x());
      PlanarState x;
      x.theta_rad = theta0;
      x.v_W_mps = v_d;
      bool clamped = false;
      for (int n = 0; n < 80000; ++n) clamped |= loop.Step(&x, v_d).saturation.saturated();
      EXPECT_NEAR(x.theta_rad, theta_star, 1e-6);
      EXPECT_NEAR(x.theta_dot_radps, 0, 1e-6);
      // docs/model.md slip 5: beyond ~50 deg a rotor is asked for negative thrust.
      if (std::abs(theta0) > 55 * kDegToRad) {
        EXPECT_TRUE(clamped);
      }
    }
  }
}

struct HeightCase {
  double mass_kg;
  int expected_height_sign;  // +1 rises, -1 sinks, 0 holds
  bool expect_saturation;
};

TEST(PlanarVelocityController, HeightIsLostOutsideTheAnalyticMassBounds) {
  const PlanarParams defaults;
  const double g = defaults.body.gravity_mps2, f_b = defaults.buoyancy.f_b_N;
  const double m_low = f_b / g;                                    // 0.0561 kg
  const double m_high = (f_b + 2 * 0.15 * std::cos(kPi / 4)) / g;  // 0.0777 kg
  const HeightCase cases[] = {
      {m_low - 0.002, +1, true},  // buoyancy beats weight: rotors cannot push down
      {m_low + 0.002, 0, false},  {0.06, 0, false},
      {m_high - 0.002, 0, false}, {m_high + 0.002, -1, true},  // full thrust plus f_b below m g
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.mass_kg);
    PlanarParams p;
    p.body.mass_kg = c.mass_kg;
    const PlanarLoop loop(p);
    PlanarState x;
    bool saturated = false;
    for (int n = 0; n < 20000; ++n)
      saturated |= loop.Step(&x, Eigen::Vector2d::Zero()).saturation.saturated();
    EXPECT_EQ(saturated, c.expect_saturation);
    if (c.expected_height_sign == 0) {
      EXPECT_NEAR(x.r_W_m.y(), 0, 1e-6);
    } else if (c.expected_height_sign > 0) {
      EXPECT_GT(x.r_W_m.y(), 0.5);
    } else {
      EXPECT_LT(x.r_W_m.y(), -0.5);
    }
  }
}

TEST(PlanarVelocityController, RejectsEachNonFiniteInput) {
  const PlanarVelocityController controller{PlanarParams{}};
  struct Case {
    const char* field;
    void (*poison)(PlanarState&, PlanarVelocitySetpoint&, double bad);
  };
  const Case cases[] = {
      {"state.v_W_mps",
       [](PlanarState& x, PlanarVelocitySetpoint&, double b) { x.v_W_mps.x() = b; }},
      {"state.v_W_mps",
       [](PlanarState& x, PlanarVelocitySetpoint&, double b) { x.v_W_mps.y() = b; }},
      {"state.theta_rad",
       [](PlanarState& x, PlanarVelocitySetpoint&, double b) { x.theta_rad = b; }},
      {"setpoint.v_W_mps",
       [](PlanarState&, PlanarVelocitySetpoint& sp, double b) { sp.v_W_mps.x() = b; }},
      {"setpoint.v_W_mps",
       [](PlanarState&, PlanarVelocitySetpoint& sp, double b) { sp.v_W_mps.y() = b; }},
  };
  for (const auto& c : cases)
    for (double bad : {double(NAN), double(INFINITY), -double(INFINITY)}) {
      PlanarState x;
      PlanarVelocitySetpoint sp;
      c.poison(x, sp, bad);
      PlanarControlOutput out;
      out.u_N.setConstant(7);
      const Status s = controller.Update(x, sp, &out);
      EXPECT_FALSE(s);
      EXPECT_STREQ(s.field(), c.field);
      EXPECT_EQ(out.u_N, Eigen::Vector2d::Constant(7));
    }
}

// ------------------------------------------------------------------- 3-D ---

struct VehicleLoop {
  explicit VehicleLoop(const VehicleParams& p = VehicleParams{}) : model(p), controller(p) {}
  void Fly(RigidBodyState* x, const VelocitySetpoint& sp, double duration_s,
           bool* saturated = nullptr) const {
    const int steps = static_cast<int>(std::lround(duration_s / kDt));
    for (int n = 0; n < steps; ++n) {
      ControlOutput out;
      ASSERT_TRUE(controller.Update(*x, sp, &out));
      if (saturated) *saturated |= out.saturation.saturated();
      ASSERT_TRUE(model.EulerStep(*x, out.u_N, Environment{}, kDt, x));
    }
  }
  VehicleModel model;
  VelocityController controller;
};

RigidBodyState AtHover(const VehicleParams& p) {
  RigidBodyState x;
  x.thrust_N.setConstant((p.body.mass_kg * p.body.gravity_mps2 - p.buoyancy.f_b_N) /
                         (4 * std::cos(p.geometry.eta_deg * kDegToRad)));
  return x;
}

TEST(VelocityController, SteadyStateBalancesGainAgainstDrag) {
  // Feedback linearization leaves m v' = K_v (v_d - v) - D(v) v: at steady
  // state the gain force equals the drag, whatever the heading.
  for (double yaw : {0.0, 0.7, -2.5}) {
    const VehicleParams p;
    const VehicleLoop loop(p);
    RigidBodyState x = AtHover(p);
    x.q_WB = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ());
    VelocitySetpoint sp;
    sp.v_W_mps = {0.1, -0.05, 0.02};
    sp.yaw_rad = yaw;
    loop.Fly(&x, sp, 40);
    BodyWrench w;
    ASSERT_TRUE(loop.model.Wrench(x, Eigen::Vector4d::Zero(), Environment{}, &w));
    const Eigen::Vector3d weight_and_drag = w.force_W_N;  // no rotors: gravity+buoyancy+drag
    const Eigen::Vector3d e = sp.v_W_mps - x.v_W_mps;
    const Eigen::Vector3d gain_force(p.gains.k_vxy_Nspm * e.x(), p.gains.k_vxy_Nspm * e.y(),
                                     p.gains.k_vz_Nspm * e.z());
    const Eigen::Vector3d hover(0, 0, p.body.mass_kg * p.body.gravity_mps2 - p.buoyancy.f_b_N);
    EXPECT_TRUE((gain_force + hover + weight_and_drag).isZero(1e-6))
        << (gain_force + hover + weight_and_drag).transpose();
    EXPECT_LT(e.norm(), 0.15 * sp.v_W_mps.norm());
    EXPECT_NEAR(YawOf(x.q_WB), yaw, 0.02);
  }
}

TEST(VelocityController, YawLoopTurnsTheBlimp) {
  VehicleParams p;
  p.geometry.tilt = TiltDirection::kTangential;
  const VehicleLoop loop(p);
  RigidBodyState x = AtHover(p);
  VelocitySetpoint sp;
  sp.yaw_rad = 0.8;
  loop.Fly(&x, sp, 40);
  EXPECT_NEAR(YawOf(x.q_WB), 0.8, 0.01);
  EXPECT_LT(x.v_W_mps.norm(), 1e-3);
}

TEST(VelocityController, HeightIsLostWhenFourRotorsCannotHoldTheWeight) {
  const VehicleParams defaults;
  const double m_high =
      (defaults.buoyancy.f_b_N + 4 * 0.15 * std::cos(kPi / 4)) / defaults.body.gravity_mps2;
  EXPECT_NEAR(m_high, 0.099, 0.001);  // docs/model.md: four rotors hold up to ~0.099 kg
  for (double mass : {0.05, 0.098, m_high + 0.002}) {
    SCOPED_TRACE(mass);
    VehicleParams p;
    p.body.mass_kg = mass;
    const VehicleLoop loop(p);
    RigidBodyState x = AtHover(p);
    x.thrust_N = x.thrust_N.cwiseMax(0).cwiseMin(0.15);
    bool saturated = false;
    loop.Fly(&x, VelocitySetpoint{}, 20, &saturated);
    const bool holds = mass > defaults.buoyancy.f_b_N / defaults.body.gravity_mps2 && mass < m_high;
    EXPECT_EQ(saturated, !holds);
    if (holds) {
      EXPECT_NEAR(x.p_W_m.z(), 0, 0.01);
    } else {
      EXPECT_GT(std::abs(x.p_W_m.z()), 0.3);
    }
  }
}

TEST(TrackingController, ReachesAHoverPoint) {
  const VehicleParams p;
  const VehicleModel model(p);
  const TrackingController tracker(p);
  RigidBodyState x = AtHover(p);
  TrajectorySample ref;
  ref.p_W_m = {0.5, -0.3, 0.2};
  for (int n = 0; n < 60000; ++n) {
    ControlOutput out;
    ASSERT_TRUE(tracker.Update(x, ref, &out));
    ASSERT_TRUE(model.EulerStep(x, out.u_N, Environment{}, kDt, &x));
  }
  EXPECT_LT((x.p_W_m - ref.p_W_m).norm(), 0.01);
}

TEST(TrackingController, BoundsTheCommandedSpeed) {
  const VehicleParams p;
  const TrackingController tracker(p);
  TrajectorySample ref;
  ref.p_W_m = {100, 0, 0};
  VelocitySetpoint v_d;
  ASSERT_TRUE(tracker.VelocityFor(RigidBodyState{}, ref, &v_d));
  EXPECT_NEAR(v_d.v_W_mps.norm(), p.gains.max_speed_mps, 1e-12);
}

TEST(VelocityController, RejectsEachNonFiniteInput) {
  const TrackingController tracker{VehicleParams{}};
  struct Case {
    const char* field;
    int index;
    void (*poison)(RigidBodyState&, TrajectorySample&, int i, double bad);
  };
  using X = RigidBodyState;
  using R = TrajectorySample;
  std::vector<Case> cases = {
      {"reference.yaw_rad", 0, [](X&, R& r, int, double b) { r.yaw_rad = b; }},
      {"reference.yaw_rate_radps", 0, [](X&, R& r, int, double b) { r.yaw_rate_radps = b; }},
  };
  for (int i = 0; i < 3; ++i) {
    cases.push_back({"state.p_W_m", i, [](X& x, R&, int k, double b) { x.p_W_m(k) = b; }});
    cases.push_back({"state.v_W_mps", i, [](X& x, R&, int k, double b) { x.v_W_mps(k) = b; }});
    cases.push_back({"state.w_B_radps", i, [](X& x, R&, int k, double b) { x.w_B_radps(k) = b; }});
    cases.push_back({"reference.p_W_m", i, [](X&, R& r, int k, double b) { r.p_W_m(k) = b; }});
    cases.push_back({"reference.v_W_mps", i, [](X&, R& r, int k, double b) { r.v_W_mps(k) = b; }});
    cases.push_back(
        {"reference.a_W_mps2", i, [](X&, R& r, int k, double b) { r.a_W_mps2(k) = b; }});
  }
  for (int i = 0; i < 4; ++i)
    cases.push_back({"state.q_WB", i, [](X& x, R&, int k, double b) { x.q_WB.coeffs()(k) = b; }});
  for (const auto& c : cases)
    for (double bad : {double(NAN), double(INFINITY), -double(INFINITY)}) {
      RigidBodyState x;
      TrajectorySample ref;
      c.poison(x, ref, c.index, bad);
      ControlOutput out;
      out.u_N.setConstant(7);
      const Status s = tracker.Update(x, ref, &out);
      EXPECT_FALSE(s) << c.field;
      EXPECT_STREQ(s.field(), c.field);
      EXPECT_EQ(out.u_N, Eigen::Vector4d::Constant(7));
    }
  // The velocity setpoint, field by field.
  const VelocityController controller{VehicleParams{}};
  struct SetpointCase {
    const char* field;
    int index;
    void (*poison)(VelocitySetpoint&, int i, double bad);
  };
  std::vector<SetpointCase> sp_cases = {
      {"setpoint.yaw_rad", 0, [](VelocitySetpoint& sp, int, double b) { sp.yaw_rad = b; }},
      {"setpoint.yaw_rate_radps", 0,
       [](VelocitySetpoint& sp, int, double b) { sp.yaw_rate_radps = b; }},
  };
  for (int i = 0; i < 3; ++i) {
    sp_cases.push_back(
        {"setpoint.v_W_mps", i, [](VelocitySetpoint& sp, int k, double b) { sp.v_W_mps(k) = b; }});
    sp_cases.push_back({"setpoint.a_ff_W_mps2", i,
                        [](VelocitySetpoint& sp, int k, double b) { sp.a_ff_W_mps2(k) = b; }});
  }
  for (const auto& c : sp_cases)
    for (double bad : {double(NAN), double(INFINITY), -double(INFINITY)}) {
      VelocitySetpoint sp;
      c.poison(sp, c.index, bad);
      ControlOutput out;
      const Status s = controller.Update(RigidBodyState{}, sp, &out);
      EXPECT_FALSE(s);
      EXPECT_STREQ(s.field(), c.field);
    }
}

// -------------------------------------------------------------- margins ---

TEST(LoopMargins, VehicleGainsKeepMarginWithLagAndDelay) {
  const VehicleParams p;
  const double tau = p.rotors.tau_motor_s, delay = 0.025;
  const auto z =
      VelocityLoopMargins(p.gains.k_vz_Nspm, p.body.mass_kg, p.drag.linear_Nspm, tau, delay);
  const auto xy =
      VelocityLoopMargins(p.gains.k_vxy_Nspm, p.body.mass_kg, p.drag.linear_Nspm, tau, delay);
  EXPECT_GE(z.phase_margin_deg, 45);
  EXPECT_GE(xy.phase_margin_deg, 45);
  EXPECT_GE(z.gain_margin_db, 6);
  // The planar reproduction's vertical gain assumes no lag (docs/model.md).
  const auto repro =
      VelocityLoopMargins(PlanarGains{}.k_vz_Nspm, p.body.mass_kg, p.drag.linear_Nspm, tau, delay);
  EXPECT_LT(repro.phase_margin_deg, 30);
  // No lag, no delay: a first-order loop has at least 90 deg.
  EXPECT_GE(VelocityLoopMargins(1.8, 0.06, 0.01, 0, 0).phase_margin_deg, 90);
}

// ---------------------------------------------------------- allocations ---

TEST(Controllers, ControlStepsAllocateNothing) {
  const PlanarLoop planar;
  const VehicleParams vp;
  const VehicleModel model(vp);
  const TrackingController tracker(vp);
  PlanarState px;
  px.theta_rad = 1.2;  // saturating: the priority path runs too
  RigidBodyState x = AtHover(vp);
  x.q_WB = Eigen::AngleAxisd(1.0, Eigen::Vector3d::UnitX());
  TrajectorySample ref;
  ref.p_W_m = {3, 1, -2};
  const long before = sblimp::test::Allocations();
  for (int n = 0; n < 1000; ++n) {
    PlanarControlOutput pout;
    (void)planar.controller.Update(px, PlanarVelocitySetpoint{{0.5, 0.3}}, &pout);
    (void)planar.plant.EulerStep(px, pout.u_N, kDt, &px);
    ControlOutput out;
    (void)tracker.Update(x, ref, &out);
    (void)model.EulerStep(x, out.u_N, Environment{}, kDt, &x);
  }
  EXPECT_EQ(sblimp::test::Allocations() - before, 0);
}

}  // namespace
}  // namespace sblimp::core

namespace sblimp::core {
namespace {

// The paper's L_b study at L_b = 0.3 m: the 1 m x-z circle at 0.1 m/s for
// 100 s, starting on the reference velocity. Returns the max |pitch| (deg)
// and max velocity error (m/s).
std::pair<double, double> CircleFlight(const PlanarParams& p) {
  const PlanarLoop loop(p);
  CircleSpec spec;
  spec.plane = CirclePlane::kXZ;
  Trajectory circle;
  EXPECT_TRUE(Trajectory::Create(spec, &circle));
  TrajectorySample ref;
  EXPECT_TRUE(circle.Sample(0, &ref));
  PlanarState x;
  x.v_W_mps = {ref.v_W_mps.x(), ref.v_W_mps.z()};
  double max_pitch = 0, max_error = 0;
  for (int n = 0; n < 100000; ++n) {
    EXPECT_TRUE(circle.Sample(n * kDt, &ref));
    const Eigen::Vector2d v_d(ref.v_W_mps.x(), ref.v_W_mps.z());
    max_error = std::max(max_error, (v_d - x.v_W_mps).norm());
    max_pitch = std::max(max_pitch, std::abs(x.theta_rad));
    loop.Step(&x, v_d);
  }
  return {max_pitch / kDegToRad, max_error};
}

TEST(PaperClaims, CircleAtTenCentimetresPerSecondReproductionSet) {
  const auto [pitch_deg, error_mps] = CircleFlight(PlanarParams{});
  EXPECT_LT(pitch_deg, 0.02);  // paper: below 0.02 deg beyond L_b = 0.3 m
  EXPECT_LT(error_mps, 0.01);  // paper: velocity error below 0.01 m/s
}

TEST(PaperClaims, VehicleCutPitchesJustAboveThePapersFigure) {
  // A cut through two opposite rotors of the 3-D X frame: a_x = arm, so
  // c = 0.056 m; docs/model.md: max pitch about 0.022 deg at L_b = 0.3 m.
  PlanarParams cut;
  cut.geometry.a_x_m = XFrameGeometry{}.arm_m;
  const auto [pitch_deg, error_mps] = CircleFlight(cut);
  EXPECT_NEAR(pitch_deg, 0.022, 0.001);
  EXPECT_LT(error_mps, 0.01);
}

}  // namespace
}  // namespace sblimp::core
