// Allocation: the paper's A_f and A_tau from geometry, the corrected
// coupling identity (docs/model.md slip 1), the X frame's conditioning, and the
// priority order under demands the rotors cannot meet.
#include "sblimp/core/allocation.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <limits>

namespace sblimp::core {
namespace {

constexpr double kTol = 1e-12;

TEST(PlanarAllocation, MatchesThePapersAf) {
  const PlanarRotorGeometry g;
  const auto a = MakePlanarAllocation(g);
  const double s = std::sin(g.eta_deg * kDegToRad), c = std::cos(g.eta_deg * kDegToRad);
  Eigen::Matrix2d printed;
  printed << s, -s, c, c;
  EXPECT_TRUE(a.A_f.isApprox(printed, kTol)) << a.A_f;
}

TEST(PlanarAllocation, AfInvertibleForEveryTiltAndSingularAtZero) {
  for (double eta = -89.0; eta <= 89.0; eta += 1.0) {
    PlanarRotorGeometry g;
    g.eta_deg = eta;
    const auto a = MakePlanarAllocation(g);
    SCOPED_TRACE(eta);
    if (eta == 0.0) {
      EXPECT_FALSE(a.invertible);
      EXPECT_TRUE(std::isinf(a.condition_number));
      EXPECT_NEAR(a.A_f.determinant(), 0.0, kTol);
    } else {
      EXPECT_TRUE(a.invertible);
      EXPECT_TRUE(std::isfinite(a.condition_number));
      EXPECT_TRUE((a.A_f * a.A_f_inv).isApprox(Eigen::Matrix2d::Identity(), 1e-9));
    }
  }
}

TEST(PlanarAllocation, TorqueIdentityHoldsWithThePhysicalC) {
  for (double eta : {-70.0, -30.0, 10.0, 45.0, 80.0})
    for (double a_x : {0.01, 0.0325, 0.1})
      for (double a_z : {-0.05, -0.01, 0.02}) {
        const PlanarRotorGeometry g{eta, a_x, a_z};
        const auto a = MakePlanarAllocation(g);
        const double e = eta * kDegToRad;
        const double c = a_x / std::tan(e) - a_z;
        EXPECT_NEAR(a.coupling_c_m, c, kTol);
        EXPECT_TRUE(a.A_tau.isApprox(Eigen::RowVector2d(c, 0) * a.A_f, 1e-12));
        // slip 1: A_tau = k [1, -1], the negative of the printed matrix
        const double k = a_x * std::cos(e) - a_z * std::sin(e);
        EXPECT_NEAR(a.A_tau(0), k, kTol);
        EXPECT_NEAR(a.A_tau(1), -k, kTol);
      }
  const auto reproduction = MakePlanarAllocation(PlanarRotorGeometry{});
  EXPECT_NEAR(reproduction.coupling_c_m, 0.0425, 1e-12);  // docs/model.md
}

TEST(PlanarAllocation, UnsaturatedDemandIsMetExactly) {
  const auto a = MakePlanarAllocation(PlanarRotorGeometry{});
  Eigen::Vector2d u;
  PlanarSaturation sat;
  const Eigen::Vector2d f_h(0.01, -0.002), f_v(0.003, 0.05);
  ASSERT_TRUE(AllocatePlanar(a, RotorLimits{}, AllocationPolicy::kPrioritized, f_h, f_v, &u, &sat));
  EXPECT_FALSE(sat.saturated());
  EXPECT_TRUE((a.A_f * u).isApprox(f_h + f_v, 1e-12));
}

TEST(PlanarAllocation, HorizontalGivesWayBeforeVertical) {
  const auto a = MakePlanarAllocation(PlanarRotorGeometry{});
  const RotorLimits lim;
  Eigen::Vector2d u;
  PlanarSaturation sat;
  // Level blimp: hover force plus a horizontal demand no rotor pair can make.
  const Eigen::Vector2d f_h(0.3, 0), f_v(0, 0.04);
  ASSERT_TRUE(AllocatePlanar(a, lim, AllocationPolicy::kPrioritized, f_h, f_v, &u, &sat));
  EXPECT_TRUE(sat.saturated());
  EXPECT_LT(sat.horizontal_scale, 1);
  EXPECT_GT(sat.horizontal_scale, 0);
  EXPECT_DOUBLE_EQ(sat.vertical_scale, 1);
  const Eigen::Vector2d f = a.A_f * u;
  EXPECT_NEAR(f.y(), 0.04, 1e-12);                        // vertical kept
  EXPECT_NEAR(f.x(), sat.horizontal_scale * 0.3, 1e-12);  // horizontal scaled
  EXPECT_TRUE(u.minCoeff() >= lim.u_min_N - kTol && u.maxCoeff() <= lim.u_max_N + kTol);
  EXPECT_NEAR(std::max(u.maxCoeff() - lim.u_max_N, lim.u_min_N - u.minCoeff()), 0, 1e-12)
      << "the scale is the largest feasible one: a rotor sits on a limit";
  // Clamping each rotor instead loses height.
  ASSERT_TRUE(AllocatePlanar(a, lim, AllocationPolicy::kClampEachRotor, f_h, f_v, &u, &sat));
  EXPECT_GT(std::abs((a.A_f * u).y() - 0.04), 0.01);
}

TEST(PlanarAllocation, VerticalGivesWayLast) {
  const auto a = MakePlanarAllocation(PlanarRotorGeometry{});
  Eigen::Vector2d u;
  PlanarSaturation sat;
  ASSERT_TRUE(AllocatePlanar(a, RotorLimits{}, AllocationPolicy::kPrioritized,
                             Eigen::Vector2d(0.05, 0), Eigen::Vector2d(0, 0.5), &u, &sat));
  EXPECT_EQ(sat.horizontal_scale, 0);
  EXPECT_LT(sat.vertical_scale, 1);
  EXPECT_EQ(sat.above_max_mask, 0b11);
  EXPECT_NEAR(u(0), 0.15, 1e-12);
  EXPECT_NEAR(u(1), 0.15, 1e-12);
  EXPECT_NEAR(sat.demanded_N.maxCoeff() - 0.15, sat.excess_N.maxCoeff(), 1e-12);
}

TEST(PlanarAllocation, RejectsNonFiniteDemand) {
  const auto a = MakePlanarAllocation(PlanarRotorGeometry{});
  Eigen::Vector2d u(7, 7);
  PlanarSaturation sat;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  auto s = AllocatePlanar(a, {}, AllocationPolicy::kPrioritized, Eigen::Vector2d(nan, 0),
                          Eigen::Vector2d::Zero(), &u, &sat);
  EXPECT_FALSE(s);
  EXPECT_STREQ(s.field(), "f_B_horizontal_N");
  s = AllocatePlanar(a, {}, AllocationPolicy::kPrioritized, Eigen::Vector2d::Zero(),
                     Eigen::Vector2d(0, INFINITY), &u, &sat);
  EXPECT_STREQ(s.field(), "f_B_vertical_N");
  EXPECT_EQ(u, Eigen::Vector2d(7, 7)) << "output untouched on rejection";
}

// ------------------------------------------------------------------- 3-D ---

XFrameGeometry Tilt(TiltDirection d) {
  XFrameGeometry g;
  g.tilt = d;
  return g;
}

// The largest yaw torque the rotors can add to the hover force.
double YawAuthorityAtHover(const XFrameAllocation& a, const VehicleParams& p) {
  const double hover_N = p.body.mass_kg * p.body.gravity_mps2 - p.buoyancy.f_b_N;
  Eigen::Vector4d u;
  XFrameSaturation sat;
  EXPECT_TRUE(AllocateXFrame(a, p.rotors, AllocationPolicy::kPrioritized, Eigen::Vector3d::Zero(),
                             Eigen::Vector3d(0, 0, hover_N), 1.0, &u, &sat));
  return (a.A_ctrl * u)(3);
}

TEST(XFrameAllocation, RadialTiltIsPoorlyConditionedForYaw) {
  const auto a = MakeXFrameAllocation(Tilt(TiltDirection::kRadial));
  EXPECT_TRUE(a.invertible);
  EXPECT_NEAR(a.condition_number, 170, 15);  // docs/model.md: ~170
  const double yaw = YawAuthorityAtHover(a, VehicleParams{});
  EXPECT_NEAR(yaw, 0.2e-3, 0.05e-3);  // docs/model.md: about 0.2 mN m
}

TEST(XFrameAllocation, TangentialTiltGivesTenTimesTheYaw) {
  const auto a = MakeXFrameAllocation(Tilt(TiltDirection::kTangential));
  EXPECT_NEAR(a.condition_number, 19, 3);  // docs/model.md: ~19
  const double yaw = YawAuthorityAtHover(a, VehicleParams{});
  EXPECT_NEAR(yaw, 2e-3, 0.6e-3);  // docs/model.md: about 2 mN m
}

TEST(XFrameAllocation, EqualThrustsGivePureLift) {
  for (auto d : {TiltDirection::kRadial, TiltDirection::kTangential}) {
    const auto a = MakeXFrameAllocation(Tilt(d));
    const Eigen::Matrix<double, 6, 1> w = a.A_wrench * Eigen::Vector4d::Constant(0.1);
    EXPECT_NEAR(w(2), 0.4 * std::cos(kPi / 4), kTol);
    EXPECT_NEAR(w.head<2>().norm(), 0, kTol);
    EXPECT_NEAR(w.tail<3>().norm(), 0, 1e-12);
  }
}

TEST(XFrameAllocation, RadialTorqueRowsAreThePlanarCoupling) {
  // A body-x force from the radial frame comes with the pitch torque the
  // planar identity predicts for a cut through that axis: tau_y = -c f_x
  // (3-D pitch is the negative of the planar theta). With k_m = 0: the
  // rotors' drag torque adds a k_m-sized pitch term of its own.
  XFrameGeometry g;
  g.k_m_m = 0;
  const auto a = MakeXFrameAllocation(g);
  Eigen::Vector4d u;
  XFrameSaturation sat;
  VehicleRotors wide;
  wide.u_min_N = -1;
  wide.u_max_N = 1;
  ASSERT_TRUE(AllocateXFrame(a, wide, AllocationPolicy::kPrioritized, Eigen::Vector3d(0.01, 0, 0),
                             Eigen::Vector3d::Zero(), 0, &u, &sat));
  const Eigen::Matrix<double, 6, 1> w = a.A_wrench * u;
  const double eta = g.eta_deg * kDegToRad;
  const double c_cut = g.arm_m / std::tan(eta) - g.a_z_m;  // ~0.056 m, docs/model.md
  EXPECT_NEAR(c_cut, 0.056, 0.001);
  EXPECT_NEAR(w(4), -c_cut * 0.01, 1e-12);
}

TEST(XFrameAllocation, NullSpaceChangesOnlyTorque) {
  const auto a = MakeXFrameAllocation(XFrameGeometry{});
  EXPECT_NEAR((a.A_wrench.topRows<3>() * a.null_f).norm(), 0, kTol);
  EXPECT_NEAR(std::abs(a.null_f.dot(Eigen::Vector4d(1, -1, 1, -1).normalized())), 1, 1e-12);
  EXPECT_GT(std::abs(a.yaw_per_null_Nm), 0);
}

struct XCase {
  Eigen::Vector3d f_h, f_v;
  double tau_z;
};

TEST(XFrameAllocation, YawGivesWayFirstAndTheForceIsKept) {
  const auto a = MakeXFrameAllocation(XFrameGeometry{});
  const VehicleRotors lim;
  Eigen::Vector4d u;
  XFrameSaturation sat;
  const Eigen::Vector3d f_h(0.01, -0.005, 0), f_v(0, 0, 0.05);
  ASSERT_TRUE(AllocateXFrame(a, lim, AllocationPolicy::kPrioritized, f_h, f_v, 0.01, &u, &sat));
  EXPECT_TRUE(sat.saturated());
  EXPECT_TRUE((a.A_ctrl * u).head<3>().isApprox(f_h + f_v, 1e-12));
  EXPECT_GT(sat.yaw_scale, 0);
  EXPECT_LT(sat.yaw_scale, 0.1);
  EXPECT_EQ(sat.horizontal_scale, 1);
  EXPECT_EQ(sat.vertical_scale, 1);
  EXPECT_GE(u.minCoeff(), lim.u_min_N - kTol);
  EXPECT_LE(u.maxCoeff(), lim.u_max_N + kTol);
  EXPECT_NEAR(std::min(u.minCoeff() - lim.u_min_N, lim.u_max_N - u.maxCoeff()), 0, 1e-12);
}

TEST(XFrameAllocation, HorizontalGivesWaySecondKeepingItsDirection) {
  const auto a = MakeXFrameAllocation(XFrameGeometry{});
  const VehicleRotors lim;
  Eigen::Vector4d u;
  XFrameSaturation sat;
  const Eigen::Vector3d f_h(0.3, 0.2, 0), f_v(0, 0, 0.05);
  ASSERT_TRUE(AllocateXFrame(a, lim, AllocationPolicy::kPrioritized, f_h, f_v, 1e-4, &u, &sat));
  const Eigen::Vector3d f = (a.A_ctrl * u).head<3>();
  EXPECT_GT(sat.horizontal_scale, 0);
  EXPECT_LT(sat.horizontal_scale, 1);
  EXPECT_NEAR(f.z(), 0.05, 1e-12);
  EXPECT_TRUE(f.head<2>().isApprox(sat.horizontal_scale * f_h.head<2>(), 1e-9));
  EXPECT_GE(u.minCoeff(), lim.u_min_N - kTol);
  EXPECT_LE(u.maxCoeff(), lim.u_max_N + kTol);
  // Clamping each rotor instead turns the force away from the demand.
  ASSERT_TRUE(AllocateXFrame(a, lim, AllocationPolicy::kClampEachRotor, f_h, f_v, 1e-4, &u, &sat));
  const Eigen::Vector3d clamped = (a.A_ctrl * u).head<3>();
  EXPECT_GT(std::abs(clamped.z() - 0.05), 0.01);
}

TEST(XFrameAllocation, VerticalGivesWayLast) {
  const auto a = MakeXFrameAllocation(XFrameGeometry{});
  Eigen::Vector4d u;
  XFrameSaturation sat;
  ASSERT_TRUE(AllocateXFrame(a, VehicleRotors{}, AllocationPolicy::kPrioritized,
                             Eigen::Vector3d(0.02, 0, 0), Eigen::Vector3d(0, 0, 1.0), 0, &u, &sat));
  EXPECT_EQ(sat.horizontal_scale, 0);
  EXPECT_NEAR(sat.vertical_scale, 4 * 0.15 * std::cos(kPi / 4) / 1.0, 1e-9);
  EXPECT_EQ(sat.above_max_mask, 0b1111);
  EXPECT_TRUE(u.isApprox(Eigen::Vector4d::Constant(0.15), 1e-12));
}

TEST(XFrameAllocation, RejectsEachNonFiniteInput) {
  const auto a = MakeXFrameAllocation(XFrameGeometry{});
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const struct {
    XCase c;
    const char* field;
  } cases[] = {
      {{Eigen::Vector3d(nan, 0, 0), Eigen::Vector3d::Zero(), 0}, "f_B_horizontal_N"},
      {{Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, -INFINITY), 0}, "f_B_vertical_N"},
      {{Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), nan}, "tau_z_Nm"},
  };
  for (const auto& k : cases) {
    Eigen::Vector4d u = Eigen::Vector4d::Constant(9);
    XFrameSaturation sat;
    const auto s = AllocateXFrame(a, {}, AllocationPolicy::kPrioritized, k.c.f_h, k.c.f_v,
                                  k.c.tau_z, &u, &sat);
    EXPECT_FALSE(s);
    EXPECT_STREQ(s.field(), k.field);
    EXPECT_EQ(u, Eigen::Vector4d::Constant(9));
  }
}

}  // namespace
}  // namespace sblimp::core
