// Contacts: a blimp bounces off a wall at the combined restitution, two
// blimps collide head-on and keep their total momentum; the whole vehicle
// collides (balloon and gondola), each part with its own material, and a
// contact says which part it touched.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "sblimp/physics/world.h"

namespace sblimp::physics {
namespace {

// Neutral, rotors off, no drag: between contacts a blimp coasts.
core::VehicleParams Coasting(double mass_kg) {
  core::VehicleParams p;
  p.body.mass_kg = mass_kg;
  p.buoyancy.f_b_N = mass_kg * p.body.gravity_mps2;
  p.drag.linear_Nspm = 0;
  p.drag.rotational_Nms = 0;
  p.drag.drag_coefficient = 0;
  return p;
}

// Velocity of the body point at p_W, from the ground truth.
Eigen::Vector3d PointVelocity(const core::RigidBodyState& x, const Eigen::Vector3d& p_W) {
  return x.v_W_mps + (x.q_WB * x.w_B_radps).cross(p_W - x.p_W_m);
}

struct WallCase {
  double balloon_e, wall_e;
  bool box_wall;
};

class WallBounce : public ::testing::TestWithParam<WallCase> {};

// Fact 3: the contact point's normal velocity reverses at e_balloon e_wall.
TEST_P(WallBounce, ReversesAtTheCombinedRestitution) {
  const WallCase c = GetParam();
  World world;
  const Material wall_material{c.wall_e, 0.5};
  ObstacleId wall_id = 0;
  if (c.box_wall) {
    BoxSpec box;  // a thin wall whose face is at x = 1
    box.pose.p_W_m = {1.05, 0, 1.5};
    box.half_extents_m = {0.05, 2, 1.5};
    box.material = wall_material;
    ASSERT_TRUE(world.AddBox(box, &wall_id).ok());
  } else {
    PlaneSpec wall;
    wall.normal_W = {-1, 0, 0};
    wall.offset_m = -1.0;  // x = 1, free space at x < 1
    wall.material = wall_material;
    ASSERT_TRUE(world.AddPlane(wall, &wall_id).ok());
  }
  BlimpInit init;
  init.p_W_m = {0.5, 0, 1.5};
  init.v_W_mps = {0.5, 0, 0};
  init.material = Material{c.balloon_e, 0.3};
  ASSERT_TRUE(world.AddBlimp(4, Coasting(0.06), init).ok());

  std::vector<ContactEvent> events;
  core::RigidBodyState before, after;
  for (int k = 0; k < 2000; ++k) {
    ASSERT_TRUE(world.GetState(4, &before).ok());
    const std::size_t n = events.size();
    ASSERT_TRUE(world.Step(&events).ok());
    if (events.size() > n && n == 0) {
      ASSERT_TRUE(world.GetState(4, &after).ok());
      break;
    }
  }
  ASSERT_EQ(events.size(), 1u);
  const ContactEvent& e = events[0];
  EXPECT_EQ(e.a.kind, BodyRef::Kind::kBlimp);
  EXPECT_EQ(e.a.id, 4u);
  EXPECT_EQ(e.b.kind, BodyRef::Kind::kObstacle);
  EXPECT_EQ(e.b.id, wall_id);
  // Pushed sideways at the balloon's height, the balloon (0.4 m out) meets
  // the wall long before the gondola (0.065 m out) could.
  EXPECT_EQ(e.part_a, VehiclePart::kBalloon);
  EXPECT_EQ(e.part_b, VehiclePart::kNone);
  EXPECT_NEAR(e.normal_W.x(), -1.0, 1e-9);  // from the wall toward the blimp
  EXPECT_NEAR(e.point_W_m.x(), 1.0, 1e-3);
  EXPECT_NEAR(e.point_W_m.z(), 1.5 + 0.35, 1e-3);  // the balloon's equator, L_b up

  // Independently of the event: the ground truth's point velocity along
  // the normal, before and right after the step (pre-step lever arm).
  const Eigen::Vector3d r_pre_W = e.point_W_m;
  core::RigidBodyState after_pre = after;
  after_pre.p_W_m = before.p_W_m;
  const double vn_in = PointVelocity(before, r_pre_W).dot(e.normal_W);
  const double vn_out = PointVelocity(after_pre, r_pre_W).dot(e.normal_W);
  const double expected_e = c.balloon_e * c.wall_e;
  std::printf("wall (%s) e = %.2f x %.2f: in %.4f m/s, out %.4f m/s, ratio %.4f (event %.4f), "
              "impulse %.4g N s\n",
              c.box_wall ? "box" : "plane", c.balloon_e, c.wall_e, -vn_in, vn_out,
              -vn_out / vn_in, e.separating_speed_mps / e.closing_speed_mps, e.impulse_Ns);
  EXPECT_NEAR(e.closing_speed_mps, 0.5, 1e-6);
  EXPECT_NEAR(-vn_in, e.closing_speed_mps, 1e-9);
  EXPECT_NEAR(vn_out, e.separating_speed_mps, 1e-9);
  EXPECT_NEAR(e.separating_speed_mps / e.closing_speed_mps, expected_e, 0.03 * expected_e);
  EXPECT_GT(e.impulse_Ns, 0);

  // The impulse acts L_b above the COM: it mostly sets the blimp swinging
  // (the COM nearly stops), so the balloon swings back and touches again.
  // Every touch bounces at e, each slower than the last; then it leaves.
  ASSERT_TRUE(world.StepN(5000, &events).ok());
  for (std::size_t i = 1; i < events.size(); ++i) {
    std::printf("  touch %zu at %.3f s: in %.4f, out %.4f m/s\n", i,
                static_cast<double>(events[i].step) * world.dt_s(), events[i].closing_speed_mps,
                events[i].separating_speed_mps);
    EXPECT_LT(events[i].closing_speed_mps, events[i - 1].closing_speed_mps);
    EXPECT_EQ(events[i].part_a, VehiclePart::kBalloon);
    EXPECT_NEAR(events[i].separating_speed_mps / events[i].closing_speed_mps, expected_e,
                0.03 * expected_e);
  }
  core::RigidBodyState end;
  ASSERT_TRUE(world.GetState(4, &end).ok());
  EXPECT_LT(end.v_W_mps.x(), 0);
  EXPECT_LT(end.p_W_m.x(), 0.55);
}

INSTANTIATE_TEST_SUITE_P(Materials, WallBounce,
                         ::testing::Values(WallCase{0.8, 1.0, false}, WallCase{0.5, 0.6, false},
                                           WallCase{0.8, 1.0, true}),
                         [](const ::testing::TestParamInfo<WallCase>& param_info) {
                           const WallCase& c = param_info.param;
                           return std::string(c.box_wall ? "Box" : "Plane") + "_e" +
                                  std::to_string(std::lround(100 * c.balloon_e)) + "x" +
                                  std::to_string(std::lround(100 * c.wall_e));
                         });

// A window frame: a blimp whose balloon is aimed at the opening passes
// through untouched; one aimed at a post bounces off it.
TEST(WindowFrame, OpeningLetsABlimpThroughAndAPostBouncesIt) {
  for (const double y_m : {0.0, 1.0}) {
    World world;
    WindowFrameSpec window;
    window.pose.p_W_m = {1.0, 0, 1.25};  // wall in the y-z plane at x = 1
    window.material = Material{1.0, 0.5};
    ASSERT_TRUE(window.Validate().ok());
    ASSERT_TRUE(world.AddWindowFrame(window).ok());
    BlimpInit init;
    // The balloon's centre (L_b above the COM) at the opening's height.
    init.p_W_m = {0, y_m, 1.25 - 0.35};
    init.v_W_mps = {0.25, 0, 0};  // the paper's window-frame hit speed
    ASSERT_TRUE(world.AddBlimp(1, Coasting(0.06), init).ok());
    std::vector<ContactEvent> events;
    ASSERT_TRUE(world.StepN(10'000, &events).ok());
    core::RigidBodyState x;
    ASSERT_TRUE(world.GetState(1, &x).ok());
    if (y_m == 0.0) {
      EXPECT_TRUE(events.empty());
      EXPECT_GT(x.p_W_m.x(), 2.0);  // through the opening
    } else {
      ASSERT_FALSE(events.empty());
      EXPECT_EQ(events[0].b.kind, BodyRef::Kind::kObstacle);
      EXPECT_NEAR(events[0].closing_speed_mps, 0.25, 1e-6);
      EXPECT_NEAR(events[0].separating_speed_mps / events[0].closing_speed_mps, 0.8, 0.024);
      EXPECT_LT(x.p_W_m.x(), 1.0);  // turned back by the post
    }
  }
}

// Lowest point of the gondola's cylinder in W: its centre, less the half
// height along the tilted axis and the radius across it.
double GondolaBottom_m(const core::VehicleParams& p, const core::RigidBodyState& x) {
  const Eigen::Vector3d z_B_W = x.q_WB * Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d centre_W = x.p_W_m + p.gondola.center_z_m * z_B_W;
  const double cos_tilt = std::abs(z_B_W.z());
  const double sin_tilt = std::sqrt(std::max(0.0, 1.0 - cos_tilt * cos_tilt));
  return centre_W.z() - p.gondola.half_height_m * cos_tilt - p.gondola.radius_m * sin_tilt;
}

// A blimp whose motors stopped, with too little lift, sinks onto the floor
// and rests there on its gondola: one landing (a few hops at most, not one
// event per step), the Crazyflie's guards on the floor, never through it
// by more than Bullet's margin, and every contact the gondola's. (Before
// the gondola had a shape, only the balloon collided and the Crazyflie
// rested 0.16 m below the floor.)
TEST(Floor, StoppedBlimpComesToRestOnItsGondola) {
  World world;
  ASSERT_TRUE(world.AddFloor(0.0, Material{0.5, 0.8}).ok());
  core::VehicleParams p;  // defaults: m g - f_b = 0.039 N, quadratic drag on
  BlimpInit init;
  init.p_W_m = {0, 0, 0.5};
  ASSERT_TRUE(world.AddBlimp(1, p, init).ok());  // rotors at zero: motors stopped
  std::vector<ContactEvent> events;
  core::RigidBodyState x;
  double lowest_m = 1e9;
  for (int k = 0; k < 20'000; ++k) {
    ASSERT_TRUE(world.Step(&events).ok());
    ASSERT_TRUE(world.GetState(1, &x).ok());
    lowest_m = std::min(lowest_m, GondolaBottom_m(p, x));
  }
  const double bottom_m = GondolaBottom_m(p, x);
  std::printf("floor: %zu events, COM height %.4f m, gondola bottom %.5f m (lowest %.5f m), "
              "balloon bottom %.4f m, speed %.2g m/s\n",
              events.size(), x.p_W_m.z(), bottom_m, lowest_m,
              x.p_W_m.z() + p.body.L_b_m - p.balloon.semi_axis_z_m, x.v_W_mps.norm());
  ASSERT_GE(events.size(), 1u);
  EXPECT_LE(events.size(), 10u);  // a landing and a few hops, not one per step
  for (const ContactEvent& e : events) {
    EXPECT_EQ(e.part_a, VehiclePart::kGondola);
    EXPECT_EQ(e.part_b, VehiclePart::kNone);
    EXPECT_NEAR(e.normal_W.z(), 1.0, 1e-6);
  }
  EXPECT_NEAR(bottom_m, 0.0, 3e-3);
  EXPECT_GE(lowest_m, -world.params().gondola_margin_m);
  // Upright (the lift above the COM keeps it so), the balloon well clear.
  EXPECT_GT((x.q_WB * Eigen::Vector3d::UnitZ()).z(), 0.999);
  EXPECT_GT(x.p_W_m.z() + p.body.L_b_m - p.balloon.semi_axis_z_m, 0.1);
  EXPECT_LT(x.v_W_mps.norm(), 1e-3);
}

// A drop onto the floor with each part first: the touching point's normal
// velocity reverses at that part's restitution times the floor's, so the
// two parts' materials both show in the measured bounce speeds. The
// gondola falls tilted 5 deg so one point of its rim is unambiguously the
// first to touch; the balloon falls upside down onto its top, straight
// below the COM.
struct DropCase {
  bool upside_down;  // balloon first; upright: gondola first
  VehiclePart part;
};
class FloorDrop : public ::testing::TestWithParam<DropCase> {};

TEST_P(FloorDrop, ReboundsAtThePartsRestitution) {
  const DropCase c = GetParam();
  const double floor_e = 0.9;
  World world;
  ASSERT_TRUE(world.AddFloor(0.0, Material{floor_e, 0.5}).ok());
  core::VehicleParams p = Coasting(0.06);  // no drag
  p.buoyancy.f_b_N = 0.5 * p.body.mass_kg * p.body.gravity_mps2;  // sinks at g / 2
  BlimpInit init;
  init.material = Material{0.8, 0.3};          // balloon
  init.gondola_material = Material{0.5, 0.4};  // gondola
  init.q_WB = c.upside_down
                  ? Eigen::Quaterniond(Eigen::AngleAxisd(core::kPi, Eigen::Vector3d::UnitX()))
                  : Eigen::Quaterniond(Eigen::AngleAxisd(5 * core::kDegToRad, Eigen::Vector3d::UnitY()));
  // The lowest point 0.05 m above the floor.
  core::RigidBodyState at_origin;
  at_origin.q_WB = init.q_WB;
  const double below_com_m = c.upside_down ? p.body.L_b_m + p.balloon.semi_axis_z_m
                                           : -GondolaBottom_m(p, at_origin);
  init.p_W_m = {0, 0, 0.05 + below_com_m};
  ASSERT_TRUE(world.AddBlimp(1, p, init).ok());

  std::vector<ContactEvent> events;
  core::RigidBodyState before, after;
  for (int k = 0; k < 2000 && events.empty(); ++k) {
    ASSERT_TRUE(world.GetState(1, &before).ok());
    ASSERT_TRUE(world.Step(&events).ok());
    ASSERT_TRUE(world.GetState(1, &after).ok());
  }
  ASSERT_EQ(events.size(), 1u);
  const ContactEvent& e = events[0];
  EXPECT_EQ(e.part_a, c.part);
  EXPECT_EQ(e.part_b, VehiclePart::kNone);
  EXPECT_NEAR(e.normal_W.z(), 1.0, 1e-6);
  const double part_e = c.part == VehiclePart::kGondola ? init.gondola_material.restitution
                                                        : init.material.restitution;
  const double expected_e = part_e * floor_e;
  // Independently of the event: the ground truth's velocity of the body
  // point at the contact, before and right after the step (pre-step lever
  // arm), along the normal.
  core::RigidBodyState after_pre = after;
  after_pre.p_W_m = before.p_W_m;
  const double vn_in = -PointVelocity(before, e.point_W_m).dot(e.normal_W);
  const double vn_out = PointVelocity(after_pre, e.point_W_m).dot(e.normal_W);
  std::printf("drop on the %s at (%.4f, %.4f) m: point in %.4f m/s, out %.4f m/s, ratio %.4f "
              "(event %.4f; COM %.4f), set %.2f x %.2f\n",
              c.part == VehiclePart::kGondola ? "gondola" : "balloon", e.point_W_m.x(),
              e.point_W_m.y(), vn_in, vn_out, vn_out / vn_in,
              e.separating_speed_mps / e.closing_speed_mps,
              after.v_W_mps.z() / -before.v_W_mps.z(), part_e, floor_e);
  // A 0.05 m fall at g / 2: sqrt(g 0.05) = 0.70 m/s.
  EXPECT_NEAR(vn_in, std::sqrt(p.body.gravity_mps2 * 0.05), 0.01);
  EXPECT_NEAR(vn_in, e.closing_speed_mps, 1e-9);
  EXPECT_NEAR(vn_out / vn_in, expected_e, 0.03 * expected_e);
  EXPECT_NEAR(e.separating_speed_mps / e.closing_speed_mps, expected_e, 0.03 * expected_e);
  // The other part's restitution would be far outside that.
  const double other_e = (c.part == VehiclePart::kGondola ? init.material.restitution
                                                         : init.gondola_material.restitution) *
                         floor_e;
  EXPECT_GT(std::abs(vn_out / vn_in - other_e), 0.2);
}

INSTANTIATE_TEST_SUITE_P(Parts, FloorDrop,
                         ::testing::Values(DropCase{false, VehiclePart::kGondola},
                                           DropCase{true, VehiclePart::kBalloon}),
                         [](const ::testing::TestParamInfo<DropCase>& param_info) {
                           return std::string(param_info.param.upside_down ? "BalloonFirst"
                                                                           : "GondolaFirst");
                         });

// A low wall (a kerb whose top is below the balloon): pushed sideways into
// it, the blimp touches with its gondola, and bounces at the gondola's
// restitution, not the balloon's.
TEST(Kerb, SidewaysIntoALowWallHitsTheGondola) {
  World world;
  BoxSpec kerb;  // face at x = 1, top at z = 1.05
  kerb.pose.p_W_m = {1.1, 0, 0.55};
  kerb.half_extents_m = {0.1, 2, 0.5};
  kerb.material = Material{1.0, 0.5};
  ASSERT_TRUE(world.AddBox(kerb).ok());
  core::VehicleParams p = Coasting(0.06);
  BlimpInit init;
  init.p_W_m = {0.5, 0, 1.0};  // gondola at 0.9725..1.0075 m, balloon from 1.16 m
  init.v_W_mps = {0.3, 0, 0};
  init.material = Material{0.8, 0.3};
  init.gondola_material = Material{0.5, 0.4};
  ASSERT_TRUE(world.AddBlimp(1, p, init).ok());
  std::vector<ContactEvent> events;
  for (int k = 0; k < 3000 && events.empty(); ++k) ASSERT_TRUE(world.Step(&events).ok());
  ASSERT_EQ(events.size(), 1u);
  const ContactEvent& e = events[0];
  std::printf("kerb: part %d, point (%.4f, %.4f) m, in %.4f m/s, ratio %.4f\n",
              static_cast<int>(e.part_a), e.point_W_m.x(), e.point_W_m.z(), e.closing_speed_mps,
              e.separating_speed_mps / e.closing_speed_mps);
  EXPECT_EQ(e.part_a, VehiclePart::kGondola);
  EXPECT_NEAR(e.point_W_m.x(), 1.0, 1e-3);
  EXPECT_NEAR(e.normal_W.x(), -1.0, 1e-6);
  EXPECT_NEAR(e.closing_speed_mps, 0.3, 1e-6);
  EXPECT_NEAR(e.separating_speed_mps / e.closing_speed_mps, 0.5, 0.03 * 0.5);
}

// A buoyant blimp rises into the ceiling with its balloon's top, however
// long it was away from it (the world skips a plane's narrowphase while a
// blimp is clearly clear of it), and a far floor changes nothing at all.
TEST(Ceiling, BuoyantBlimpRisesIntoItWithItsBalloon) {
  World world, no_planes;
  ASSERT_TRUE(world.AddCeiling(3.0, Material{0.6, 0.7}).ok());
  ASSERT_TRUE(world.AddFloor(-10.0, Material{0.6, 0.7}).ok());
  core::VehicleParams p = Coasting(0.06);
  p.buoyancy.f_b_N = 1.2 * p.body.mass_kg * p.body.gravity_mps2;
  BlimpInit init;
  init.p_W_m = {0, 0, 1.5};  // the balloon's top 0.96 m below the ceiling
  ASSERT_TRUE(world.AddBlimp(1, p, init).ok());
  ASSERT_TRUE(no_planes.AddBlimp(1, p, init).ok());
  std::vector<ContactEvent> events;
  core::RigidBodyState x, y;
  for (int k = 0; k < 5000 && events.empty(); ++k) {
    ASSERT_TRUE(world.Step(&events).ok());
    ASSERT_TRUE(no_planes.Step().ok());
    if (!events.empty()) break;
    ASSERT_TRUE(world.GetState(1, &x).ok());
    ASSERT_TRUE(no_planes.GetState(1, &y).ok());
    ASSERT_EQ(std::memcmp(x.p_W_m.data(), y.p_W_m.data(), 3 * sizeof(double)), 0) << "step " << k;
  }
  ASSERT_EQ(events.size(), 1u);
  EXPECT_EQ(events[0].part_a, VehiclePart::kBalloon);
  EXPECT_NEAR(events[0].normal_W.z(), -1.0, 1e-6);
  EXPECT_NEAR(events[0].point_W_m.z(), 3.0, 1e-3);
  EXPECT_NEAR(events[0].separating_speed_mps / events[0].closing_speed_mps, 0.8 * 0.6,
              0.03 * 0.48);
}

// Fact 4: two blimps of different mass meet head-on and separate; the
// impulses are equal and opposite, so the total momentum is kept.
TEST(Collision, HeadOnKeepsMomentumAndSeparates) {
  World world;
  BlimpInit a, b;
  a.p_W_m = {-0.6, 0, 1.5};
  a.v_W_mps = {0.4, 0, 0};
  b.p_W_m = {0.6, 0, 1.5};
  b.v_W_mps = {-0.2, 0, 0};
  const double m_a = 0.06, m_b = 0.08;
  ASSERT_TRUE(world.AddBlimp(1, Coasting(m_a), a).ok());
  ASSERT_TRUE(world.AddBlimp(2, Coasting(m_b), b).ok());
  const Eigen::Vector3d P0 = m_a * a.v_W_mps + m_b * b.v_W_mps;

  std::vector<ContactEvent> events;
  ASSERT_TRUE(world.StepN(3000, &events).ok());
  core::RigidBodyState xa, xb;
  ASSERT_TRUE(world.GetState(1, &xa).ok());
  ASSERT_TRUE(world.GetState(2, &xb).ok());
  const Eigen::Vector3d P1 = m_a * xa.v_W_mps + m_b * xb.v_W_mps;
  // The impulses act L_b above the COMs, so the balloons swing and may
  // touch again: every touch keeps the momentum and bounces at e.
  ASSERT_GE(events.size(), 1u);
  for (const auto& ev : events)
    EXPECT_NEAR(ev.separating_speed_mps / ev.closing_speed_mps, 0.64, 0.03 * 0.64);
  const ContactEvent& e = events[0];
  EXPECT_EQ(e.a.id, 1u);
  EXPECT_EQ(e.b.id, 2u);
  EXPECT_EQ(e.part_a, VehiclePart::kBalloon);
  EXPECT_EQ(e.part_b, VehiclePart::kBalloon);
  EXPECT_NEAR(e.normal_W.x(), -1.0, 1e-6);
  std::printf("head-on (%zu touches): P before %.6f, after %.6f N s (|dP| %.3g), e = %.4f (set 0.64), "
              "v after %.4f / %.4f m/s\n",
              events.size(), P0.x(), P1.x(), (P1 - P0).norm(), e.separating_speed_mps / e.closing_speed_mps,
              xa.v_W_mps.x(), xb.v_W_mps.x());
  EXPECT_LT((P1 - P0).norm(), 0.01 * P0.norm());
  EXPECT_NEAR(e.closing_speed_mps, 0.6, 1e-6);
  EXPECT_NEAR(e.separating_speed_mps / e.closing_speed_mps, 0.8 * 0.8, 0.03 * 0.64);
  EXPECT_LT(xa.v_W_mps.x(), xb.v_W_mps.x());  // separating
  EXPECT_GT(xb.p_W_m.x() - xa.p_W_m.x(), 0.8);
}

}  // namespace
}  // namespace sblimp::physics
