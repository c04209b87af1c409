// Tests for sblimp/core/trajectory.h: each test states one fact about the
// reference paths (derivatives, geometry, the paper's formulas and slips,
// and every rejected input).
#include "sblimp/core/trajectory.h"

#include "sblimp/core/flight_computer.h"

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <functional>
#include <limits>
#include <new>
#include <string>
#include <vector>

// Counts heap allocations so a test can show that sampling allocates nothing.
namespace {
std::atomic<long> g_allocations{0};
}  // namespace
// Kept out of line so the compiler does not pair an inlined free() with a
// call to operator new and warn (-Wmismatched-new-delete).
[[gnu::noinline]] void* operator new(std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
[[gnu::noinline]] void* operator new[](std::size_t n) { return operator new(n); }
[[gnu::noinline]] void operator delete(void* p) noexcept { std::free(p); }
[[gnu::noinline]] void operator delete[](void* p) noexcept { std::free(p); }
[[gnu::noinline]] void operator delete(void* p, std::size_t) noexcept { std::free(p); }
[[gnu::noinline]] void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

namespace sblimp::core {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

Trajectory Make(const TrajectorySpec& spec) {
  Trajectory t;
  const Status st = Trajectory::Create(spec, &t);
  EXPECT_TRUE(st.ok()) << st.field() << ": " << st.reason();
  return t;
}

TrajectorySample At(const Trajectory& traj, double t_s) {
  TrajectorySample s;
  const Status st = traj.Sample(t_s, &s);
  EXPECT_TRUE(st.ok()) << "t=" << t_s << " " << st.field() << ": " << st.reason();
  return s;
}

double WrapPi(double a) { return std::remainder(a, 2.0 * kPi); }

// ------------------------------------------------------------ test paths

CircleSpec XyCircle() {
  CircleSpec c;
  c.center_W_m = {0.5, -1.0, 1.2};
  c.radius_m = 1.5;
  c.speed_mps = 0.3;
  c.start_phase_rad = 0.4;
  c.yaw.mode = YawMode::kFaceVelocity;
  return c;
}

CircleSpec PaperXzCircle(double speed_mps, double radius_m) {
  CircleSpec c;
  c.center_W_m = {0.0, 0.0, 1.0};
  c.radius_m = radius_m;
  c.speed_mps = speed_mps;
  c.plane = CirclePlane::kXZ;
  return c;
}

CircleSpec YzCircleBackwards() {
  CircleSpec c;
  c.center_W_m = {-0.3, 0.2, 1.5};
  c.radius_m = 0.7;
  c.speed_mps = 0.5;
  c.plane = CirclePlane::kYZ;
  c.start_phase_rad = -1.0;
  c.direction = TurnDirection::kNegative;
  c.yaw.yaw_rad = 0.25;
  return c;
}

HelixSpec PaperHelix() {  // the defaults: slip 7 made consistent
  HelixSpec h;
  h.center_xy_W_m = {0.5, -0.2};
  h.yaw.mode = YawMode::kFaceVelocity;
  return h;
}

HelixSpec FastDescendingHelix() {
  HelixSpec h;
  h.center_xy_W_m = {1.0, 1.0};
  h.radius_m = 0.8;
  h.z_start_m = 2.0;
  h.z_end_m = 1.0;
  h.speed_start_mps = 0.5;
  h.speed_end_mps = 0.1;
  h.duration_s = 20.0;
  h.start_phase_rad = 2.0;
  h.direction = TurnDirection::kNegative;
  return h;
}

FigureEightSpec Eight() {
  FigureEightSpec f;
  f.center_W_m = {1.0, 2.0, 1.0};
  f.half_width_m = 1.2;
  f.half_height_m = 0.6;
  f.period_s = 30.0;
  f.yaw.mode = YawMode::kFaceVelocity;
  return f;
}

// Segment lengths 1, 2, 1.5 at 0.5 m/s: points reached at 0, 2, 6, 9 s.
WaypointsSpec Square() {
  WaypointsSpec w;
  w.points_W_m = {{0, 0, 1}, {1, 0, 1}, {1, 2, 1}, {1, 2, 2.5}};
  w.cruise_speed_mps = 0.5;
  w.yaw.mode = YawMode::kFaceVelocity;
  return w;
}
const std::vector<double> kSquareKnots_s = {0.0, 2.0, 6.0, 9.0};

struct Case {
  const char* name;
  TrajectorySpec spec;
  double t_max_s;               // sample times in (0, t_max_s]
  std::vector<double> kinks_s;  // velocity steps: keep finite differences away
};

std::vector<Case> AllKinds() {
  HoverSpec hover;
  hover.p_W_m = {1, 2, 3};
  hover.yaw_rad = 0.7;
  return {
      {"hover", hover, 50.0, {}},
      {"circle_xy", XyCircle(), 80.0, {}},
      {"circle_xz_paper", PaperXzCircle(0.1, 1.0), 130.0, {}},
      {"circle_yz_backwards", YzCircleBackwards(), 40.0, {}},
      {"helix_paper", PaperHelix(), 600.0, {540.0}},
      {"helix_descending", FastDescendingHelix(), 30.0, {20.0}},
      {"figure_eight", Eight(), 95.0, {}},
      {"waypoints", Square(), 15.0, kSquareKnots_s},
  };
}

std::vector<double> SampleTimes(const Case& c, double h_s) {
  std::vector<double> ts;
  const int n = 397;
  for (int k = 0; k < n; ++k) {
    const double t = 1e-3 + c.t_max_s * (k + 0.37) / n;
    bool near_kink = false;
    for (double kink : c.kinks_s) near_kink = near_kink || std::abs(t - kink) < 10 * h_s;
    if (!near_kink) ts.push_back(t);
  }
  return ts;
}

// ---------------------------------------------------- derivatives (all kinds)

TEST(Trajectory, VelocityIsTheTimeDerivativeOfPositionForEveryKind) {
  const double h = 1e-4;
  for (const Case& c : AllKinds()) {
    const Trajectory traj = Make(c.spec);
    for (double t : SampleTimes(c, h)) {
      const Eigen::Vector3d fd = (At(traj, t + h).p_W_m - At(traj, t - h).p_W_m) / (2 * h);
      const Eigen::Vector3d v = At(traj, t).v_W_mps;
      ASSERT_LT((fd - v).cwiseAbs().maxCoeff(), 1e-6) << c.name << " t=" << t;
    }
  }
}

TEST(Trajectory, AccelerationIsTheTimeDerivativeOfVelocityForEveryKind) {
  const double h = 1e-4;
  for (const Case& c : AllKinds()) {
    const Trajectory traj = Make(c.spec);
    for (double t : SampleTimes(c, h)) {
      const Eigen::Vector3d fd = (At(traj, t + h).v_W_mps - At(traj, t - h).v_W_mps) / (2 * h);
      const Eigen::Vector3d a = At(traj, t).a_W_mps2;
      ASSERT_LT((fd - a).cwiseAbs().maxCoeff(), 1e-6) << c.name << " t=" << t;
    }
  }
}

TEST(Trajectory, YawRateIsTheTimeDerivativeOfYawForEveryKind) {
  const double h = 1e-4;
  for (const Case& c : AllKinds()) {
    const Trajectory traj = Make(c.spec);
    for (double t : SampleTimes(c, h)) {
      const double fd = WrapPi(At(traj, t + h).yaw_rad - At(traj, t - h).yaw_rad) / (2 * h);
      ASSERT_NEAR(fd, At(traj, t).yaw_rate_radps, 1e-6) << c.name << " t=" << t;
    }
  }
}

TEST(Trajectory, FaceVelocityYawPointsAlongTheHorizontalVelocity) {
  for (const Case& c : AllKinds()) {
    const Trajectory traj = Make(c.spec);
    for (double t : SampleTimes(c, 1e-4)) {
      const TrajectorySample s = At(traj, t);
      if (s.v_W_mps.head<2>().norm() < 1e-9) continue;
      const bool faces = std::visit(
          [](const auto& spec) {
            if constexpr (std::is_same_v<std::decay_t<decltype(spec)>, HoverSpec>)
              return false;
            else
              return spec.yaw.mode == YawMode::kFaceVelocity;
          },
          c.spec);
      if (!faces) continue;
      EXPECT_NEAR(WrapPi(s.yaw_rad - std::atan2(s.v_W_mps.y(), s.v_W_mps.x())), 0.0, 1e-12)
          << c.name << " t=" << t;
    }
  }
}

TEST(Trajectory, EveryKindAcceptsTimeZero) {
  for (const Case& c : AllKinds()) {
    TrajectorySample s;
    EXPECT_TRUE(Make(c.spec).Sample(0.0, &s).ok()) << c.name;
  }
}

TEST(Trajectory, SamplingAllocatesNothing) {
  // The counter does see allocations: building waypoint tables allocates.
  const long at_start = g_allocations.load();
  const Trajectory built = Make(Square());
  EXPECT_GT(g_allocations.load(), at_start);
  for (const Case& c : AllKinds()) {
    const Trajectory traj = Make(c.spec);
    TrajectorySample s;
    double sum = 0.0;
    const long before = g_allocations.load();
    for (int k = 0; k < 2000; ++k) {
      if (traj.Sample(0.01 * k, &s).ok()) sum += s.p_W_m.sum();
    }
    EXPECT_EQ(g_allocations.load() - before, 0) << c.name;
    EXPECT_TRUE(std::isfinite(sum));
  }
}

// ----------------------------------------------------------------- hover

TEST(Trajectory, DefaultHoverHoldsTheOriginAtRest) {
  const TrajectorySample s = At(Make(HoverSpec{}), 12.0);
  EXPECT_EQ(s.p_W_m, Eigen::Vector3d::Zero());
  EXPECT_EQ(s.v_W_mps, Eigen::Vector3d::Zero());
  EXPECT_EQ(s.a_W_mps2, Eigen::Vector3d::Zero());
  EXPECT_EQ(s.yaw_rad, 0.0);
  EXPECT_EQ(s.yaw_rate_radps, 0.0);
  EXPECT_FALSE(Make(HoverSpec{}).end_time_s().has_value());
}

// ---------------------------------------------------------------- circle

TEST(TrajectoryCircle, SpeedIsTheSetSpeedAndDistanceToCentreIsTheRadiusInEveryPlane) {
  for (const CircleSpec& c : {XyCircle(), PaperXzCircle(0.31, 1.0), YzCircleBackwards()}) {
    const Trajectory traj = Make(c);
    const int normal = c.plane == CirclePlane::kXY ? 2 : (c.plane == CirclePlane::kXZ ? 1 : 0);
    for (int k = 0; k < 300; ++k) {
      const double t = 0.37 * k;
      const TrajectorySample s = At(traj, t);
      EXPECT_NEAR(s.v_W_mps.norm(), c.speed_mps, 1e-12);
      EXPECT_NEAR((s.p_W_m - c.center_W_m).norm(), c.radius_m, 1e-12);
      EXPECT_EQ(s.p_W_m[normal], c.center_W_m[normal]);  // stays in its plane
      EXPECT_EQ(s.v_W_mps[normal], 0.0);
      EXPECT_NEAR(s.a_W_mps2.norm(), c.speed_mps * c.speed_mps / c.radius_m, 1e-12);
      EXPECT_NEAR(s.v_W_mps.dot(s.p_W_m - c.center_W_m), 0.0, 1e-12);  // tangent
    }
  }
}

TEST(TrajectoryCircle, PlanarXzVelocityIsExactlyThePapersCorrectedFormula) {
  // docs/model.md slip 3: v_d(t) = v [-sin(v t / R), cos(v t / R)] in (x, z).
  for (double v : {0.01, 0.1, 0.31, 0.6, 2.0}) {
    for (double r : {1.0, 0.3, 2.5}) {
      const Trajectory traj = Make(PaperXzCircle(v, r));
      for (int k = 0; k < 500; ++k) {
        const double t = 0.2 * k + 0.013;
        const TrajectorySample s = At(traj, t);
        EXPECT_EQ(s.v_W_mps.x(), v * (-std::sin(v * t / r))) << "v=" << v << " t=" << t;
        EXPECT_EQ(s.v_W_mps.y(), 0.0);
        EXPECT_EQ(s.v_W_mps.z(), v * std::cos(v * t / r)) << "v=" << v << " t=" << t;
      }
    }
  }
}

TEST(TrajectoryCircle, PlanarXzStartsAtCentrePlusRadiusMovingUp) {
  const CircleSpec c = PaperXzCircle(0.1, 1.0);
  const TrajectorySample s = At(Make(c), 0.0);
  EXPECT_EQ(s.p_W_m, c.center_W_m + Eigen::Vector3d(1.0, 0.0, 0.0));
  EXPECT_EQ(s.v_W_mps, Eigen::Vector3d(0.0, 0.0, 0.1));  // v(0) = v_d(0) = [0, v]
}

TEST(TrajectoryCircle, StartPhaseAndDirectionSetStartPointAndSense) {
  CircleSpec c;
  c.radius_m = 2.0;
  c.speed_mps = 0.5;
  c.start_phase_rad = kPi / 2;
  const TrajectorySample ccw = At(Make(c), 0.0);
  EXPECT_NEAR((ccw.p_W_m - Eigen::Vector3d(0, 2, 0)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((ccw.v_W_mps - Eigen::Vector3d(-0.5, 0, 0)).norm(), 0.0, 1e-12);
  c.direction = TurnDirection::kNegative;
  const TrajectorySample cw = At(Make(c), 0.0);
  EXPECT_NEAR((cw.v_W_mps - Eigen::Vector3d(0.5, 0, 0)).norm(), 0.0, 1e-12);
  // A quarter lap later the clockwise circle is at +x.
  const TrajectorySample later = At(Make(c), (kPi / 2) * 2.0 / 0.5);
  EXPECT_NEAR((later.p_W_m - Eigen::Vector3d(2, 0, 0)).norm(), 0.0, 1e-12);
}

TEST(TrajectoryCircle, FixedYawStaysFixed) {
  const Trajectory traj = Make(YzCircleBackwards());
  for (double t : {0.0, 1.0, 7.7, 100.0}) {
    EXPECT_EQ(At(traj, t).yaw_rad, 0.25);
    EXPECT_EQ(At(traj, t).yaw_rate_radps, 0.0);
  }
}

TEST(TrajectoryCircle, IsPeriodicWithNoEnd) {
  const CircleSpec c = XyCircle();
  const Trajectory traj = Make(c);
  const double period_s = 2 * kPi * c.radius_m / c.speed_mps;
  EXPECT_FALSE(traj.end_time_s().has_value());
  for (double t : {0.0, 3.3, 17.0}) {
    EXPECT_NEAR((At(traj, t).p_W_m - At(traj, t + period_s).p_W_m).norm(), 0.0, 1e-9);
  }
}

// ----------------------------------------------------------------- helix

TEST(TrajectoryHelix, ReachesEndHeightAndSpeedsAtTheEnds) {
  for (const HelixSpec& h : {PaperHelix(), FastDescendingHelix()}) {
    const Trajectory traj = Make(h);
    ASSERT_TRUE(traj.end_time_s().has_value());
    EXPECT_EQ(*traj.end_time_s(), h.duration_s);
    const TrajectorySample s0 = At(traj, 0.0);
    const TrajectorySample s1 = At(traj, h.duration_s);
    EXPECT_EQ(s0.p_W_m.z(), h.z_start_m);
    EXPECT_NEAR(s1.p_W_m.z(), h.z_end_m, 1e-12);
    EXPECT_NEAR(s0.v_W_mps.head<2>().norm(), h.speed_start_mps, 1e-15);
    EXPECT_NEAR(s1.v_W_mps.head<2>().norm(), h.speed_end_mps, 1e-12);
    const Eigen::Vector2d start_xy =
        h.center_xy_W_m +
        h.radius_m * Eigen::Vector2d(std::cos(h.start_phase_rad), std::sin(h.start_phase_rad));
    EXPECT_NEAR((s0.p_W_m.head<2>() - start_xy).norm(), 0.0, 1e-12);
  }
}

TEST(TrajectoryHelix, ClimbsAtConstantRateOnItsRadius) {
  const HelixSpec h = FastDescendingHelix();
  const Trajectory traj = Make(h);
  for (int k = 0; k <= 200; ++k) {
    const double t = h.duration_s * k / 200.0;
    const TrajectorySample s = At(traj, t);
    EXPECT_NEAR(s.v_W_mps.z(), (h.z_end_m - h.z_start_m) / h.duration_s, 1e-15);
    EXPECT_NEAR(s.p_W_m.z(), h.z_start_m + (h.z_end_m - h.z_start_m) * t / h.duration_s, 1e-12);
    EXPECT_NEAR((s.p_W_m.head<2>() - h.center_xy_W_m).norm(), h.radius_m, 1e-12);
    // Horizontal speed is linear in t.
    EXPECT_NEAR(s.v_W_mps.head<2>().norm(),
                h.speed_start_mps + (h.speed_end_mps - h.speed_start_mps) * t / h.duration_s,
                1e-12);
  }
}

TEST(TrajectoryHelix, PhaseIsTheClosedFormIntegralOfSpeedOverRadius) {
  for (const HelixSpec& h : {PaperHelix(), FastDescendingHelix()}) {
    const Trajectory traj = Make(h);
    const double sign = h.direction == TurnDirection::kPositive ? 1.0 : -1.0;
    // Closed form at the end: the mean speed times the duration over R.
    EXPECT_NEAR(h.Phase_rad(h.duration_s),
                h.start_phase_rad +
                    sign * 0.5 * (h.speed_start_mps + h.speed_end_mps) * h.duration_s / h.radius_m,
                1e-12);
    // Trapezoid integral of the sampled |v_xy| / R (exact for a linear
    // integrand) equals the closed form, and the sampled position sits at it.
    const int n = 2000;
    const double dt = h.duration_s / n;
    double phase = h.start_phase_rad;
    double prev = At(traj, 0.0).v_W_mps.head<2>().norm() / h.radius_m;
    for (int k = 1; k <= n; ++k) {
      const double t = k * dt;
      const TrajectorySample s = At(traj, t);
      const double rate = s.v_W_mps.head<2>().norm() / h.radius_m;
      phase += sign * 0.5 * (prev + rate) * dt;
      prev = rate;
      ASSERT_NEAR(phase, h.Phase_rad(t), 1e-9) << "t=" << t;
      const Eigen::Vector2d r = s.p_W_m.head<2>() - h.center_xy_W_m;
      ASSERT_NEAR(WrapPi(std::atan2(r.y(), r.x()) - h.Phase_rad(t)), 0.0, 1e-9) << "t=" << t;
    }
  }
}

TEST(TrajectoryHelix, HoldsTheEndPointAtRestAfterItsDuration) {
  const HelixSpec h = PaperHelix();
  const Trajectory traj = Make(h);
  const TrajectorySample end = At(traj, h.duration_s);
  for (double t : {h.duration_s + 1e-9, h.duration_s + 1.0, 1e6}) {
    const TrajectorySample s = At(traj, t);
    EXPECT_NEAR((s.p_W_m - end.p_W_m).norm(), 0.0, 1e-12);
    EXPECT_EQ(s.p_W_m.z(), h.z_end_m);
    EXPECT_EQ(s.v_W_mps, Eigen::Vector3d::Zero());
    EXPECT_EQ(s.a_W_mps2, Eigen::Vector3d::Zero());
    EXPECT_EQ(s.yaw_rad, end.yaw_rad);
    EXPECT_EQ(s.yaw_rate_radps, 0.0);
  }
}

TEST(TrajectoryHelix, ReproducesModelSlip7Numbers) {
  // The paper's speed law v(t) = 0.06 + 0.000537 t reaches 0.35 m/s at 540 s ...
  const double t_end_s = (0.35 - 0.06) / 0.000537;
  EXPECT_NEAR(t_end_s, 540.0, 0.1);
  // ... when a 2 mm/s climb from 0.35 m has reached 1.43 m, not the stated 1.0 m.
  EXPECT_NEAR(0.35 + 0.002 * 540.0, 1.43, 1e-12);
  // Our helix from start/end height, start/end speed and duration derives
  // exactly those rates and ends at 1.43 m and 0.35 m/s.
  const HelixSpec h = PaperHelix();
  EXPECT_NEAR(h.SpeedRate_mps2(), 0.000537, 1e-6);
  EXPECT_NEAR(h.ClimbRate_mps(), 0.002, 1e-12);
  const TrajectorySample end = At(Make(h), 540.0);
  EXPECT_NEAR(end.p_W_m.z(), 1.43, 1e-12);
  EXPECT_NEAR(end.v_W_mps.head<2>().norm(), 0.35, 1e-12);
  // Taking the printed end height instead, the climb cannot be 2 mm/s.
  HelixSpec printed = h;
  printed.z_end_m = 1.0;
  EXPECT_NEAR(printed.ClimbRate_mps(), 0.65 / 540.0, 1e-15);
  EXPECT_GT(std::abs(printed.ClimbRate_mps() - 0.002), 7e-4);
}

// ---------------------------------------------------------- figure eight

TEST(TrajectoryFigureEight, IsPeriodicAndCrossesItsCentre) {
  const FigureEightSpec f = Eight();
  const Trajectory traj = Make(f);
  EXPECT_FALSE(traj.end_time_s().has_value());
  for (int k = 0; k < 200; ++k) {
    const double t = 0.31 * k;
    const TrajectorySample a = At(traj, t);
    const TrajectorySample b = At(traj, t + f.period_s);
    EXPECT_NEAR((a.p_W_m - b.p_W_m).norm(), 0.0, 1e-9);
    EXPECT_NEAR((a.v_W_mps - b.v_W_mps).norm(), 0.0, 1e-9);
    EXPECT_EQ(a.p_W_m.z(), f.center_W_m.z());
  }
  for (double t : {0.0, f.period_s / 2, f.period_s, 1.5 * f.period_s}) {
    const TrajectorySample s = At(traj, t);
    EXPECT_NEAR((s.p_W_m - f.center_W_m).norm(), 0.0, 1e-12) << "t=" << t;
    EXPECT_GT(s.v_W_mps.norm(), 0.1);  // it passes through, it does not stop
  }
  // The two lobes cross the centre in different directions.
  const Eigen::Vector3d v0 = At(traj, 0.0).v_W_mps;
  const Eigen::Vector3d vh = At(traj, f.period_s / 2).v_W_mps;
  const Eigen::Vector3d u0 = v0.normalized();
  const Eigen::Vector3d uh = vh.normalized();
  EXPECT_GT(std::abs(u0.x() * uh.y() - u0.y() * uh.x()), 0.5);
}

TEST(TrajectoryFigureEight, ReachesItsHalfWidthAndHalfHeightAndNeverStops) {
  const FigureEightSpec f = Eight();
  const Trajectory traj = Make(f);
  double max_dx = 0, max_dy = 0, min_speed = 1e9;
  for (int k = 0; k <= 12000; ++k) {
    const TrajectorySample s = At(traj, f.period_s * k / 12000.0);
    max_dx = std::max(max_dx, std::abs(s.p_W_m.x() - f.center_W_m.x()));
    max_dy = std::max(max_dy, std::abs(s.p_W_m.y() - f.center_W_m.y()));
    min_speed = std::min(min_speed, s.v_W_mps.norm());
  }
  EXPECT_NEAR(max_dx, f.half_width_m, 1e-9);
  EXPECT_NEAR(max_dy, f.half_height_m, 1e-9);
  EXPECT_GT(min_speed, 0.05);
}

// ------------------------------------------------------------- waypoints

TEST(TrajectoryWaypoints, PassThroughEveryPointAtTheExpectedTime) {
  const WaypointsSpec w = Square();
  const Trajectory traj = Make(w);
  for (std::size_t i = 0; i < w.points_W_m.size(); ++i) {
    const TrajectorySample s = At(traj, kSquareKnots_s[i]);
    EXPECT_NEAR((s.p_W_m - w.points_W_m[i]).norm(), 0.0, 1e-12) << "point " << i;
  }
  ASSERT_TRUE(traj.end_time_s().has_value());
  EXPECT_DOUBLE_EQ(*traj.end_time_s(), 9.0);
  // Midway along each segment: the midpoint, at the cruise speed along it.
  for (std::size_t i = 0; i + 1 < w.points_W_m.size(); ++i) {
    const TrajectorySample s = At(traj, 0.5 * (kSquareKnots_s[i] + kSquareKnots_s[i + 1]));
    EXPECT_NEAR((s.p_W_m - 0.5 * (w.points_W_m[i] + w.points_W_m[i + 1])).norm(), 0.0, 1e-12);
    const Eigen::Vector3d dir = (w.points_W_m[i + 1] - w.points_W_m[i]).normalized();
    EXPECT_NEAR((s.v_W_mps - w.cruise_speed_mps * dir).norm(), 0.0, 1e-12);
    EXPECT_EQ(s.a_W_mps2, Eigen::Vector3d::Zero());
  }
}

TEST(TrajectoryWaypoints, HoldTheLastPointAtRest) {
  const WaypointsSpec w = Square();
  const Trajectory traj = Make(w);
  for (double t : {9.0, 9.0 + 1e-9, 10.0, 1e7}) {
    const TrajectorySample s = At(traj, t);
    EXPECT_EQ(s.p_W_m, w.points_W_m.back()) << "t=" << t;
    EXPECT_EQ(s.v_W_mps, Eigen::Vector3d::Zero());
    EXPECT_EQ(s.a_W_mps2, Eigen::Vector3d::Zero());
  }
}

TEST(TrajectoryWaypoints, FaceVelocityHeadsAlongSegmentsAndKeepsHeadingOnVerticalOnes) {
  const Trajectory traj = Make(Square());
  EXPECT_NEAR(At(traj, 1.0).yaw_rad, 0.0, 1e-15);       // +x
  EXPECT_NEAR(At(traj, 4.0).yaw_rad, kPi / 2, 1e-15);   // +y
  EXPECT_NEAR(At(traj, 7.0).yaw_rad, kPi / 2, 1e-15);   // straight up: keep
  EXPECT_NEAR(At(traj, 20.0).yaw_rad, kPi / 2, 1e-15);  // held at the end
  EXPECT_EQ(At(traj, 4.0).yaw_rate_radps, 0.0);
}

TEST(TrajectoryWaypoints, PerSegmentYawIsHeldDuringEachSegmentAndAfterTheEnd) {
  WaypointsSpec w = Square();
  w.yaw.mode = YawMode::kFixed;
  w.segment_yaw_rad = {0.1, -0.2, 0.3};
  const Trajectory traj = Make(w);
  EXPECT_EQ(At(traj, 0.0).yaw_rad, 0.1);
  EXPECT_EQ(At(traj, 1.9).yaw_rad, 0.1);
  EXPECT_EQ(At(traj, 2.0).yaw_rad, -0.2);
  EXPECT_EQ(At(traj, 8.0).yaw_rad, 0.3);
  EXPECT_EQ(At(traj, 50.0).yaw_rad, 0.3);
}

TEST(TrajectoryWaypoints, FixedYawByDefault) {
  WaypointsSpec w = Square();
  w.yaw = YawSpec{};
  w.yaw.yaw_rad = -0.4;
  const Trajectory traj = Make(w);
  for (double t : {0.0, 3.0, 7.0, 30.0}) EXPECT_EQ(At(traj, t).yaw_rad, -0.4);
}

TEST(TrajectoryWaypoints, OnePointIsAHover) {
  WaypointsSpec w;
  w.points_W_m = {{1, 2, 3}};
  w.yaw.yaw_rad = 0.5;
  const Trajectory traj = Make(w);
  EXPECT_FALSE(traj.end_time_s().has_value());
  for (double t : {0.0, 5.0, 1e6}) {
    const TrajectorySample s = At(traj, t);
    EXPECT_EQ(s.p_W_m, Eigen::Vector3d(1, 2, 3));
    EXPECT_EQ(s.v_W_mps, Eigen::Vector3d::Zero());
    EXPECT_EQ(s.yaw_rad, 0.5);
  }
}

TEST(TrajectoryWaypoints, RevisitingAnEarlierPointIsAllowed) {
  WaypointsSpec w;
  w.points_W_m = {{0, 0, 1}, {1, 0, 1}, {0, 0, 1}};
  const Trajectory traj = Make(w);
  EXPECT_NEAR((At(traj, 20.0).p_W_m - Eigen::Vector3d(0, 0, 1)).norm(), 0.0, 1e-12);
}

// ------------------------------------------------------------- rejection

void ExpectRejected(const TrajectorySpec& spec, const std::string& field, const std::string& reason,
                    const std::string& label) {
  const Status st = Validate(spec);
  EXPECT_FALSE(st.ok()) << label;
  EXPECT_EQ(std::string(st.field()), field) << label;
  EXPECT_EQ(std::string(st.reason()), reason) << label;
  Trajectory traj;
  const Status created = Trajectory::Create(spec, &traj);
  EXPECT_FALSE(created.ok()) << label;
  EXPECT_EQ(std::string(created.field()), field) << label;
  EXPECT_TRUE(traj.empty()) << label << ": a refused spec must not fill the output";
}

struct FieldRow {
  std::string field;
  std::function<void(TrajectorySpec&, double)> set;
};

// Every floating-point field of every spec, applied to a valid base spec.
std::vector<std::pair<TrajectorySpec, std::vector<FieldRow>>> FieldTable() {
  WaypointsSpec fixed_yaw_waypoints = Square();
  fixed_yaw_waypoints.yaw.mode = YawMode::kFixed;
  fixed_yaw_waypoints.segment_yaw_rad = {0.1, 0.2, 0.3};
  std::vector<std::pair<TrajectorySpec, std::vector<FieldRow>>> table;
  auto hover = [](auto f) {
    return [f](TrajectorySpec& s, double x) { f(std::get<HoverSpec>(s), x); };
  };
  auto circle = [](auto f) {
    return [f](TrajectorySpec& s, double x) { f(std::get<CircleSpec>(s), x); };
  };
  auto helix = [](auto f) {
    return [f](TrajectorySpec& s, double x) { f(std::get<HelixSpec>(s), x); };
  };
  auto eight = [](auto f) {
    return [f](TrajectorySpec& s, double x) { f(std::get<FigureEightSpec>(s), x); };
  };
  auto wp = [](auto f) {
    return [f](TrajectorySpec& s, double x) { f(std::get<WaypointsSpec>(s), x); };
  };

  std::vector<FieldRow> hover_rows;
  for (int i = 0; i < 3; ++i)
    hover_rows.push_back({"hover.p_W_m", hover([i](HoverSpec& h, double x) { h.p_W_m[i] = x; })});
  hover_rows.push_back({"hover.yaw_rad", hover([](HoverSpec& h, double x) { h.yaw_rad = x; })});
  table.emplace_back(HoverSpec{}, hover_rows);

  std::vector<FieldRow> circle_rows;
  for (int i = 0; i < 3; ++i)
    circle_rows.push_back(
        {"circle.center_W_m", circle([i](CircleSpec& c, double x) { c.center_W_m[i] = x; })});
  circle_rows.push_back(
      {"circle.radius_m", circle([](CircleSpec& c, double x) { c.radius_m = x; })});
  circle_rows.push_back(
      {"circle.speed_mps", circle([](CircleSpec& c, double x) { c.speed_mps = x; })});
  circle_rows.push_back(
      {"circle.start_phase_rad", circle([](CircleSpec& c, double x) { c.start_phase_rad = x; })});
  circle_rows.push_back(
      {"circle.yaw.yaw_rad", circle([](CircleSpec& c, double x) { c.yaw.yaw_rad = x; })});
  table.emplace_back(XyCircle(), circle_rows);

  std::vector<FieldRow> helix_rows;
  for (int i = 0; i < 2; ++i)
    helix_rows.push_back(
        {"helix.center_xy_W_m", helix([i](HelixSpec& h, double x) { h.center_xy_W_m[i] = x; })});
  helix_rows.push_back({"helix.radius_m", helix([](HelixSpec& h, double x) { h.radius_m = x; })});
  helix_rows.push_back({"helix.z_start_m", helix([](HelixSpec& h, double x) { h.z_start_m = x; })});
  helix_rows.push_back({"helix.z_end_m", helix([](HelixSpec& h, double x) { h.z_end_m = x; })});
  helix_rows.push_back(
      {"helix.speed_start_mps", helix([](HelixSpec& h, double x) { h.speed_start_mps = x; })});
  helix_rows.push_back(
      {"helix.speed_end_mps", helix([](HelixSpec& h, double x) { h.speed_end_mps = x; })});
  helix_rows.push_back(
      {"helix.duration_s", helix([](HelixSpec& h, double x) { h.duration_s = x; })});
  helix_rows.push_back(
      {"helix.start_phase_rad", helix([](HelixSpec& h, double x) { h.start_phase_rad = x; })});
  helix_rows.push_back(
      {"helix.yaw.yaw_rad", helix([](HelixSpec& h, double x) { h.yaw.yaw_rad = x; })});
  table.emplace_back(PaperHelix(), helix_rows);

  std::vector<FieldRow> eight_rows;
  for (int i = 0; i < 3; ++i)
    eight_rows.push_back({"figure_eight.center_W_m",
                          eight([i](FigureEightSpec& f, double x) { f.center_W_m[i] = x; })});
  eight_rows.push_back({"figure_eight.half_width_m",
                        eight([](FigureEightSpec& f, double x) { f.half_width_m = x; })});
  eight_rows.push_back({"figure_eight.half_height_m",
                        eight([](FigureEightSpec& f, double x) { f.half_height_m = x; })});
  eight_rows.push_back(
      {"figure_eight.period_s", eight([](FigureEightSpec& f, double x) { f.period_s = x; })});
  eight_rows.push_back(
      {"figure_eight.yaw.yaw_rad", eight([](FigureEightSpec& f, double x) { f.yaw.yaw_rad = x; })});
  table.emplace_back(Eight(), eight_rows);

  std::vector<FieldRow> wp_rows;
  for (std::size_t p = 0; p < 4; ++p)
    for (int i = 0; i < 3; ++i)
      wp_rows.push_back({"waypoints.points_W_m",
                         wp([p, i](WaypointsSpec& w, double x) { w.points_W_m[p][i] = x; })});
  wp_rows.push_back({"waypoints.cruise_speed_mps",
                     wp([](WaypointsSpec& w, double x) { w.cruise_speed_mps = x; })});
  wp_rows.push_back(
      {"waypoints.yaw.yaw_rad", wp([](WaypointsSpec& w, double x) { w.yaw.yaw_rad = x; })});
  for (std::size_t k = 0; k < 3; ++k)
    wp_rows.push_back({"waypoints.segment_yaw_rad",
                       wp([k](WaypointsSpec& w, double x) { w.segment_yaw_rad[k] = x; })});
  table.emplace_back(fixed_yaw_waypoints, wp_rows);
  return table;
}

TEST(TrajectoryValidate, TheTablesBaseSpecsAreValid) {
  for (const auto& [base, rows] : FieldTable()) {
    const Status st = Validate(base);
    EXPECT_TRUE(st.ok()) << st.field() << ": " << st.reason();
    EXPECT_FALSE(rows.empty());
  }
}

TEST(TrajectoryValidate, EveryNonFiniteFieldOfEverySpecIsRejectedByName) {
  int checked = 0;
  for (const auto& [base, rows] : FieldTable()) {
    for (const FieldRow& row : rows) {
      for (double bad : {kNaN, kInf, -kInf}) {
        TrajectorySpec spec = base;
        row.set(spec, bad);
        ExpectRejected(spec, row.field, "not finite", row.field + " = " + std::to_string(bad));
        ++checked;
      }
    }
  }
  EXPECT_EQ(checked, 3 * (4 + 7 + 10 + 7 + 17));  // every row of the table ran
}

TEST(TrajectoryValidate, ZeroAndNegativeSizesSpeedsAndDurationsAreRejected) {
  const std::vector<std::string> positive_fields = {
      "circle.radius_m",           "circle.speed_mps",           "helix.radius_m",
      "helix.speed_start_mps",     "helix.speed_end_mps",        "helix.duration_s",
      "figure_eight.half_width_m", "figure_eight.half_height_m", "figure_eight.period_s",
      "waypoints.cruise_speed_mps"};
  int checked = 0;
  for (const auto& [base, rows] : FieldTable()) {
    for (const FieldRow& row : rows) {
      bool positive = false;
      for (const std::string& f : positive_fields) positive = positive || f == row.field;
      if (!positive) continue;
      for (double bad : {0.0, -0.0, -1e-300, -1.0}) {
        TrajectorySpec spec = base;
        row.set(spec, bad);
        ExpectRejected(spec, row.field, "not positive", row.field + " = " + std::to_string(bad));
      }
      ++checked;
    }
  }
  EXPECT_EQ(checked, static_cast<int>(positive_fields.size()));
}

TEST(TrajectoryValidate, WaypointStructureIsChecked) {
  WaypointsSpec none;
  ExpectRejected(none, "waypoints.points_W_m", "fewer than 1 point", "empty");

  WaypointsSpec dup = Square();
  dup.points_W_m.insert(dup.points_W_m.begin() + 2, dup.points_W_m[1]);
  ExpectRejected(dup, "waypoints.points_W_m", "consecutive duplicate points", "duplicate");

  WaypointsSpec count = Square();
  count.yaw.mode = YawMode::kFixed;
  count.segment_yaw_rad = {0.1, 0.2};
  ExpectRejected(count, "waypoints.segment_yaw_rad", "not one per segment", "too few yaws");
  count.segment_yaw_rad = {0.1, 0.2, 0.3, 0.4};
  ExpectRejected(count, "waypoints.segment_yaw_rad", "not one per segment", "too many yaws");

  WaypointsSpec both = Square();  // face-velocity yaw plus per-segment yaw
  both.segment_yaw_rad = {0.1, 0.2, 0.3};
  ExpectRejected(both, "waypoints.segment_yaw_rad", "needs yaw.mode fixed", "conflicting yaw");
}

TEST(TrajectoryValidate, EnumsAndYawModesAreChecked) {
  CircleSpec vertical_facing = PaperXzCircle(0.1, 1.0);
  vertical_facing.yaw.mode = YawMode::kFaceVelocity;
  ExpectRejected(vertical_facing, "circle.yaw.mode", "face velocity needs a horizontal circle",
                 "xz facing");

  CircleSpec plane = XyCircle();
  plane.plane = static_cast<CirclePlane>(7);
  ExpectRejected(plane, "circle.plane", "unknown plane", "plane");

  CircleSpec dir = XyCircle();
  dir.direction = static_cast<TurnDirection>(0);
  ExpectRejected(dir, "circle.direction", "not +1 or -1", "direction");

  HelixSpec helix_dir = PaperHelix();
  helix_dir.direction = static_cast<TurnDirection>(3);
  ExpectRejected(helix_dir, "helix.direction", "not +1 or -1", "helix direction");

  FigureEightSpec mode = Eight();
  mode.yaw.mode = static_cast<YawMode>(9);
  ExpectRejected(mode, "figure_eight.yaw.mode", "unknown yaw mode", "yaw mode");
}

TEST(TrajectorySample, RejectsNonFiniteAndNegativeTimeAndLeavesOutputAlone) {
  const Trajectory traj = Make(XyCircle());
  TrajectorySample s;
  s.yaw_rad = 42.0;  // sentinel
  for (double bad : {kNaN, kInf, -kInf}) {
    const Status st = traj.Sample(bad, &s);
    EXPECT_FALSE(st.ok());
    EXPECT_STREQ(st.field(), "t_s");
    EXPECT_STREQ(st.reason(), "not finite");
  }
  for (double before : {-1e-12, -1.0, -1e300}) {
    const Status st = traj.Sample(before, &s);
    EXPECT_FALSE(st.ok());
    EXPECT_STREQ(st.field(), "t_s");
    EXPECT_STREQ(st.reason(), "before start");
  }
  EXPECT_EQ(s.yaw_rad, 42.0);
  EXPECT_FALSE(traj.Sample(0.0, nullptr).ok());
}

TEST(TrajectorySample, AnEmptyTrajectoryRefusesToSample) {
  const Trajectory empty;
  TrajectorySample s;
  const Status st = empty.Sample(1.0, &s);
  EXPECT_FALSE(st.ok());
  EXPECT_STREQ(st.field(), "trajectory");
  EXPECT_FALSE(empty.end_time_s().has_value());
}

TEST(TrajectorySample, ASpecThatCouldOverflowIsRefusedByTheMissionTable) {
  // Finite and positive, but v t / R would overflow: the table refuses it
  // before a trajectory exists (Sample's own check stays as a backstop).
  CircleSpec c;
  c.radius_m = 1e-300;
  c.speed_mps = 1e300;
  Trajectory traj;
  const Status st = Trajectory::Create(c, &traj);
  EXPECT_STREQ(st.field(), "circle.radius_m");
  EXPECT_STREQ(st.reason(), "below 0.001 m");
}

// The live mission: radius 1e9, speed 1e300, centre 1e300.
TEST(MissionLimits, EveryKindIsHeldToTheTable) {
  struct Row {
    TrajectorySpec spec;
    const char* field;
    const char* reason;
  };
  CircleSpec huge_radius;
  huge_radius.radius_m = 1e9;
  CircleSpec fast;
  fast.speed_mps = 1e300;
  CircleSpec far;
  far.center_W_m.x() = 1e300;
  HoverSpec far_hover;
  far_hover.p_W_m.z() = 2e4;
  HoverSpec spun;
  spun.yaw_rad = 100.0;
  HelixSpec tall;
  tall.z_end_m = 1e3;
  HelixSpec long_helix;
  long_helix.duration_s = 1e7;
  FigureEightSpec quick;
  quick.period_s = 1.0;  // 1 m half width in 1 s: 8.9 m/s at the crossing
  WaypointsSpec cruise;
  cruise.points_W_m = {Eigen::Vector3d::Zero(), Eigen::Vector3d(1, 0, 0)};
  cruise.cruise_speed_mps = 6.0;
  WaypointsSpec many;
  for (std::size_t i = 0; i <= kMaxWaypoints; ++i)
    many.points_W_m.push_back(Eigen::Vector3d(0.001 * static_cast<double>(i), 0, 0));
  const Row rows[] = {
      {huge_radius, "circle.radius_m", "above 100 m"},
      {fast, "circle.speed_mps", "above 5 m/s"},
      {far, "circle.center_W_m", "above 10 km"},
      {far_hover, "hover.p_W_m", "above 10 km"},
      {spun, "hover.yaw_rad", "above 360 deg"},
      {tall, "helix.z_end_m", "above 100 m"},
      {long_helix, "helix.duration_s", "above 1e6 s"},
      {quick, "figure_eight.period_s", "too short: faster than 5 m/s"},
      {cruise, "waypoints.cruise_speed_mps", "above 5 m/s"},
      {many, "waypoints.points_W_m", "more than 1000 points"},
  };
  for (const Row& row : rows) {
    const Status st = Validate(row.spec);
    EXPECT_STREQ(st.field(), row.field);
    EXPECT_STREQ(st.reason(), row.reason);
  }
  // The table's edges are inside.
  CircleSpec edge;
  edge.radius_m = mission_limits::kRadius_m.max;
  edge.speed_mps = mission_limits::kSpeed_mps.max;
  EXPECT_TRUE(Validate(edge));
}

TEST(MissionLimits, PathBoundsHoldEveryPointOfThePath) {
  const TrajectorySpec specs[] = {XyCircle(), HelixSpec{}, FigureEightSpec{}};
  for (const TrajectorySpec& spec : specs) {
    Eigen::Vector3d lo, hi;
    PathBounds(spec, &lo, &hi);
    const Trajectory traj = Make(spec);
    Eigen::Vector3d seen_lo = Eigen::Vector3d::Constant(1e9), seen_hi = -seen_lo;
    for (double t = 0.0; t < 600.0; t += 0.05) {
      TrajectorySample s;
      ASSERT_TRUE(traj.Sample(t, &s));
      EXPECT_TRUE((s.p_W_m.array() >= lo.array() - 1e-9).all()) << t;
      EXPECT_TRUE((s.p_W_m.array() <= hi.array() + 1e-9).all()) << t;
      seen_lo = seen_lo.cwiseMin(s.p_W_m);
      seen_hi = seen_hi.cwiseMax(s.p_W_m);
    }
    // And the box is tight: the path reaches within 1 cm of every side.
    EXPECT_LT((seen_lo - lo).cwiseAbs().maxCoeff(), 0.01);
    EXPECT_LT((seen_hi - hi).cwiseAbs().maxCoeff(), 0.01);
  }
}

TEST(MissionLimits, AMissionLeavingTheGeofenceIsRefused) {
  GeofenceParams fence;  // [-5, 5] x [-5, 5] x [0, 3]
  CircleSpec c;
  c.center_W_m = Eigen::Vector3d(0, 0, 1);
  c.radius_m = 4.9;
  EXPECT_TRUE(CheckInsideGeofence(c, fence));
  c.radius_m = 5.1;
  EXPECT_STREQ(CheckInsideGeofence(c, fence).reason(), "path leaves the geofence (below min x)");
  HoverSpec h;
  h.p_W_m = Eigen::Vector3d(0, 0, 3.5);
  EXPECT_STREQ(CheckInsideGeofence(h, fence).reason(), "path leaves the geofence (above max z)");
  EXPECT_STREQ(CheckInsideGeofence(h, fence).field(), "geofence");
  fence.enabled = false;
  EXPECT_TRUE(CheckInsideGeofence(h, fence));
}

}  // namespace
}  // namespace sblimp::core
