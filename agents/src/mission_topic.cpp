#include "sblimp/agents/mission_topic.h"

#include <cmath>
#include <cstring>
#include <type_traits>

#include "sblimp/dds/vectors.h"

namespace sblimp::agents {
namespace {

using core::Status;
using dds::AllFinite;
using dds::ToEigen;
using dds::ToVec3;

constexpr double kPi = 3.14159265358979323846;
// A normal counts as an axis when its other components are below this.
constexpr double kAxisTolerance = 1e-6;

Status NotFinite(const char* field) { return Status::Reject(field, kReasonNotFinite); }
Status OutOfRange(const char* field) { return Status::Reject(field, kReasonOutOfRange); }
Status Inconsistent(const char* field) { return Status::Reject(field, kReasonInconsistent); }
Status NotRepresentable(const char* field) {
  return Status::Reject(field, kReasonNotRepresentable);
}

// Every double of the sample, whatever the kind.
Status CheckAllFinite(const sblimp_Mission& m) {
  if (!AllFinite(m.centre_W)) return NotFinite("mission.centre_W");
  if (!AllFinite(m.normal_W)) return NotFinite("mission.normal_W");
  if (!std::isfinite(m.radius_m)) return NotFinite("mission.radius_m");
  if (!std::isfinite(m.speed_start_mps)) return NotFinite("mission.speed_start_mps");
  if (!std::isfinite(m.speed_end_mps)) return NotFinite("mission.speed_end_mps");
  if (!std::isfinite(m.height_start_m)) return NotFinite("mission.height_start_m");
  if (!std::isfinite(m.height_end_m)) return NotFinite("mission.height_end_m");
  if (!std::isfinite(m.duration_s)) return NotFinite("mission.duration_s");
  if (!std::isfinite(m.yaw_rad)) return NotFinite("mission.yaw_rad");
  if (m.waypoints._length > sblimp_MAX_WAYPOINTS)
    return Status::Reject("mission.waypoints", kReasonTooMany);
  if (m.waypoints._length > 0 && m.waypoints._buffer == nullptr)
    return Inconsistent("mission.waypoints");
  for (std::uint32_t i = 0; i < m.waypoints._length; ++i) {
    const sblimp_Waypoint& w = m.waypoints._buffer[i];
    if (!AllFinite(w.p_W)) return NotFinite("mission.waypoints.p_W");
    if (!std::isfinite(w.yaw_rad)) return NotFinite("mission.waypoints.yaw_rad");
    if (!std::isfinite(w.hold_s)) return NotFinite("mission.waypoints.hold_s");
  }
  return Status::Ok();
}

// normal_W as (axis 0/1/2 = x/y/z, sign); zero means +z.
Status DecodeNormal(const sblimp_Vec3& n, int* axis, int* sign) {
  const double c[3] = {n.x, n.y, n.z};
  if (c[0] == 0.0 && c[1] == 0.0 && c[2] == 0.0) {
    *axis = 2;
    *sign = 1;
    return Status::Ok();
  }
  int found = -1;
  for (int i = 0; i < 3; ++i) {
    if (std::abs(std::abs(c[i]) - 1.0) <= kAxisTolerance) {
      found = i;
    } else if (std::abs(c[i]) > kAxisTolerance) {
      return OutOfRange("mission.normal_W");
    }
  }
  if (found < 0) return OutOfRange("mission.normal_W");
  *axis = found;
  *sign = c[found] > 0 ? 1 : -1;
  return Status::Ok();
}

sblimp_Vec3 AxisVector(int axis, int sign) {
  sblimp_Vec3 v{0.0, 0.0, 0.0};
  const double s = static_cast<double>(sign);
  if (axis == 0) v.x = s;
  if (axis == 1) v.y = s;
  if (axis == 2) v.z = s;
  return v;
}

int PlaneAxis(core::CirclePlane plane) {
  switch (plane) {
    case core::CirclePlane::kXY: return 2;
    case core::CirclePlane::kXZ: return 1;
    case core::CirclePlane::kYZ: return 0;
  }
  return 2;
}

// A constant speed: speed_end equal to speed_start, or 0 ("same").
Status ConstantSpeed(const sblimp_Mission& m, double* speed_mps) {
  if (m.speed_end_mps != 0.0 && m.speed_end_mps != m.speed_start_mps)
    return Inconsistent("mission.speed_end_mps");
  *speed_mps = m.speed_start_mps;
  return Status::Ok();
}

// --- ToMission, per kind -------------------------------------------------

Status RequireFixedYaw(const core::YawSpec& yaw) {
  if (yaw.mode != core::YawMode::kFixed) return NotRepresentable("yaw.mode");
  return Status::Ok();
}

Status Encode(const core::HoverSpec& s, MissionSample* out) {
  out->mission.kind = sblimp_MISSION_KIND_HOVER;
  out->mission.centre_W = ToVec3(s.p_W_m);
  out->mission.yaw_rad = s.yaw_rad;
  return Status::Ok();
}

Status Encode(const core::CircleSpec& s, MissionSample* out) {
  if (s.start_phase_rad != 0.0) return NotRepresentable("circle.start_phase_rad");
  if (Status st = RequireFixedYaw(s.yaw); !st) return st;
  sblimp_Mission& m = out->mission;
  m.kind = sblimp_MISSION_KIND_CIRCLE;
  m.centre_W = ToVec3(s.center_W_m);
  m.normal_W = AxisVector(PlaneAxis(s.plane), static_cast<int>(s.direction));
  m.radius_m = s.radius_m;
  m.speed_start_mps = m.speed_end_mps = s.speed_mps;
  m.yaw_rad = s.yaw.yaw_rad;
  return Status::Ok();
}

Status Encode(const core::HelixSpec& s, MissionSample* out) {
  if (s.start_phase_rad != 0.0) return NotRepresentable("helix.start_phase_rad");
  if (Status st = RequireFixedYaw(s.yaw); !st) return st;
  sblimp_Mission& m = out->mission;
  m.kind = sblimp_MISSION_KIND_HELIX;
  m.centre_W = sblimp_Vec3{s.center_xy_W_m.x(), s.center_xy_W_m.y(), 0.0};
  m.normal_W = AxisVector(2, static_cast<int>(s.direction));
  m.radius_m = s.radius_m;
  m.speed_start_mps = s.speed_start_mps;
  m.speed_end_mps = s.speed_end_mps;
  m.height_start_m = s.z_start_m;
  m.height_end_m = s.z_end_m;
  m.duration_s = s.duration_s;
  m.yaw_rad = s.yaw.yaw_rad;
  return Status::Ok();
}

Status Encode(const core::FigureEightSpec& s, MissionSample* out) {
  if (std::abs(s.half_height_m - 0.5 * s.half_width_m) > 1e-12 * s.half_width_m)
    return NotRepresentable("figure_eight.half_height_m");
  if (Status st = RequireFixedYaw(s.yaw); !st) return st;
  sblimp_Mission& m = out->mission;
  m.kind = sblimp_MISSION_KIND_FIGURE_EIGHT;
  m.centre_W = ToVec3(s.center_W_m);
  m.radius_m = s.half_width_m;
  m.speed_start_mps = m.speed_end_mps =
      FigureEightPerimeter_m(s.half_width_m, s.half_height_m) / s.period_s;
  m.yaw_rad = s.yaw.yaw_rad;
  return Status::Ok();
}

Status Encode(const core::WaypointsSpec& s, MissionSample* out) {
  if (s.points_W_m.size() > sblimp_MAX_WAYPOINTS)
    return Status::Reject("waypoints.points_W_m", kReasonTooMany);
  if (Status st = RequireFixedYaw(s.yaw); !st) return st;
  sblimp_Mission& m = out->mission;
  m.kind = sblimp_MISSION_KIND_WAYPOINTS;
  m.speed_start_mps = m.speed_end_mps = s.cruise_speed_mps;
  out->waypoints.assign(s.points_W_m.size(), sblimp_Waypoint{});
  for (std::size_t i = 0; i < s.points_W_m.size(); ++i) {
    sblimp_Waypoint& w = out->waypoints[i];
    w.p_W = ToVec3(s.points_W_m[i]);
    w.yaw_rad = (i == 0 || s.segment_yaw_rad.empty()) ? s.yaw.yaw_rad : s.segment_yaw_rad[i - 1];
    w.hold_s = 0.0;
  }
  return Status::Ok();
}

// --- FromMission, per kind ------------------------------------------------

Status DecodeHover(const sblimp_Mission& m, core::TrajectorySpec* spec) {
  core::HoverSpec s;
  s.p_W_m = ToEigen(m.centre_W);
  s.yaw_rad = m.yaw_rad;
  *spec = s;
  return Status::Ok();
}

Status DecodeCircle(const sblimp_Mission& m, core::TrajectorySpec* spec) {
  core::CircleSpec s;
  int axis = 2, sign = 1;
  if (Status st = DecodeNormal(m.normal_W, &axis, &sign); !st) return st;
  s.plane = axis == 2 ? core::CirclePlane::kXY
                      : (axis == 1 ? core::CirclePlane::kXZ : core::CirclePlane::kYZ);
  s.direction = sign > 0 ? core::TurnDirection::kPositive : core::TurnDirection::kNegative;
  s.center_W_m = ToEigen(m.centre_W);
  s.radius_m = m.radius_m;
  if (Status st = ConstantSpeed(m, &s.speed_mps); !st) return st;
  s.start_phase_rad = 0.0;
  s.yaw = core::YawSpec{core::YawMode::kFixed, m.yaw_rad};
  *spec = s;
  return Status::Ok();
}

Status DecodeHelix(const sblimp_Mission& m, core::TrajectorySpec* spec) {
  int axis = 2, sign = 1;
  if (Status st = DecodeNormal(m.normal_W, &axis, &sign); !st) return st;
  if (axis != 2) return Inconsistent("mission.normal_W");
  if (m.duration_s <= 0.0) return OutOfRange("mission.duration_s");
  core::HelixSpec s;
  s.center_xy_W_m = Eigen::Vector2d(m.centre_W.x, m.centre_W.y);
  s.radius_m = m.radius_m;
  s.z_start_m = m.height_start_m;
  s.z_end_m = m.height_end_m;
  s.speed_start_mps = m.speed_start_mps;
  s.speed_end_mps = m.speed_end_mps;
  s.duration_s = m.duration_s;
  s.start_phase_rad = 0.0;
  s.direction = sign > 0 ? core::TurnDirection::kPositive : core::TurnDirection::kNegative;
  s.yaw = core::YawSpec{core::YawMode::kFixed, m.yaw_rad};
  *spec = s;
  return Status::Ok();
}

Status DecodeFigureEight(const sblimp_Mission& m, core::TrajectorySpec* spec) {
  if (m.radius_m <= 0.0) return OutOfRange("mission.radius_m");
  double speed_mps = 0.0;
  if (Status st = ConstantSpeed(m, &speed_mps); !st) return st;
  if (speed_mps <= 0.0) return OutOfRange("mission.speed_start_mps");
  core::FigureEightSpec s;
  s.center_W_m = ToEigen(m.centre_W);
  s.half_width_m = m.radius_m;
  s.half_height_m = 0.5 * m.radius_m;
  s.period_s = FigureEightPerimeter_m(s.half_width_m, s.half_height_m) / speed_mps;
  if (!std::isfinite(s.period_s)) return OutOfRange("mission.speed_start_mps");
  s.yaw = core::YawSpec{core::YawMode::kFixed, m.yaw_rad};
  *spec = s;
  return Status::Ok();
}

Status DecodeWaypoints(const sblimp_Mission& m, core::TrajectorySpec* spec) {
  const std::uint32_t n = m.waypoints._length;
  if (n == 0) return OutOfRange("mission.waypoints");
  core::WaypointsSpec s;
  if (Status st = ConstantSpeed(m, &s.cruise_speed_mps); !st) return st;
  bool same_yaw = true;
  for (std::uint32_t i = 0; i < n; ++i) {
    const sblimp_Waypoint& w = m.waypoints._buffer[i];
    if (w.hold_s != 0.0) return NotRepresentable("mission.waypoints.hold_s");
    s.points_W_m.push_back(ToEigen(w.p_W));
    if (w.yaw_rad != m.waypoints._buffer[0].yaw_rad) same_yaw = false;
  }
  s.yaw = core::YawSpec{core::YawMode::kFixed, m.waypoints._buffer[0].yaw_rad};
  if (!same_yaw) {
    for (std::uint32_t i = 1; i < n; ++i) s.segment_yaw_rad.push_back(m.waypoints._buffer[i].yaw_rad);
  }
  *spec = std::move(s);
  return Status::Ok();
}

}  // namespace

bool IsNonFinite(const core::Status& status) {
  return !status.ok() && std::strcmp(status.reason(), kReasonNotFinite) == 0;
}
bool IsUnknownVehicle(const core::Status& status) {
  return !status.ok() && std::strcmp(status.reason(), kReasonUnknownVehicle) == 0;
}

double FigureEightPerimeter_m(double half_width_m, double half_height_m) {
  // |d/dt (a sin(wt), b sin(2wt))| integrated over a period; with u = wt the
  // length is the integral over [0, 2 pi] of sqrt(a^2 cos^2 u + 4 b^2 cos^2 2u).
  // Composite Simpson: the integrand is smooth and periodic, so this is
  // accurate to round-off well before 4096 intervals.
  constexpr int kIntervals = 4096;
  const double h = 2.0 * kPi / kIntervals;
  auto f = [&](double u) {
    const double dx = half_width_m * std::cos(u);
    const double dy = 2.0 * half_height_m * std::cos(2.0 * u);
    return std::sqrt(dx * dx + dy * dy);
  };
  double sum = f(0.0) + f(2.0 * kPi);
  for (int i = 1; i < kIntervals; ++i) sum += (i % 2 == 1 ? 4.0 : 2.0) * f(i * h);
  return sum * h / 3.0;
}

const char* MissionKindName(const sblimp_Mission& mission) {
  // Read as bits: a kind this build does not know is not a valid enum value.
  std::int32_t kind = 0;
  std::memcpy(&kind, &mission.kind, sizeof kind);
  switch (kind) {
    case sblimp_MISSION_KIND_HOVER: return "hover";
    case sblimp_MISSION_KIND_CIRCLE: return "circle";
    case sblimp_MISSION_KIND_HELIX: return "helix";
    case sblimp_MISSION_KIND_FIGURE_EIGHT: return "figure_eight";
    case sblimp_MISSION_KIND_WAYPOINTS: return "waypoints";
    case sblimp_MISSION_KIND_LAND: return "land";
    case sblimp_MISSION_KIND_STOP: return "stop";
  }
  return "unknown";
}

core::Status ToMission(const MissionOrder& order, MissionSample* out) {
  if (!std::isfinite(order.duration_s)) return NotFinite("order.duration_s");
  if (order.duration_s < 0.0) return OutOfRange("order.duration_s");
  MissionSample sample;
  sblimp_Mission& m = sample.mission;
  m.vehicle_id = order.vehicle_id;
  m.mission_id = order.mission_id;
  m.duration_s = order.duration_s;
  Status status = Status::Ok();
  if (const auto* spec = std::get_if<core::TrajectorySpec>(&order.action)) {
    status = core::Validate(*spec);
    if (!status) return status;
    status = std::visit([&](const auto& s) { return Encode(s, &sample); }, *spec);
    if (!status) return status;
    if (std::holds_alternative<core::HelixSpec>(*spec) && order.duration_s != 0.0 &&
        order.duration_s != m.duration_s)
      return Inconsistent("order.duration_s");
  } else if (const auto* land = std::get_if<LandAction>(&order.action)) {
    if (!std::isfinite(land->x_W_m) || !std::isfinite(land->y_W_m)) return NotFinite("land.xy_W_m");
    m.kind = sblimp_MISSION_KIND_LAND;
    m.centre_W = sblimp_Vec3{land->x_W_m, land->y_W_m, 0.0};
  } else {
    m.kind = sblimp_MISSION_KIND_STOP;
  }
  m.waypoints._buffer = sample.waypoints.empty() ? nullptr : sample.waypoints.data();
  m.waypoints._length = static_cast<std::uint32_t>(sample.waypoints.size());
  m.waypoints._maximum = m.waypoints._length;
  m.waypoints._release = false;
  *out = std::move(sample);
  return Status::Ok();
}

core::Status ToMission(std::uint16_t vehicle_id, std::uint32_t mission_id,
                       const core::TrajectorySpec& spec, MissionSample* out, double duration_s) {
  MissionOrder order;
  order.vehicle_id = vehicle_id;
  order.mission_id = mission_id;
  order.action = spec;
  order.duration_s = duration_s;
  return ToMission(order, out);
}

core::Status ToLandMission(std::uint16_t vehicle_id, std::uint32_t mission_id, double x_W_m,
                           double y_W_m, MissionSample* out) {
  MissionOrder order;
  order.vehicle_id = vehicle_id;
  order.mission_id = mission_id;
  order.action = LandAction{x_W_m, y_W_m};
  return ToMission(order, out);
}

core::Status ToStopMission(std::uint16_t vehicle_id, std::uint32_t mission_id,
                           MissionSample* out) {
  MissionOrder order;
  order.vehicle_id = vehicle_id;
  order.mission_id = mission_id;
  order.action = StopAction{};
  return ToMission(order, out);
}

core::Status FromMission(const sblimp_Mission& m, MissionOrder* out) {
  if (Status st = CheckAllFinite(m); !st) return st;
  if (m.duration_s < 0.0) return OutOfRange("mission.duration_s");
  MissionOrder order;
  order.vehicle_id = m.vehicle_id;
  order.mission_id = m.mission_id;
  order.duration_s = m.duration_s;
  // The kind as received: a broken writer may send any integer, and
  // loading that as the enum type is undefined, so it is read as its bits.
  std::int32_t kind = 0;
  static_assert(sizeof kind == sizeof m.kind, "MissionKind is a 32-bit enum");
  std::memcpy(&kind, &m.kind, sizeof kind);
  const bool uses_waypoints = kind == sblimp_MISSION_KIND_WAYPOINTS;
  if (!uses_waypoints && m.waypoints._length != 0) return Inconsistent("mission.waypoints");

  core::TrajectorySpec spec;
  Status status = Status::Ok();
  switch (kind) {
    case sblimp_MISSION_KIND_HOVER: status = DecodeHover(m, &spec); break;
    case sblimp_MISSION_KIND_CIRCLE: status = DecodeCircle(m, &spec); break;
    case sblimp_MISSION_KIND_HELIX: status = DecodeHelix(m, &spec); break;
    case sblimp_MISSION_KIND_FIGURE_EIGHT: status = DecodeFigureEight(m, &spec); break;
    case sblimp_MISSION_KIND_WAYPOINTS: status = DecodeWaypoints(m, &spec); break;
    case sblimp_MISSION_KIND_LAND:
      order.action = LandAction{m.centre_W.x, m.centre_W.y};
      *out = std::move(order);
      return Status::Ok();
    case sblimp_MISSION_KIND_STOP:
      order.action = StopAction{};
      *out = std::move(order);
      return Status::Ok();
    default: return Status::Reject("mission.kind", kReasonUnknownKind);
  }
  if (!status) return status;
  // The spec's own checks, under its field names ("circle.radius_m").
  if (status = core::Validate(spec); !status) return status;
  order.action = std::move(spec);
  *out = std::move(order);
  return Status::Ok();
}

core::Status FromMission(const sblimp_Mission& mission, std::uint16_t expected_vehicle_id,
                         MissionOrder* out) {
  if (mission.vehicle_id != expected_vehicle_id)
    return Status::Reject("mission.vehicle_id", kReasonUnknownVehicle);
  return FromMission(mission, out);
}

}  // namespace sblimp::agents
