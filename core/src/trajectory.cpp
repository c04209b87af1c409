#include "sblimp/core/trajectory.h"

#include <algorithm>
#include <cmath>
#include <type_traits>
#include <utility>

namespace sblimp::core {
namespace {

constexpr double kPi = 3.14159265358979323846;
// Below this horizontal speed the velocity has no usable heading [m/s].
constexpr double kMinHeadingSpeed_mps = 1e-9;

Status RequirePositive(double x, const char* field) {
  if (!std::isfinite(x)) return Status::Reject(field, "not finite");
  if (!(x > 0.0)) return Status::Reject(field, "not positive");
  return Status::Ok();
}

// Finite, positive when the range is, and inside `limit` (mission_limits).
Status RequireIn(double x, const MissionLimit& limit, const char* field) {
  if (limit.min > 0.0)
    if (Status st = RequirePositive(x, field); !st) return st;
  if (!std::isfinite(x)) return Status::Reject(field, "not finite");
  if (x < limit.min) return Status::Reject(field, limit.below);
  if (x > limit.max) return Status::Reject(field, limit.above);
  return Status::Ok();
}

template <typename Derived>
Status RequireCoordinates(const Eigen::MatrixBase<Derived>& p, const char* field) {
  SBLIMP_REQUIRE_FINITE(p, field);
  for (Eigen::Index i = 0; i < p.size(); ++i)
    if (Status st = RequireIn(p[i], mission_limits::kCoordinate_m, field); !st) return st;
  return Status::Ok();
}

Status CheckYaw(const YawSpec& yaw, const char* mode_field, const char* yaw_field) {
  if (yaw.mode != YawMode::kFixed && yaw.mode != YawMode::kFaceVelocity)
    return Status::Reject(mode_field, "unknown yaw mode");
  return RequireIn(yaw.yaw_rad, mission_limits::kAngle_rad, yaw_field);
}

Status CheckDirection(TurnDirection d, const char* field) {
  if (d != TurnDirection::kPositive && d != TurnDirection::kNegative)
    return Status::Reject(field, "not +1 or -1");
  return Status::Ok();
}

double Sign(TurnDirection d) { return static_cast<double>(static_cast<int>(d)); }

// Sets yaw and yaw rate from the sample's own velocity and acceleration.
void ApplyYaw(const YawSpec& yaw, TrajectorySample* s) {
  s->yaw_rate_radps = 0.0;
  s->yaw_rad = yaw.yaw_rad;
  if (yaw.mode != YawMode::kFaceVelocity) return;
  const double vx = s->v_W_mps.x();
  const double vy = s->v_W_mps.y();
  const double v2 = vx * vx + vy * vy;
  if (v2 < kMinHeadingSpeed_mps * kMinHeadingSpeed_mps) return;
  s->yaw_rad = std::atan2(vy, vx);
  // d/dt atan2(vy, vx) = (vx ay - vy ax) / |v_xy|^2.
  s->yaw_rate_radps = (vx * s->a_W_mps2.y() - vy * s->a_W_mps2.x()) / v2;
}

void SampleHover(const HoverSpec& h, TrajectorySample* s) {
  s->p_W_m = h.p_W_m;
  s->yaw_rad = h.yaw_rad;
}

void SampleCircle(const CircleSpec& c, double t_s, TrajectorySample* s) {
  int e1 = 0;
  int e2 = 1;
  if (c.plane == CirclePlane::kXZ) {
    e2 = 2;
  } else if (c.plane == CirclePlane::kYZ) {
    e1 = 1;
    e2 = 2;
  }
  const double sign = Sign(c.direction);
  // Written so that, for phase 0 and s = +1, theta is bit-for-bit v t / R and
  // v equals v [-sin(v t/R), cos(v t/R)] exactly (docs/model.md slip 3).
  const double theta = c.start_phase_rad + sign * (c.speed_mps * t_s / c.radius_m);
  const double cos_t = std::cos(theta);
  const double sin_t = std::sin(theta);
  const double v_signed = sign * c.speed_mps;
  const double a_centripetal = c.speed_mps * c.speed_mps / c.radius_m;
  s->p_W_m = c.center_W_m;
  s->p_W_m[e1] += c.radius_m * cos_t;
  s->p_W_m[e2] += c.radius_m * sin_t;
  s->v_W_mps[e1] = v_signed * (-sin_t);
  s->v_W_mps[e2] = v_signed * cos_t;
  s->a_W_mps2[e1] = -a_centripetal * cos_t;
  s->a_W_mps2[e2] = -a_centripetal * sin_t;
  ApplyYaw(c.yaw, s);
}

void SampleHelix(const HelixSpec& h, double t_s, TrajectorySample* s) {
  const bool ended = t_s > h.duration_s;
  const double t = ended ? h.duration_s : t_s;
  const double sign = Sign(h.direction);
  const double theta = h.Phase_rad(t);
  const double cos_t = std::cos(theta);
  const double sin_t = std::sin(theta);
  const double speed_rate = h.SpeedRate_mps2();
  const double speed = h.speed_start_mps + speed_rate * t;
  const double climb = h.ClimbRate_mps();
  s->p_W_m << h.center_xy_W_m.x() + h.radius_m * cos_t, h.center_xy_W_m.y() + h.radius_m * sin_t,
      h.z_start_m + climb * t;
  s->v_W_mps << sign * speed * (-sin_t), sign * speed * cos_t, climb;
  // Tangential (speed ramp) plus centripetal.
  const double a_c = speed * speed / h.radius_m;
  s->a_W_mps2 << sign * speed_rate * (-sin_t) - a_c * cos_t,
      sign * speed_rate * cos_t - a_c * sin_t, 0.0;
  ApplyYaw(h.yaw, s);
  if (ended) {
    s->p_W_m.z() = h.z_end_m;
    s->v_W_mps.setZero();
    s->a_W_mps2.setZero();
    s->yaw_rate_radps = 0.0;
  }
}

void SampleFigureEight(const FigureEightSpec& f, double t_s, TrajectorySample* s) {
  const double w = 2.0 * kPi / f.period_s;
  const double a = f.half_width_m;
  const double b = f.half_height_m;
  const double s1 = std::sin(w * t_s);
  const double c1 = std::cos(w * t_s);
  const double s2 = std::sin(2.0 * w * t_s);
  const double c2 = std::cos(2.0 * w * t_s);
  s->p_W_m = f.center_W_m + Eigen::Vector3d(a * s1, b * s2, 0.0);
  s->v_W_mps << a * w * c1, 2.0 * b * w * c2, 0.0;
  s->a_W_mps2 << -a * w * w * s1, -4.0 * b * w * w * s2, 0.0;
  ApplyYaw(f.yaw, s);
}

}  // namespace

// ---------------------------------------------------------------- Validate

Status HoverSpec::Validate() const {
  if (Status st = RequireCoordinates(p_W_m, "hover.p_W_m"); !st) return st;
  return RequireIn(yaw_rad, mission_limits::kAngle_rad, "hover.yaw_rad");
}

Status CircleSpec::Validate() const {
  if (Status st = RequireCoordinates(center_W_m, "circle.center_W_m"); !st) return st;
  if (Status st = RequireIn(radius_m, mission_limits::kRadius_m, "circle.radius_m"); !st) return st;
  if (Status st = RequireIn(speed_mps, mission_limits::kSpeed_mps, "circle.speed_mps"); !st)
    return st;
  if (plane != CirclePlane::kXY && plane != CirclePlane::kXZ && plane != CirclePlane::kYZ)
    return Status::Reject("circle.plane", "unknown plane");
  if (Status st = RequireIn(start_phase_rad, mission_limits::kAngle_rad, "circle.start_phase_rad");
      !st)
    return st;
  if (Status st = CheckDirection(direction, "circle.direction"); !st) return st;
  if (Status st = CheckYaw(yaw, "circle.yaw.mode", "circle.yaw.yaw_rad"); !st) return st;
  if (yaw.mode == YawMode::kFaceVelocity && plane != CirclePlane::kXY)
    return Status::Reject("circle.yaw.mode", "face velocity needs a horizontal circle");
  return Status::Ok();
}

Status HelixSpec::Validate() const {
  using namespace mission_limits;
  if (Status st = RequireCoordinates(center_xy_W_m, "helix.center_xy_W_m"); !st) return st;
  if (Status st = RequireIn(radius_m, kRadius_m, "helix.radius_m"); !st) return st;
  if (Status st = RequireIn(z_start_m, kHeight_m, "helix.z_start_m"); !st) return st;
  if (Status st = RequireIn(z_end_m, kHeight_m, "helix.z_end_m"); !st) return st;
  if (Status st = RequireIn(speed_start_mps, kSpeed_mps, "helix.speed_start_mps"); !st) return st;
  if (Status st = RequireIn(speed_end_mps, kSpeed_mps, "helix.speed_end_mps"); !st) return st;
  if (Status st = RequireIn(duration_s, kDuration_s, "helix.duration_s"); !st) return st;
  if (Status st = RequireIn(start_phase_rad, kAngle_rad, "helix.start_phase_rad"); !st) return st;
  if (Status st = CheckDirection(direction, "helix.direction"); !st) return st;
  if (Status st = CheckYaw(yaw, "helix.yaw.mode", "helix.yaw.yaw_rad"); !st) return st;
  // Finite inputs can still overflow the derived rates (e.g. 1e308 / 1e-308).
  if (!std::isfinite(ClimbRate_mps()))
    return Status::Reject("helix.duration_s", "climb rate overflows");
  if (!std::isfinite(SpeedRate_mps2()))
    return Status::Reject("helix.duration_s", "speed rate overflows");
  return Status::Ok();
}

Status FigureEightSpec::Validate() const {
  using namespace mission_limits;
  if (Status st = RequireCoordinates(center_W_m, "figure_eight.center_W_m"); !st) return st;
  if (Status st = RequireIn(half_width_m, kRadius_m, "figure_eight.half_width_m"); !st) return st;
  if (Status st = RequireIn(half_height_m, kRadius_m, "figure_eight.half_height_m"); !st)
    return st;
  if (Status st = RequireIn(period_s, kDuration_s, "figure_eight.period_s"); !st) return st;
  // Its fastest point, the crossing: |v| = w sqrt(a^2 + 4 b^2), w = 2 pi / period.
  const double peak_mps =
      2.0 * kPi / period_s * std::hypot(half_width_m, 2.0 * half_height_m);
  if (!(peak_mps <= kSpeed_mps.max))
    return Status::Reject("figure_eight.period_s", "too short: faster than 5 m/s");
  if (Status st = CheckYaw(yaw, "figure_eight.yaw.mode", "figure_eight.yaw.yaw_rad"); !st)
    return st;
  return Status::Ok();
}

Status WaypointsSpec::Validate() const {
  if (points_W_m.empty()) return Status::Reject("waypoints.points_W_m", "fewer than 1 point");
  if (points_W_m.size() > kMaxWaypoints)
    return Status::Reject("waypoints.points_W_m", "more than 1000 points");
  for (const Eigen::Vector3d& p : points_W_m)
    if (Status st = RequireCoordinates(p, "waypoints.points_W_m"); !st) return st;
  for (std::size_t i = 1; i < points_W_m.size(); ++i) {
    if (!((points_W_m[i] - points_W_m[i - 1]).norm() >= kMinWaypointSpacing_m))
      return Status::Reject("waypoints.points_W_m", "consecutive duplicate points");
  }
  if (Status st = RequireIn(cruise_speed_mps, mission_limits::kSpeed_mps, "waypoints.cruise_speed_mps");
      !st)
    return st;
  if (Status st = CheckYaw(yaw, "waypoints.yaw.mode", "waypoints.yaw.yaw_rad"); !st) return st;
  if (!segment_yaw_rad.empty()) {
    if (segment_yaw_rad.size() + 1 != points_W_m.size())
      return Status::Reject("waypoints.segment_yaw_rad", "not one per segment");
    for (double y : segment_yaw_rad)
      if (Status st = RequireIn(y, mission_limits::kAngle_rad, "waypoints.segment_yaw_rad"); !st)
        return st;
    if (yaw.mode != YawMode::kFixed)
      return Status::Reject("waypoints.segment_yaw_rad", "needs yaw.mode fixed");
  }
  return Status::Ok();
}

Status Validate(const TrajectorySpec& spec) {
  return std::visit([](const auto& s) { return s.Validate(); }, spec);
}

void PathBounds(const TrajectorySpec& spec, Eigen::Vector3d* min_W_m, Eigen::Vector3d* max_W_m) {
  Eigen::Vector3d lo = Eigen::Vector3d::Zero(), hi = Eigen::Vector3d::Zero();
  auto box = [&](const Eigen::Vector3d& c, const Eigen::Vector3d& half) {
    lo = c - half;
    hi = c + half;
  };
  if (const auto* h = std::get_if<HoverSpec>(&spec)) {
    box(h->p_W_m, Eigen::Vector3d::Zero());
  } else if (const auto* c = std::get_if<CircleSpec>(&spec)) {
    const double r = c->radius_m;
    const Eigen::Vector3d half = c->plane == CirclePlane::kXY   ? Eigen::Vector3d(r, r, 0)
                                 : c->plane == CirclePlane::kXZ ? Eigen::Vector3d(r, 0, r)
                                                                : Eigen::Vector3d(0, r, r);
    box(c->center_W_m, half);
  } else if (const auto* x = std::get_if<HelixSpec>(&spec)) {
    box(Eigen::Vector3d(x->center_xy_W_m.x(), x->center_xy_W_m.y(), 0.0),
        Eigen::Vector3d(x->radius_m, x->radius_m, 0.0));
    lo.z() = std::min(x->z_start_m, x->z_end_m);
    hi.z() = std::max(x->z_start_m, x->z_end_m);
  } else if (const auto* f = std::get_if<FigureEightSpec>(&spec)) {
    box(f->center_W_m, Eigen::Vector3d(f->half_width_m, f->half_height_m, 0.0));
  } else if (const auto* w = std::get_if<WaypointsSpec>(&spec)) {
    // Straight segments: the points' box holds every segment.
    if (!w->points_W_m.empty()) lo = hi = w->points_W_m.front();
    for (const Eigen::Vector3d& p : w->points_W_m) {
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
  }
  *min_W_m = lo;
  *max_W_m = hi;
}

// -------------------------------------------------------------- Trajectory

Status Trajectory::Create(const TrajectorySpec& spec, Trajectory* out) {
  if (out == nullptr) return Status::Reject("out", "null");
  if (Status st = Validate(spec); !st) return st;
  Trajectory t;
  if (const auto* w = std::get_if<WaypointsSpec>(&spec)) {
    const std::size_t n = w->points_W_m.size();
    t.knot_t_s_.reserve(n);
    t.segment_dir_W_.reserve(n - 1);
    t.segment_yaw_rad_.reserve(n - 1);
    t.knot_t_s_.push_back(0.0);
    double heading_rad = w->yaw.yaw_rad;
    for (std::size_t i = 0; i + 1 < n; ++i) {
      const Eigen::Vector3d d = w->points_W_m[i + 1] - w->points_W_m[i];
      const double length_m = d.norm();
      t.knot_t_s_.push_back(t.knot_t_s_.back() + length_m / w->cruise_speed_mps);
      t.segment_dir_W_.push_back(d / length_m);
      if (!w->segment_yaw_rad.empty()) {
        t.segment_yaw_rad_.push_back(w->segment_yaw_rad[i]);
      } else if (w->yaw.mode == YawMode::kFaceVelocity) {
        // A vertical segment has no heading of its own: keep the last one.
        if (std::hypot(d.x(), d.y()) >= kMinWaypointSpacing_m)
          heading_rad = std::atan2(d.y(), d.x());
        t.segment_yaw_rad_.push_back(heading_rad);
      } else {
        t.segment_yaw_rad_.push_back(w->yaw.yaw_rad);
      }
    }
    if (!std::isfinite(t.knot_t_s_.back()))
      return Status::Reject("waypoints.cruise_speed_mps", "path time overflows");
  }
  t.spec_ = spec;
  *out = std::move(t);
  return Status::Ok();
}

std::optional<double> Trajectory::end_time_s() const {
  if (!spec_) return std::nullopt;
  if (const auto* h = std::get_if<HelixSpec>(&*spec_)) return h->duration_s;
  if (std::holds_alternative<WaypointsSpec>(*spec_) && knot_t_s_.size() >= 2)
    return knot_t_s_.back();
  return std::nullopt;
}

Status Trajectory::SampleWaypoints(const WaypointsSpec& w, double t_s, TrajectorySample* s) const {
  if (knot_t_s_.size() < 2) {
    s->p_W_m = w.points_W_m.front();
    s->yaw_rad = w.yaw.yaw_rad;
    return Status::Ok();
  }
  if (t_s >= knot_t_s_.back()) {
    s->p_W_m = w.points_W_m.back();
    s->yaw_rad = segment_yaw_rad_.back();
    return Status::Ok();
  }
  // knot_t_s_[0] = 0 <= t_s < knot_t_s_.back(), so 0 <= i < segments.
  const auto it = std::upper_bound(knot_t_s_.begin(), knot_t_s_.end(), t_s);
  const std::size_t i = static_cast<std::size_t>(it - knot_t_s_.begin()) - 1;
  s->p_W_m = w.points_W_m[i] + (w.cruise_speed_mps * (t_s - knot_t_s_[i])) * segment_dir_W_[i];
  s->v_W_mps = w.cruise_speed_mps * segment_dir_W_[i];
  s->yaw_rad = segment_yaw_rad_[i];
  return Status::Ok();
}

Status Trajectory::Sample(double t_s, TrajectorySample* out) const {
  if (out == nullptr) return Status::Reject("out", "null");
  if (!spec_) return Status::Reject("trajectory", "empty");
  SBLIMP_REQUIRE_FINITE(t_s, "t_s");
  if (t_s < 0.0) return Status::Reject("t_s", "before start");

  TrajectorySample s;
  const TrajectorySpec& spec = *spec_;
  if (const auto* hover = std::get_if<HoverSpec>(&spec)) {
    SampleHover(*hover, &s);
  } else if (const auto* circle = std::get_if<CircleSpec>(&spec)) {
    SampleCircle(*circle, t_s, &s);
  } else if (const auto* helix = std::get_if<HelixSpec>(&spec)) {
    SampleHelix(*helix, t_s, &s);
  } else if (const auto* eight = std::get_if<FigureEightSpec>(&spec)) {
    SampleFigureEight(*eight, t_s, &s);
  } else if (const auto* waypoints = std::get_if<WaypointsSpec>(&spec)) {
    if (Status st = SampleWaypoints(*waypoints, t_s, &s); !st) return st;
  } else {
    return Status::Reject("trajectory", "unknown kind");
  }

  // Huge but finite t_s and speeds can overflow the phase; never pass that on.
  if (!AllFinite(s.p_W_m) || !AllFinite(s.v_W_mps) || !AllFinite(s.a_W_mps2) ||
      !std::isfinite(s.yaw_rad) || !std::isfinite(s.yaw_rate_radps))
    return Status::Reject("sample", "not finite");
  *out = s;
  return Status::Ok();
}

}  // namespace sblimp::core
