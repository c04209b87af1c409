#include "sblimp/core/flight_computer.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "sblimp/core/onboard.h"

namespace sblimp::core {
namespace {

const FlightComputerParams& RequireValid(const FlightComputerParams& p) {
  const auto errors = Validate(p.believed);
  if (!errors.empty())
    throw std::invalid_argument("invalid believed vehicle parameters: " + Describe(errors));
  if (const Status s = p.Validate(); !s)
    throw std::invalid_argument(std::string("invalid flight computer parameters: ") + s.field() +
                                ": " + s.reason());
  return p;
}

bool Inside(const Eigen::Vector3d& p, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  return (p.array() >= lo.array()).all() && (p.array() <= hi.array()).all();
}

}  // namespace

Status FlightComputerParams::Validate() const {
  if (!core::Validate(believed).empty())
    return Status::Reject("believed", "invalid vehicle parameters (see Validate(VehicleParams))");
  if (const Status s = estimator.Validate(); !s) return s;
  if (const Status s = supervisor.Validate(); !s) return s;
  const GeofenceParams& g = geofence;
  SBLIMP_REQUIRE_FINITE(g.min_W_m, "geofence.min_W_m");
  SBLIMP_REQUIRE_FINITE(g.max_W_m, "geofence.max_W_m");
  if (!(g.max_W_m.array() > g.min_W_m.array()).all())
    return Status::Reject("geofence.max_W_m", "not above min_W_m on every axis");
  const double half_side = 0.5 * (g.max_W_m - g.min_W_m).minCoeff();
  if (!std::isfinite(g.margin_m) || g.margin_m < 0 || g.margin_m >= half_side)
    return Status::Reject("geofence.margin_m", "must be in [0, half the fence's smallest side)");
  if (!std::isfinite(g.lookahead_s) || g.lookahead_s < 0 || g.lookahead_s > 60)
    return Status::Reject("geofence.lookahead_s", "must be in [0, 60]");
  return Status::Ok();
}

FlightComputer::FlightComputer(const FlightComputerParams& params)
    : params_(RequireValid(params)),
      estimator_(params.estimator, params.believed),
      controller_(params.believed) {}

Status CheckInsideGeofence(const TrajectorySpec& spec, const GeofenceParams& fence) {
  if (!fence.enabled) return Status::Ok();
  Eigen::Vector3d lo, hi;
  PathBounds(spec, &lo, &hi);
  static constexpr const char* kBelow[3] = {"path leaves the geofence (below min x)",
                                            "path leaves the geofence (below min y)",
                                            "path leaves the geofence (below min z)"};
  static constexpr const char* kAbove[3] = {"path leaves the geofence (above max x)",
                                            "path leaves the geofence (above max y)",
                                            "path leaves the geofence (above max z)"};
  for (int i = 0; i < 3; ++i) {
    if (lo[i] < fence.min_W_m[i]) return Status::Reject("geofence", kBelow[i]);
    if (hi[i] > fence.max_W_m[i]) return Status::Reject("geofence", kAbove[i]);
  }
  return Status::Ok();
}

Status FlightComputer::OnImu(const ImuMeasurement& imu) {
  const Status s = estimator_.OnImu(imu);
  if (!s) ++counters_.imu_rejected;
  return s;
}

Status FlightComputer::OnMocap(const PoseMeasurement& pose) {
  const Status s = estimator_.OnPose(pose);
  if (!s) ++counters_.mocap_rejected;
  return s;
}

Status FlightComputer::SetMission(const TrajectorySpec& spec, std::int64_t start_ns) {
  landing_ = stopping_ = false;
  Trajectory t;
  if (const Status s = Trajectory::Create(spec, &t); !s) return s;
  if (start_ns < 0) return Status::Reject("start_ns", "negative");
  trajectory_ = std::move(t);
  mission_start_ns_ = start_ns;
  mission_active_ = true;
  land_requested_ = false;
  return Status::Ok();
}

void FlightComputer::Land() {
  mission_active_ = false;
  land_requested_ = true;
  landing_ = stopping_ = false;
}

bool FlightComputer::StartEnding(const TrajectorySpec& spec, std::int64_t now_ns) {
  if (SetMission(spec, now_ns)) return true;
  Land();
  return false;
}

void FlightComputer::LandAt(double x_W_m, double y_W_m, std::int64_t now_ns) {
  const GeofenceParams& fence = params_.geofence;
  const Eigen::Vector3d target(x_W_m, y_W_m, fence.min_W_m.z() + fence.margin_m);
  WaypointsSpec path;
  path.points_W_m = {last_here_W_m_, target};
  if ((last_here_W_m_ - target).norm() < 1e-6) path.points_W_m.pop_back();
  path.cruise_speed_mps = kLandSpeed_mps;
  path.yaw.yaw_rad = last_reference_yaw_rad_;
  landing_ = StartEnding(path, now_ns);
  land_target_W_m_ = target;
}

void FlightComputer::StopAndHold(std::int64_t now_ns) {
  stopping_ = StartEnding(HoverSpec{last_here_W_m_, last_reference_yaw_rad_}, now_ns);
  stop_at_ns_ = now_ns + kStopHold_ns;
}

void FlightComputer::SetEmergencyStop(bool asserted) {
  estop_ = asserted;
  // A reset after the estop must not take off into the old mission.
  if (asserted) mission_active_ = false;
}

void FlightComputer::ResetSupervisor() { reset_requested_ = true; }

bool FlightComputer::ApplyGeofence(const RigidBodyState& x, TrajectorySample* ref,
                                   bool* outside) const {
  const GeofenceParams& g = params_.geofence;
  *outside = !Inside(x.p_W_m, g.min_W_m, g.max_W_m);
  if (!g.enabled) return false;
  const Eigen::Vector3d lo = g.min_W_m.array() + g.margin_m;
  const Eigen::Vector3d hi = g.max_W_m.array() - g.margin_m;
  // About to leave (or already out): hold at the nearest point inside.
  const Eigen::Vector3d p_ahead = x.p_W_m + g.lookahead_s * x.v_W_mps;
  if (!Inside(p_ahead, g.min_W_m, g.max_W_m)) {
    ref->p_W_m = x.p_W_m.cwiseMax(lo).cwiseMin(hi);
    ref->v_W_mps.setZero();
    ref->a_W_mps2.setZero();
    ref->yaw_rate_radps = 0;
    return true;
  }
  // A reference outside the shrunk fence stops at its boundary.
  bool acted = false;
  for (int i = 0; i < 3; ++i) {
    const double c = std::clamp(ref->p_W_m[i], lo[i], hi[i]);
    if (c != ref->p_W_m[i]) {
      ref->p_W_m[i] = c;
      ref->v_W_mps[i] = 0;
      ref->a_W_mps2[i] = 0;
      acted = true;
    }
  }
  return acted;
}

Status FlightComputer::Tick(std::int64_t now_ns, FlightComputerOutput* out) {
  const Status s = TickCommand(now_ns, out);
  if (s) CompleteEstimate(now_ns, out);
  return s;
}

void FlightComputer::CompleteEstimate(std::int64_t now_ns, FlightComputerOutput* out) const {
  if (out->has_estimate) estimator_.EstimateUncertainty(now_ns, &out->estimate);
}

// About 110 lines on purpose: the six numbered steps of the file contract
// in order, as crazyflie-firmware's stabilizer.c reads, so one tick can be
// followed top to bottom; each step is a few lines calling its unit.
Status FlightComputer::TickCommand(std::int64_t now_ns, FlightComputerOutput* out) {
  if (now_ns < 0 || (ticked_ && now_ns < last_tick_ns_)) {
    ++counters_.ticks_rejected;
    out->counters = counters_;
    out->counters.estimator = estimator_.counters();
    return Status::Reject("now_ns", "negative or before the last tick");
  }
  ticked_ = true;
  last_tick_ns_ = now_ns;
  ++counters_.ticks;
  // 0. The end of a flight: a landing at its point, a stop held its time.
  if (landing_ && last_has_estimate_ && (last_here_W_m_ - land_target_W_m_).norm() < kLandReached_m)
    Land();
  if (stopping_ && now_ns >= stop_at_ns_) Land();
  const VehicleParams& vp = params_.believed;

  // 1. Estimate (the state; its uncertainty in CompleteEstimate).
  out->has_estimate = static_cast<bool>(estimator_.EstimateState(now_ns, &out->estimate));
  const RigidBodyState& x = out->estimate.state;
  const bool has_pose = out->has_estimate && out->estimate.has_pose;

  // 2. Reference: the mission at its own time, its first point before the
  // start; without a mission, where the blimp is.
  TrajectorySample ref;
  bool ref_ok = false;
  if (mission_active_) {
    const double t_s = static_cast<double>(std::max<std::int64_t>(0, now_ns - mission_start_ns_)) * 1e-9;
    ref_ok = static_cast<bool>(trajectory_.Sample(t_s, &ref));
    if (!ref_ok) ++counters_.reference_rejections;
  }
  if (!ref_ok) {
    ref = TrajectorySample{};
    if (out->has_estimate) {
      ref.p_W_m = x.p_W_m;
      ref.yaw_rad = YawOf(x.q_WB);
    }
  }

  // 3. Geofence.
  out->geofence_active = false;
  out->outside_geofence = false;
  if (out->has_estimate) {
    out->geofence_active = ApplyGeofence(x, &ref, &out->outside_geofence);
    if (out->geofence_active) ++counters_.geofence_ticks;
  }
  out->reference = ref;

  // 4. Control on the estimate, the lift estimate as feedforward.
  const double lift_ff_mps2 =
      LiftFeedforward_mps2(out->estimate.buoyancy_correction_N, vp.body.mass_kg);
  ControlOutput ctrl;
  bool ctrl_ok = false;
  out->velocity_setpoint = VelocitySetpoint{};
  if (out->has_estimate) {
    VelocitySetpoint vsp;
    ctrl_ok = static_cast<bool>(controller_.VelocityFor(x, ref, &vsp));
    if (ctrl_ok) {
      vsp.a_ff_W_mps2.z() += lift_ff_mps2;
      out->velocity_setpoint = vsp;
      ctrl_ok = static_cast<bool>(controller_.inner().Update(x, vsp, &ctrl));
    }
    if (!ctrl_ok) ++counters_.control_rejections;
  }
  out->saturation = ctrl.saturation;

  // 5. Supervisor.
  SupervisorInput in;
  in.now_ns = now_ns;
  in.has_estimate = has_pose;
  in.last_estimate_ns = std::min(out->estimate.last_pose_capture_ns, now_ns);
  in.has_setpoint = mission_active_ && ref_ok;
  in.last_setpoint_ns = now_ns;
  in.arm = mission_active_;
  in.fly = mission_active_;
  in.land = land_requested_;
  in.emergency_stop = estop_;
  in.reset = reset_requested_;
  if (!SupervisorUpdate(params_.supervisor, in, &memory_, &out->supervisor)) {
    // Only a time-ordering problem can get here; fail safe.
    out->supervisor.actuation = Actuation::kOff;
  }
  land_requested_ = false;
  reset_requested_ = false;

  // 6. Actuation gate.
  Eigen::Vector4d u = Eigen::Vector4d::Zero();
  Actuation act = out->supervisor.actuation;
  if (act == Actuation::kFly && !ctrl_ok) act = Actuation::kHoldLevel;
  if (act == Actuation::kFly) {
    u = ctrl.u_N;
  } else if (act == Actuation::kHoldLevel) {
    // Level, at rest, with the lift estimate: the thrust that floats.
    (void)HoldLevel(controller_.inner(), out->has_estimate ? YawOf(x.q_WB) : 0.0, lift_ff_mps2, &u);
  }
  (void)estimator_.SetThrustCommand(u, act != Actuation::kOff);

  last_has_estimate_ = out->has_estimate;
  last_here_W_m_ = out->has_estimate ? x.p_W_m : out->reference.p_W_m;
  last_reference_yaw_rad_ = out->reference.yaw_rad;

  out->thrust_N = u;
  out->armed = act != Actuation::kOff;
  out->mission_active = mission_active_;
  out->counters = counters_;
  out->counters.estimator = estimator_.counters();
  return Status::Ok();
}

}  // namespace sblimp::core
