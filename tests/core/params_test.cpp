// Parameters: defaults are valid, every field is range-checked by name, and
// the added-mass coefficients match Lamb's classical values.
#include "sblimp/core/params.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <set>
#include <stdexcept>

#include "sblimp/core/planar_model.h"
#include "sblimp/core/rigid_body_model.h"

namespace sblimp::core {
namespace {

template <typename P>
void ExpectEveryFieldChecked(const std::vector<ParamSpec<P>>& table) {
  std::set<std::string> names;
  for (const auto& spec : table) {
    SCOPED_TRACE(spec.name);
    EXPECT_TRUE(names.insert(spec.name).second) << "duplicate name";
    P p;
    EXPECT_GE(spec.get(p), spec.min) << "default below range";
    EXPECT_LE(spec.get(p), spec.max) << "default above range";
    for (double bad : {std::numeric_limits<double>::quiet_NaN(),
                       std::numeric_limits<double>::infinity(), spec.min - 1.0, spec.max + 1.0}) {
      P q;
      spec.ref(q) = bad;
      const auto errors = Validate(q);
      ASSERT_FALSE(errors.empty()) << "accepted " << bad;
      EXPECT_EQ(errors.front().field, spec.name);
    }
  }
}

TEST(Params, DefaultsAreValid) {
  EXPECT_TRUE(Validate(PlanarParams{}).empty()) << Describe(Validate(PlanarParams{}));
  EXPECT_TRUE(Validate(VehicleParams{}).empty()) << Describe(Validate(VehicleParams{}));
}

TEST(Params, EveryPlanarFieldIsRangeCheckedByName) { ExpectEveryFieldChecked(PlanarParamTable()); }
TEST(Params, EveryVehicleFieldIsRangeCheckedByName) {
  ExpectEveryFieldChecked(VehicleParamTable());
}

TEST(Params, PlanarDefaultsAreTheReproductionSet) {
  const PlanarParams p;
  EXPECT_DOUBLE_EQ(p.body.mass_kg, 0.06);
  EXPECT_DOUBLE_EQ(p.buoyancy.f_b_N, 0.55);
  EXPECT_DOUBLE_EQ(p.body.L_b_m, 0.3);
  EXPECT_DOUBLE_EQ(p.rotor_limits.u_max_N, 0.15);
  EXPECT_DOUBLE_EQ(p.gains.k_vx_Nspm, 0.18);
  EXPECT_DOUBLE_EQ(p.gains.k_vz_Nspm, 1.8);
}

TEST(Params, CrossFieldRulesAreChecked) {
  PlanarParams p;
  p.rotor_limits.u_min_N = 0.2;  // above u_max
  auto errors = Validate(p);
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_EQ(errors[0].field, "rotor.u_max_N");
  PlanarParams untilted;
  untilted.geometry.eta_deg = 0;
  errors = Validate(untilted);
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_EQ(errors[0].field, "rotor.eta_deg");
}

TEST(Params, FindParamByName) {
  const auto* spec = FindParam(PlanarParamTable(), "drag.x_Nspm");
  ASSERT_NE(spec, nullptr);
  PlanarParams p;
  spec->ref(p) = 0.03;
  EXPECT_DOUBLE_EQ(p.drag.x_Nspm, 0.03);
  EXPECT_EQ(FindParam(PlanarParamTable(), "drag.nonsense"), nullptr);
}

TEST(Params, ConstructorsThrowNamingTheField) {
  PlanarParams p;
  p.body.mass_kg = std::nan("");
  try {
    PlanarPlant plant(p);
    FAIL() << "accepted NaN mass";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("body.mass_kg"), std::string::npos) << e.what();
  }
  VehicleParams v;
  v.rotors.tau_motor_s = -1;
  EXPECT_THROW(VehicleModel{v}, std::invalid_argument);
}

TEST(Params, AddedMassOfASphereIsHalfTheDisplacedMass) {
  const Eigen::Vector3d k = EllipsoidAddedMassCoefficients(0.3, 0.3, 0.3);
  EXPECT_NEAR(k.x(), 0.5, 1e-6);
  EXPECT_NEAR(k.y(), 0.5, 1e-6);
  EXPECT_NEAR(k.z(), 0.5, 1e-6);
}

TEST(Params, AddedMassOfAProlateSpheroidMatchesLamb) {
  // Lamb, Hydrodynamics sec. 373: a/b = 10 gives k1 = 0.021, k2 = 0.960;
  // a/b = 2 gives k1 = 0.210, k2 = 0.704.
  const Eigen::Vector3d k = EllipsoidAddedMassCoefficients(10, 1, 1);
  EXPECT_NEAR(k.x(), 0.021, 0.001);
  EXPECT_NEAR(k.y(), 0.960, 0.002);
  EXPECT_NEAR(k.z(), 0.960, 0.002);
  const Eigen::Vector3d k2 = EllipsoidAddedMassCoefficients(2, 1, 1);
  EXPECT_NEAR(k2.x(), 0.210, 0.002);
  EXPECT_NEAR(k2.y(), 0.704, 0.002);
}

TEST(Params, OblateBalloonHasMoreAddedMassVertically) {
  const BalloonShape b;
  const Eigen::Vector3d k =
      EllipsoidAddedMassCoefficients(b.semi_axis_x_m, b.semi_axis_y_m, b.semi_axis_z_m);
  EXPECT_GT(k.z(), 0.5);
  EXPECT_LT(k.x(), 0.5);
  EXPECT_NEAR(k.x(), k.y(), 1e-12);
  EXPECT_NEAR(BalloonVolume_m3(b), 0.127, 0.001);  // docs/model.md
}

}  // namespace
}  // namespace sblimp::core
