#pragma once
/// @file
/// The paper's simulation study (Simulation section) as pure functions: fly
/// one run of the protocol and measure it, define the three studies (L_b,
/// mass, speed), and name what the paper names about them.
///
/// Protocol (docs/model.md): the circle of radius R in the x-z plane at speed v
/// for a duration, dt = 1 ms, the controller every step, explicit Euler, no
/// motor lag, starting on the path at its reference velocity:
///   v_d(t) = v [-sin(v t / R), cos(v t / R)],  r(0) = (R, 0),  v(0) = v_d(0).
/// Metrics are taken after every step against the reference at that time.
///
/// Inputs: a SweepPoint (vehicle parameters + protocol), validated through
/// one parameter table (SweepParamTable) that names vehicle fields as
/// PlanarParamTable does ("body.L_b_m") and protocol fields as
/// "protocol.speed_mps". Output: RunMetrics. No state between runs, no
/// allocation in a run, deterministic: the caller may fly runs on as many
/// threads as it likes.

#include <optional>
#include <string>
#include <vector>

#include "sblimp/core/params.h"
#include "sblimp/core/planar_flight.h"
#include "sblimp/core/status.h"

namespace sblimp::core {

struct CircleProtocol {
  double radius_m = 1.0;     ///< circle radius
  double speed_mps = 0.1;    ///< speed along the circle
  double duration_s = 100.0; ///< flight time
  double dt_s = 1e-3;        ///< integration and control step
};

/// Everything one run depends on.
struct SweepPoint {
  PlanarParams vehicle;
  CircleProtocol protocol;
};

/// Every sweepable scalar: the vehicle's (PlanarParamTable's names) and the
/// protocol's ("protocol.*").
const std::vector<ParamSpec<SweepPoint>>& SweepParamTable();
std::vector<ParamError> Validate(const SweepPoint& point);

/// The built-in vehicle parameter sets.
/// "reproduction": docs/model.md's planar reproduction set (PlanarParams{}).
/// "vehicle-cut": the planar cut of the 3-D vehicle through two opposite
/// rotors of the X frame: a_x = arm = 0.046 m (c = 0.056 m), the X frame's
/// a_z, tilt, pitch inertia and rotor limits, the paper's m, f_b, L_b = 0.3.
PlanarParams ReproductionSet();
PlanarParams VehicleCutSet();
/// By name; nullopt when unknown.
std::optional<PlanarParams> NamedParamSet(const std::string& name);

struct RunMetrics {
  double max_velocity_error_mps = 0;   ///< max over steps of |v_d - v|
  double mean_velocity_error_mps = 0;
  double min_velocity_error_mps = 0;
  double max_pitch_deg = 0;            ///< max over steps of |theta|
  double mean_pitch_deg = 0;
  double below_min_share = 0;          ///< share of steps with a rotor asked < u_min, 0..1
  double above_max_share = 0;          ///< share of steps with a rotor asked > u_max, 0..1
  bool saturated = false;              ///< any rotor ever beyond a limit
  double first_saturation_s = 0;       ///< time of the first such step (valid if saturated)
  bool first_saturation_below_min = false;  ///< the first one asked below u_min
  bool first_saturation_above_max = false;  ///< the first one asked above u_max
  double min_rotor_demand_N = 0;       ///< smallest commanded force before the clamp
  double max_rotor_demand_N = 0;       ///< largest commanded force before the clamp
  double height_change_m = 0;          ///< final z minus the path's z at the end
  long steps = 0;
};

/// Flies one run. Rejects a point that fails Validate.
Status FlyCircle(const SweepPoint& point, RunMetrics* out);
/// Flies `count` runs (out[i] for points[i]), four of equal length at a
/// time in lockstep: the same results as FlyCircle one by one, bit for
/// bit, at four times the rate. Rejects the batch if any point is invalid.
Status FlyCircles(const SweepPoint* points, std::size_t count, RunMetrics* out);

/// One parameter from start to stop (inclusive) in steps.
struct SweepRange {
  std::string param;
  double start = 0, stop = 0, step = 0;
};
/// Problems with a range (empty when good): unknown parameter, non-finite
/// bounds, step <= 0, start > stop, more than max_runs values.
std::vector<ParamError> Validate(const SweepRange& range, std::size_t max_runs = 1000000);
/// start, start + step, ... up to stop (within 1e-9 of a step), each value
/// computed as start + i step so that steps do not drift.
std::vector<double> Values(const SweepRange& range);

/// The paper's three studies and their base points.
struct Preset {
  std::string name;   ///< "lb", "mass", "speed"
  std::string what;   ///< one line for --help and the report
  SweepRange range;
  /// Applies the study's fixed settings to a point (e.g. L_b = 0.3 m).
  void (*base)(SweepPoint*);
};
const std::vector<Preset>& Presets();
const Preset* FindPreset(const std::string& name);

/// What the paper names at the end of a study, read off its runs.
struct SweepFindings {
  /// The first swept value at which a rotor saturates, and which limit.
  std::optional<double> first_saturation_value;
  bool first_saturation_below_min = false;
  bool first_saturation_above_max = false;
  /// The first swept value from which velocity tracking is lost for good:
  /// mean error above `lost_share` of the run's speed at it and every
  /// value after it.
  std::optional<double> tracking_lost_value;
  /// The widest contiguous stretch of values whose |height change| stays
  /// within `height_tolerance_m`.
  std::optional<double> height_held_from, height_held_to;
};
struct FindingsOptions {
  double lost_share = 0.25;
  double height_tolerance_m = 0.05;
};
/// `values[i]` was flown with `points[i]` and measured `runs[i]`.
SweepFindings Summarize(const std::vector<double>& values, const std::vector<SweepPoint>& points,
                        const std::vector<RunMetrics>& runs,
                        const FindingsOptions& options = FindingsOptions{});

}  // namespace sblimp::core
