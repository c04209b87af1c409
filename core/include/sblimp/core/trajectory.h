#pragma once
/// @file
/// Reference trajectories: pure functions of time that give the position,
/// velocity, acceleration and yaw a blimp is asked to follow.
///
/// Contract
/// - Input: `t_s`, seconds since the trajectory's own start (the shell
///   subtracts the mission start time; core reads no clock). t_s must be
///   finite and >= 0: before the start there is no reference, so it is
///   rejected, not extrapolated.
/// - Output: `TrajectorySample` in the world frame W (z up): p_W_m, v_W_mps,
///   a_W_mps2 (feedforward), yaw_rad and yaw_rate_radps. v is the exact time
///   derivative of p, and a of v, wherever the path is smooth.
/// - State: none. A `Trajectory` is an immutable value built once from a
///   spec by `Trajectory::Create` (which validates it and may allocate);
///   `Sample` is const, allocates nothing and can be called from any number
///   of blimps at once.
/// - Parameters: the spec structs below, each with units in its names and a
///   `Validate()` that names the first bad field ("circle.radius_m") and why.
///
/// Kinds
/// - Hover: a fixed point and yaw, forever.
/// - Circle: centre, radius, constant speed, in the xy (horizontal), xz or yz
///   (vertical) plane. With phase theta(t) = start_phase + s v t / R,
///   p = c + R (cos theta e1 + sin theta e2), v = s v (-sin theta e1 +
///   cos theta e2). In the xz plane with start phase 0 and s = +1 this is the
///   paper's planar path v_d(t) = v [-sin(v t/R), cos(v t/R)], starting at
///   c + (R, 0) and moving in +z (docs/model.md slip 3 corrects the printed
///   formula).
/// - Helix: a horizontal circle whose speed ramps linearly from a start to an
///   end speed over a duration while the height climbs at a constant rate
///   from a start to an end height. The phase is the integral of v(t)/R, so
///   it is quadratic in t. Model.md slip 7: the paper's printed helix does
///   not close, so ours takes both heights, both speeds and the duration and
///   derives the rates. After the duration it holds the end point with zero
///   velocity.
/// - Figure eight: a lemniscate of Gerono in the horizontal plane,
///   p = c + (a sin(w t), b sin(2 w t), 0), w = 2 pi / period. It starts at
///   the centre, crosses it every half period, and its speed never vanishes.
/// - Waypoints: straight segments between consecutive points flown at a
///   constant cruise speed, holding the last point (zero velocity) after the
///   last segment. Acceleration is zero inside segments; the velocity steps
///   at the corners (a corner has no finite feedforward). One point is a
///   hover.
///
/// Yaw: `YawMode::kFixed` holds `yaw_rad` as given. `kFaceVelocity` points
/// the body x axis along the horizontal velocity, yaw = atan2(v_y, v_x) in
/// (-pi, pi], with yaw_rate = (v_x a_y - v_y a_x) / (v_x^2 + v_y^2). It is
/// refused for vertical circles (the heading would flip by pi twice a lap).
/// For waypoints the heading is the segment's horizontal direction; a purely
/// vertical segment keeps the previous heading (yaw_rad before any
/// horizontal one). Waypoints may instead carry one yaw per segment.
/// When a finite trajectory ends, the yaw holds its final value.

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <variant>
#include <vector>

#include "sblimp/core/status.h"

