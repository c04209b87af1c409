#include "sblimp/core/onboard.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace sblimp::core {

Status WatchdogParams::Validate() const {
  if (level_after_ns <= 0) return Status::Reject("level_after_ns", "must be > 0");
  if (stop_after_ns <= level_after_ns)
    return Status::Reject("stop_after_ns", "must be > level_after_ns");
  return Status::Ok();
}

const char* ToString(WatchdogStage stage) {
  switch (stage) {
    case WatchdogStage::kIdle: return "idle";
    case WatchdogStage::kCommanded: return "commanded";
    case WatchdogStage::kLevelHover: return "level_hover";
    case WatchdogStage::kLocked: return "locked";
  }
  return "unknown";
}

WatchdogStage StageForAge(std::int64_t age_ns, const WatchdogParams& params) {
  if (age_ns >= params.stop_after_ns) return WatchdogStage::kLocked;
  if (age_ns >= params.level_after_ns) return WatchdogStage::kLevelHover;
  return WatchdogStage::kCommanded;
}

double LevelHoverThrust_N(const VehicleParams& v) {
  const double weight_N = v.body.mass_kg * v.body.gravity_mps2 - v.buoyancy.f_b_N;
  const double each_N = weight_N / (4.0 * std::cos(v.geometry.eta_deg * kDegToRad));
  return std::clamp(each_N, v.rotors.u_min_N, v.rotors.u_max_N);
}

Status HoldLevel(const VelocityController& inner, double yaw_rad, double lift_ff_mps2,
                 Eigen::Vector4d* u_N) {
  RigidBodyState level;
  level.q_WB = Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ());
  VelocitySetpoint hold;
  hold.yaw_rad = yaw_rad;
  hold.a_ff_W_mps2.z() = lift_ff_mps2;
  ControlOutput h;
  const Status s = inner.Update(level, hold, &h);
  *u_N = s ? h.u_N : Eigen::Vector4d::Zero();
  return s;
}

CommandWatchdog::CommandWatchdog(const WatchdogParams& params, const VehicleParams& vehicle)
    : params_(params), hover_N_(0.0) {
  const Status s = params_.Validate();
  if (!s)
    throw std::invalid_argument(std::string("invalid watchdog parameters: ") + s.field() + ": " +
                                s.reason());
  const auto errors = Validate(vehicle);
  if (!errors.empty())
    throw std::invalid_argument("invalid vehicle parameters: " + Describe(errors));
  hover_N_ = LevelHoverThrust_N(vehicle);
}

void CommandWatchdog::Age(std::int64_t now_ns) {
  have_now_ = true;
  last_now_ns_ = now_ns;
  if (stage_ == WatchdogStage::kIdle || stage_ == WatchdogStage::kLocked) return;
  stage_ = StageForAge(now_ns - last_cmd_ns_, params_);
}

Status CommandWatchdog::OnCommand(std::int64_t now_ns, const Eigen::Vector4d& thrust_N) {
  if (have_now_ && now_ns < last_now_ns_) return Status::Reject("now_ns", "went backwards");
  SBLIMP_REQUIRE_FINITE(thrust_N, "thrust_N");
  Age(now_ns);  // a command after a long silence finds the vehicle locked
  if (stage_ == WatchdogStage::kLocked) {
    ++refused_;
    return Status::Ok();
  }
  last_cmd_N_ = thrust_N;
  last_cmd_ns_ = now_ns;
  stage_ = WatchdogStage::kCommanded;
  return Status::Ok();
}

Status CommandWatchdog::Update(std::int64_t now_ns, Eigen::Vector4d* rotor_N) {
  if (have_now_ && now_ns < last_now_ns_) return Status::Reject("now_ns", "went backwards");
  Age(now_ns);
  switch (stage_) {
    case WatchdogStage::kCommanded: *rotor_N = last_cmd_N_; break;
    case WatchdogStage::kLevelHover: *rotor_N = Eigen::Vector4d::Constant(hover_N_); break;
    case WatchdogStage::kIdle:
    case WatchdogStage::kLocked: *rotor_N = Eigen::Vector4d::Zero(); break;
  }
  return Status::Ok();
}

void CommandWatchdog::Reset() {
  stage_ = WatchdogStage::kIdle;
  last_cmd_N_.setZero();
  last_cmd_ns_ = 0;
  have_now_ = false;
}

}  // namespace sblimp::core
