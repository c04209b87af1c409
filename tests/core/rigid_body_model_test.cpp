// The 3-D model: buoyancy at the centre of lift, tilted rotors with lag,
// linear and quadratic drag, added mass as inertia.
#include "sblimp/core/rigid_body_model.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

namespace sblimp::core {
namespace {

VehicleParams NoQuadraticDrag() {
  VehicleParams p;
  p.drag.drag_coefficient = 0;
  return p;
}

double HoverThrustEach(const VehicleParams& p) {
  return (p.body.mass_kg * p.body.gravity_mps2 - p.buoyancy.f_b_N) /
         (4 * std::cos(p.geometry.eta_deg * kDegToRad));
}

RigidBodyState Simulate(const VehicleModel& model, RigidBodyState x, const Eigen::Vector4d& u,
                        double duration_s, double dt_s = 1e-3) {
  const int steps = static_cast<int>(std::lround(duration_s / dt_s));
  for (int i = 0; i < steps; ++i) EXPECT_TRUE(model.EulerStep(x, u, Environment{}, dt_s, &x));
  return x;
}

TEST(VehicleModel, HoversLevelAtEqualThrusts) {
  for (auto tilt : {TiltDirection::kRadial, TiltDirection::kTangential}) {
    VehicleParams p;
    p.geometry.tilt = tilt;
    const VehicleModel model(p);
    RigidBodyState x;
    x.thrust_N.setConstant(HoverThrustEach(p));
    RigidBodyDerivative dx;
    ASSERT_TRUE(model.Derivative(x, x.thrust_N, Environment{}, &dx));
    EXPECT_NEAR(dx.v_dot_mps2.norm(), 0, 1e-12);
    EXPECT_NEAR(dx.w_dot_radps2.norm(), 0, 1e-12);
    EXPECT_NEAR(dx.thrust_dot_Nps.norm(), 0, 1e-12);
  }
}

TEST(VehicleModel, BuoyancyRightsTheBlimpLikeAPendulum) {
  const VehicleModel model{VehicleParams{}};
  const auto& p = model.params();
  for (double tilt : {-0.8, 0.2, 1.2}) {
    RigidBodyState x;
    x.q_WB = Eigen::AngleAxisd(tilt, Eigen::Vector3d::UnitY());
    BodyWrench w;
    ASSERT_TRUE(model.Wrench(x, Eigen::Vector4d::Zero(), Environment{}, &w));
    EXPECT_NEAR(w.torque_B_Nm.y(), -p.buoyancy.f_b_N * p.body.L_b_m * std::sin(tilt), 1e-12);
    EXPECT_NEAR(w.torque_B_Nm.x(), 0, 1e-12);
    x.q_WB = Eigen::AngleAxisd(tilt, Eigen::Vector3d::UnitX());
    ASSERT_TRUE(model.Wrench(x, Eigen::Vector4d::Zero(), Environment{}, &w));
    EXPECT_NEAR(w.torque_B_Nm.x(), -p.buoyancy.f_b_N * p.body.L_b_m * std::sin(tilt), 1e-12);
  }
}

TEST(VehicleModel, SinksSlowlyOnlyWithQuadraticDrag) {
  // docs/model.md: the linear term alone lets a blimp sink at ~3.9 m/s; with the
  // quadratic term it sinks at ~0.4-0.6 m/s, like a real balloon.
  const VehicleParams linear = NoQuadraticDrag();
  const double weight_net = linear.body.mass_kg * linear.body.gravity_mps2 - linear.buoyancy.f_b_N;
  const VehicleModel linear_model(linear);
  RigidBodyState x = Simulate(linear_model, RigidBodyState{}, Eigen::Vector4d::Zero(), 60);
  EXPECT_NEAR(-x.v_W_mps.z(), weight_net / linear.drag.linear_Nspm, 1e-3);
  EXPECT_NEAR(-x.v_W_mps.z(), 3.9, 0.1);

  const VehicleParams quad;
  const VehicleModel quad_model(quad);
  x = Simulate(quad_model, RigidBodyState{}, Eigen::Vector4d::Zero(), 60);
  // terminal speed: k v^2 + d v = W with k = rho C_d A_z / 2, A_z = pi a b
  const double k = 0.5 * quad.drag.air_density_kgpm3 * quad.drag.drag_coefficient * kPi *
                   quad.balloon.semi_axis_x_m * quad.balloon.semi_axis_y_m;
  const double d = quad.drag.linear_Nspm;
  const double v_terminal = (-d + std::sqrt(d * d + 4 * k * weight_net)) / (2 * k);
  EXPECT_NEAR(-x.v_W_mps.z(), v_terminal, 1e-4);
  EXPECT_GT(v_terminal, 0.4);
  EXPECT_LT(v_terminal, 0.6);
}

TEST(VehicleModel, DragActsRelativeToTheWind) {
  const VehicleModel model{NoQuadraticDrag()};
  RigidBodyState x;
  Environment env;
  env.wind_W_mps = {0.3, 0, 0};
  BodyWrench still, windy;
  ASSERT_TRUE(model.Wrench(x, Eigen::Vector4d::Zero(), Environment{}, &still));
  ASSERT_TRUE(model.Wrench(x, Eigen::Vector4d::Zero(), env, &windy));
  EXPECT_NEAR(windy.force_W_N.x() - still.force_W_N.x(), 0.3 * model.params().drag.linear_Nspm,
              1e-15);
}

TEST(VehicleModel, MotorLagIsFirstOrder) {
  const VehicleModel model{VehicleParams{}};
  const double tau = model.params().rotors.tau_motor_s;
  RigidBodyState x;
  const Eigen::Vector4d u = Eigen::Vector4d::Constant(0.1);
  const double dt = 1e-4;
  const int steps = static_cast<int>(std::lround(tau / dt));
  for (int i = 0; i < steps; ++i) ASSERT_TRUE(model.EulerStep(x, u, Environment{}, dt, &x));
  EXPECT_NEAR(x.thrust_N(0), 0.1 * (1 - std::pow(1 - dt / tau, steps)), 1e-12);
  EXPECT_NEAR(x.thrust_N(0), 0.1 * (1 - std::exp(-1.0)), 2e-4);
  // Commands beyond the limits settle at the limit.
  const RigidBodyState y = Simulate(model, RigidBodyState{}, Eigen::Vector4d::Constant(9), 0.5);
  EXPECT_NEAR(y.thrust_N(2), model.params().rotors.u_max_N, 1e-6);
}

TEST(VehicleModel, AddedMassSlowsAccelerationButNotWeight) {
  VehicleParams p = NoQuadraticDrag();
  p.added_mass.enabled = true;
  const VehicleModel heavy(p);
  const VehicleModel light{NoQuadraticDrag()};
  RigidBodyDerivative a, b;
  ASSERT_TRUE(heavy.Derivative(RigidBodyState{}, Eigen::Vector4d::Zero(), Environment{}, &a));
  ASSERT_TRUE(light.Derivative(RigidBodyState{}, Eigen::Vector4d::Zero(), Environment{}, &b));
  const double m = p.body.mass_kg;
  const double m_a = heavy.added_mass_B_kg().z();
  EXPECT_GT(m_a, 0.5 * 1.2 * 0.127 * 0.8);  // about rho V / 2 or more, oblate
  EXPECT_NEAR(a.v_dot_mps2.z(), b.v_dot_mps2.z() * m / (m + m_a), 1e-12);
}

TEST(VehicleModel, QuaternionStaysUnitAndSpinIsKept) {
  VehicleParams p = NoQuadraticDrag();
  p.drag.rotational_Nms = 0;
  p.buoyancy.f_b_N = 0;  // no restoring torque
  const VehicleModel model(p);
  RigidBodyState x;
  x.w_B_radps = {0, 0, 1.0};
  x = Simulate(model, x, Eigen::Vector4d::Zero(), 2.0);
  EXPECT_NEAR(x.q_WB.norm(), 1, 1e-12);
  EXPECT_NEAR(x.w_B_radps.z(), 1.0, 1e-12);  // torque-free principal-axis spin
  EXPECT_NEAR(std::atan2(2 * x.q_WB.w() * x.q_WB.z(), 1 - 2 * x.q_WB.z() * x.q_WB.z()), 2.0, 1e-3);
}

TEST(VehicleModel, RejectsEachNonFiniteInput) {
  const VehicleModel model{VehicleParams{}};
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double kInf = std::numeric_limits<double>::infinity();
  struct Case {
    const char* field;
    int index;  // coefficient of the field to poison
    void (*poison)(RigidBodyState&, Eigen::Vector4d&, Environment&, int i, double bad);
  };
  using X = RigidBodyState;
  using U = Eigen::Vector4d;
  using E = Environment;
  std::vector<Case> cases;
  for (int i = 0; i < 3; ++i) {
    cases.push_back({"state.p_W_m", i, [](X& x, U&, E&, int k, double b) { x.p_W_m(k) = b; }});
    cases.push_back({"state.v_W_mps", i, [](X& x, U&, E&, int k, double b) { x.v_W_mps(k) = b; }});
    cases.push_back(
        {"state.w_B_radps", i, [](X& x, U&, E&, int k, double b) { x.w_B_radps(k) = b; }});
    cases.push_back(
        {"env.wind_W_mps", i, [](X&, U&, E& e, int k, double b) { e.wind_W_mps(k) = b; }});
  }
  for (int i = 0; i < 4; ++i) {
    cases.push_back(
        {"state.q_WB", i, [](X& x, U&, E&, int k, double b) { x.q_WB.coeffs()(k) = b; }});
    cases.push_back(
        {"state.thrust_N", i, [](X& x, U&, E&, int k, double b) { x.thrust_N(k) = b; }});
    cases.push_back({"u_cmd_N", i, [](X&, U& u, E&, int k, double b) { u(k) = b; }});
  }
  for (const auto& c : cases)
    for (double bad : {nan, kInf, -kInf}) {
      RigidBodyState x;
      Eigen::Vector4d u = Eigen::Vector4d::Constant(0.01);
      Environment env;
      c.poison(x, u, env, c.index, bad);
      RigidBodyState next;
      next.p_W_m.x() = 42;
      const Status s = model.EulerStep(x, u, env, 1e-3, &next);
      EXPECT_FALSE(s) << c.field;
      EXPECT_STREQ(s.field(), c.field);
      EXPECT_EQ(next.p_W_m.x(), 42);
    }
  RigidBodyState zero_q;
  zero_q.q_WB.coeffs().setZero();
  RigidBodyState next;
  EXPECT_STREQ(model.EulerStep(zero_q, Eigen::Vector4d::Zero(), {}, 1e-3, &next).reason(),
               "zero norm");
  EXPECT_STREQ(model.EulerStep(RigidBodyState{}, Eigen::Vector4d::Zero(), {}, nan, &next).field(),
               "dt_s");
}

}  // namespace
}  // namespace sblimp::core