namespace sblimp::core {

/// One reference sample in the world frame W (z up).
struct TrajectorySample {
  Eigen::Vector3d p_W_m = Eigen::Vector3d::Zero();     ///< position [m]
  Eigen::Vector3d v_W_mps = Eigen::Vector3d::Zero();   ///< velocity [m/s]
  Eigen::Vector3d a_W_mps2 = Eigen::Vector3d::Zero();  ///< acceleration [m/s^2]
  double yaw_rad = 0.0;                                ///< heading about +z [rad]
  double yaw_rate_radps = 0.0;                         ///< d(yaw)/dt [rad/s]
};

enum class YawMode : std::uint8_t {
  kFixed,         ///< yaw = yaw_rad, yaw_rate = 0
  kFaceVelocity,  ///< yaw along the horizontal velocity
};

/// How a moving trajectory sets its yaw.
struct YawSpec {
  YawMode mode = YawMode::kFixed;
  /// [rad] the fixed yaw; under kFaceVelocity only the heading used where
  /// the horizontal velocity has no direction (see the file comment).
  double yaw_rad = 0.0;
};

/// The plane of a circle, named by its two axes e1, e2.
enum class CirclePlane : std::uint8_t {
  kXY,  ///< horizontal: e1 = x, e2 = y
  kXZ,  ///< vertical: e1 = x, e2 = z (the paper's planar simulation)
  kYZ,  ///< vertical: e1 = y, e2 = z
};

/// Sense of travel: kPositive turns from e1 toward e2 (counter-clockwise
/// seen from +z for kXY).
enum class TurnDirection : std::int8_t { kPositive = 1, kNegative = -1 };

/// Hold a point.
struct HoverSpec {
  Eigen::Vector3d p_W_m = Eigen::Vector3d::Zero();  ///< [m] point to hold
  double yaw_rad = 0.0;                             ///< [rad] yaw to hold
  Status Validate() const;
};

/// Constant-speed circle. Defaults: the paper's 1 m circle at 0.1 m/s.
struct CircleSpec {
  Eigen::Vector3d center_W_m = Eigen::Vector3d::Zero();  ///< [m]
  double radius_m = 1.0;                                 ///< [m] > 0
  double speed_mps = 0.1;                                ///< [m/s] > 0, speed along the circle
  CirclePlane plane = CirclePlane::kXY;
  double start_phase_rad = 0.0;  ///< [rad] angle from e1 toward e2 at t = 0
  TurnDirection direction = TurnDirection::kPositive;
  YawSpec yaw;
  Status Validate() const;
};

/// Horizontal helix with a linear speed ramp and a constant climb rate.
/// Defaults: the paper's helix made consistent (slip 7): 0.35 m to 1.43 m,
/// 0.06 to 0.35 m/s over 540 s, i.e. 2 mm/s and 0.000537 m/s^2.
struct HelixSpec {
  Eigen::Vector2d center_xy_W_m = Eigen::Vector2d::Zero();  ///< [m] axis (x, y)
  double radius_m = 1.0;                                    ///< [m] > 0
  double z_start_m = 0.35;                                  ///< [m] height at t = 0
  double z_end_m = 1.43;                                    ///< [m] height at t = duration_s
  double speed_start_mps = 0.06;  ///< [m/s] > 0, horizontal speed at t = 0
  double speed_end_mps = 0.35;    ///< [m/s] > 0, horizontal speed at t = duration_s
  double duration_s = 540.0;      ///< [s] > 0
  double start_phase_rad = 0.0;   ///< [rad] angle from +x toward +y at t = 0
  TurnDirection direction = TurnDirection::kPositive;
  YawSpec yaw;
  Status Validate() const;

  /// [m/s] constant vertical speed, (z_end - z_start) / duration.
  double ClimbRate_mps() const { return (z_end_m - z_start_m) / duration_s; }
  /// [m/s^2] constant horizontal speed ramp, (v_end - v_start) / duration.
  double SpeedRate_mps2() const { return (speed_end_mps - speed_start_mps) / duration_s; }
  /// [rad] closed-form phase at t_s in [0, duration_s]:
  /// start_phase + s (v_start t + 0.5 SpeedRate t^2) / R.
  double Phase_rad(double t_s) const {
    const double arc_m = speed_start_mps * t_s + 0.5 * SpeedRate_mps2() * t_s * t_s;
    return start_phase_rad + static_cast<double>(static_cast<int>(direction)) * (arc_m / radius_m);
  }
};

/// Horizontal figure eight (lemniscate of Gerono), see the file comment.
struct FigureEightSpec {
  Eigen::Vector3d center_W_m = Eigen::Vector3d::Zero();  ///< [m] crossing point
  double half_width_m = 1.0;                             ///< [m] > 0, extent along x
  double half_height_m = 0.5;                            ///< [m] > 0, extent along y
  double period_s = 60.0;                                ///< [s] > 0, one full figure
  YawSpec yaw;
  Status Validate() const;
};

/// Straight segments at a cruise speed, holding the last point.
struct WaypointsSpec {
  std::vector<Eigen::Vector3d> points_W_m;  ///< [m] >= 1, no consecutive duplicates
  double cruise_speed_mps = 0.1;            ///< [m/s] > 0
  YawSpec yaw;
  /// [rad] optional: empty, or one yaw per segment (points - 1 values),
  /// held during that segment (the yaw steps at the corner) and after the
  /// end. Requires yaw.mode == kFixed.
  std::vector<double> segment_yaw_rad;
  Status Validate() const;
};

/// The most points a waypoints mission may have (the Mission topic carries 64).
inline constexpr std::size_t kMaxWaypoints = 1000;
/// Consecutive waypoints closer than this are duplicates [m].
inline constexpr double kMinWaypointSpacing_m = 1e-9;

/// One range of the mission table below, with the reasons a refusal gives
/// (string literals: a Status carries them without allocating).
struct MissionLimit {
  double min;
  double max;
  const char* below;  ///< reason for a value below min
  const char* above;  ///< reason for a value above max
};

/// The ranges every mission is held to, wherever it comes from: the swarm
/// file (config's loader reads each number against them, so its error names
/// the line) and a live Mission (each spec's Validate, which FromMission and
/// Trajectory::Create call). A blimp flies about 0.1 m/s in a room a few
/// metres wide; beyond these it could not fly the mission anywhere.
namespace mission_limits {
inline constexpr MissionLimit kRadius_m{1e-3, 100.0, "below 0.001 m", "above 100 m"};
inline constexpr MissionLimit kSpeed_mps{1e-4, 5.0, "below 0.0001 m/s", "above 5 m/s"};
inline constexpr MissionLimit kDuration_s{1e-3, 1e6, "below 0.001 s", "above 1e6 s"};
/// Any coordinate of a point in W (centres, waypoints, heights).
inline constexpr MissionLimit kCoordinate_m{-1e4, 1e4, "below -10 km", "above 10 km"};
inline constexpr MissionLimit kHeight_m{-100.0, 100.0, "below -100 m", "above 100 m"};
/// Yaw and start phases: one turn either way (the file's +-360 deg).
inline constexpr MissionLimit kAngle_rad{-6.283185307179587, 6.283185307179587,
                                         "below -360 deg", "above 360 deg"};
}  // namespace mission_limits


using TrajectorySpec =
    std::variant<HoverSpec, CircleSpec, HelixSpec, FigureEightSpec, WaypointsSpec>;

/// Validates whichever spec the variant holds.
Status Validate(const TrajectorySpec& spec);

/// The axis-aligned box the path of `spec` stays in [m] (the reference
/// never leaves it, whatever t). Valid specs only.
void PathBounds(const TrajectorySpec& spec, Eigen::Vector3d* min_W_m, Eigen::Vector3d* max_W_m);

/// An immutable, validated trajectory. Default-constructed, it holds nothing
/// and every Sample is rejected.
class Trajectory {
 public:
  Trajectory() = default;

  /// Validates `spec` and precomputes what sampling needs (waypoint times).
  /// On rejection `*out` is left unchanged. May allocate.
  static Status Create(const TrajectorySpec& spec, Trajectory* out);

  /// Reference at t_s seconds after the start. Rejects a non-finite or
  /// negative t_s ("t_s"), an empty trajectory ("trajectory"), and (never
  /// for sane specs) a result that overflowed ("sample"). `*out` is written
  /// only on success. Allocates nothing.
  Status Sample(double t_s, TrajectorySample* out) const;

  /// [s] when a finite trajectory (helix, waypoints with >= 2 points) stops
  /// moving; nullopt for hover, circle, figure eight and empty.
  std::optional<double> end_time_s() const;

  bool empty() const { return !spec_.has_value(); }
  /// The spec this trajectory was built from; requires !empty().
  const TrajectorySpec& spec() const { return *spec_; }

 private:
  Status SampleWaypoints(const WaypointsSpec& w, double t_s, TrajectorySample* s) const;

  std::optional<TrajectorySpec> spec_;
  // Waypoints only: knot_t_s_[i] is when point i is reached [s];
  // segment_dir_W_[i] the unit direction and segment_yaw_rad_[i] the yaw of
  // the segment from point i to i + 1.
  std::vector<double> knot_t_s_;
  std::vector<Eigen::Vector3d> segment_dir_W_;
  std::vector<double> segment_yaw_rad_;
};

}  // namespace sblimp::core
