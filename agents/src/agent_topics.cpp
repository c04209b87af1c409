#include "sblimp/agents/agent_topics.h"

#include <cmath>
#include <cstdio>

#include "sblimp/dds/vectors.h"

namespace sblimp::agents {
namespace {

core::Status Reject(Rejection kind, const char* field, const char* reason, Rejection* why) {
  *why = kind;
  return core::Status::Reject(field, reason);
}

sblimp_SupervisorState ToIdl(core::SupervisorState s) {
  switch (s) {
    case core::SupervisorState::kIdle: return sblimp_SUPERVISOR_STATE_IDLE;
    case core::SupervisorState::kArmed: return sblimp_SUPERVISOR_STATE_ARMED;
    case core::SupervisorState::kFlying: return sblimp_SUPERVISOR_STATE_FLYING;
    case core::SupervisorState::kHold: return sblimp_SUPERVISOR_STATE_HOLD;
    case core::SupervisorState::kMotorsOffLatched: return sblimp_SUPERVISOR_STATE_MOTORS_OFF_LATCHED;
    case core::SupervisorState::kEmergencyStop: return sblimp_SUPERVISOR_STATE_EMERGENCY_STOP;
  }
  return sblimp_SUPERVISOR_STATE_IDLE;
}

sblimp_EstimatorStatus ToIdl(core::EstimatorStatus s) {
  switch (s) {
    case core::EstimatorStatus::kUninitialised: return sblimp_ESTIMATOR_STATUS_UNINITIALISED;
    case core::EstimatorStatus::kConverging: return sblimp_ESTIMATOR_STATUS_CONVERGING;
    case core::EstimatorStatus::kOk: return sblimp_ESTIMATOR_STATUS_OK;
    case core::EstimatorStatus::kDeadReckoning: return sblimp_ESTIMATOR_STATUS_DEAD_RECKONING;
  }
  return sblimp_ESTIMATOR_STATUS_UNINITIALISED;
}

}  // namespace

core::Status FromMocapPose(const sblimp_MocapPose& in, std::uint16_t vehicle_id,
                           core::PoseMeasurement* out, Rejection* why) {
  if (in.vehicle_id != vehicle_id)
    return Reject(Rejection::kUnknownVehicle, "vehicle_id", "not this vehicle", why);
  if (!in.tracking_valid)
    return Reject(Rejection::kTrackingInvalid, "tracking_valid", "body not tracked", why);
  if (!dds::AllFinite(in.p_WB)) return Reject(Rejection::kNonFinite, "p_WB", "must be finite", why);
  if (!dds::AllFinite(in.q_WB)) return Reject(Rejection::kNonFinite, "q_WB", "must be finite", why);
  const Eigen::Quaterniond q = dds::ToEigen(in.q_WB);
  if (std::abs(q.norm() - 1.0) > 1e-3)
    return Reject(Rejection::kOutOfRange, "q_WB", "must be a unit quaternion", why);
  out->capture_ns = in.capture_ns;
  out->p_W_m = dds::ToEigen(in.p_WB);
  out->q_WB = q.normalized();
  out->tracking_valid = true;
  return core::Status::Ok();
}

core::Status FromImu(const sblimp_Imu& in, std::uint16_t vehicle_id, core::ImuMeasurement* out,
                     Rejection* why) {
  if (in.vehicle_id != vehicle_id)
    return Reject(Rejection::kUnknownVehicle, "vehicle_id", "not this vehicle", why);
  if (!dds::AllFinite(in.gyro_B))
    return Reject(Rejection::kNonFinite, "gyro_B", "must be finite", why);
  if (!dds::AllFinite(in.accel_B))
    return Reject(Rejection::kNonFinite, "accel_B", "must be finite", why);
  out->stamp_ns = in.header.stamp_ns;
  out->gyro_B_radps = dds::ToEigen(in.gyro_B);
  out->accel_B_mps2 = dds::ToEigen(in.accel_B);
  return core::Status::Ok();
}

void AddSaturating(std::uint32_t* counter, std::uint64_t n) {
  const std::uint64_t sum = static_cast<std::uint64_t>(*counter) + n;
  *counter = sum < n || sum > UINT32_MAX ? UINT32_MAX : static_cast<std::uint32_t>(sum);
}

void Count(Rejection why, sblimp_RejectionCounters* c) {
  switch (why) {
    case Rejection::kNonFinite: return AddSaturating(&c->non_finite_input, 1);
    case Rejection::kUnknownVehicle: return AddSaturating(&c->unknown_vehicle, 1);
    case Rejection::kTrackingInvalid: return AddSaturating(&c->tracking_invalid, 1);
    case Rejection::kOutOfRange: return AddSaturating(&c->out_of_range, 1);
    case Rejection::kForeignWriter: return AddSaturating(&c->foreign_writer, 1);
    case Rejection::kOutOfWindow: return AddSaturating(&c->out_of_window, 1);
    case Rejection::kOutOfOrder: return AddSaturating(&c->out_of_order, 1);
    case Rejection::kDuplicate: return AddSaturating(&c->duplicate, 1);
  }
}

void ToRotorCommand(std::uint16_t vehicle_id, std::uint64_t tick, std::int64_t t_ns,
                    const core::FlightComputerOutput& in, sblimp_RotorCommand* out) {
  out->header.stamp_ns = t_ns;
  out->vehicle_id = vehicle_id;
  out->tick = tick;
  for (int i = 0; i < 4; ++i) out->thrust_N[i] = in.thrust_N(i);
  out->armed = in.armed;
}

void ToVelocitySetpoint(std::uint16_t vehicle_id, std::int64_t t_ns,
                        const core::FlightComputerOutput& in, sblimp_VelocitySetpoint* out) {
  out->header.stamp_ns = t_ns;
  out->vehicle_id = vehicle_id;
  out->v_WB_W = dds::ToVec3(in.velocity_setpoint.v_W_mps);
  out->yaw_rad = in.velocity_setpoint.yaw_rad;
  out->yaw_rate_radps = in.velocity_setpoint.yaw_rate_radps;
}

void ToFullStateSetpoint(std::uint16_t vehicle_id, std::int64_t t_ns,
                         const core::FlightComputerOutput& in, sblimp_FullStateSetpoint* out) {
  out->header.stamp_ns = t_ns;
  out->vehicle_id = vehicle_id;
  out->p_WB = dds::ToVec3(in.reference.p_W_m);
  out->v_WB_W = dds::ToVec3(in.reference.v_W_mps);
  out->a_WB_W = dds::ToVec3(in.reference.a_W_mps2);
  out->q_WB = dds::ToQuat(
      Eigen::Quaterniond(Eigen::AngleAxisd(in.reference.yaw_rad, Eigen::Vector3d::UnitZ())));
  out->w_WB_B = sblimp_Vec3{0, 0, in.reference.yaw_rate_radps};
}

void ToStateEstimate(std::uint16_t vehicle_id, std::uint64_t tick, std::int64_t t_ns,
                     const core::FlightComputerOutput& in, sblimp_StateEstimate* out) {
  const core::EstimatorOutput& e = in.estimate;
  out->header.stamp_ns = t_ns;
  out->vehicle_id = vehicle_id;
  out->tick = tick;
  out->p_WB = dds::ToVec3(e.state.p_W_m);
  out->v_WB_W = dds::ToVec3(e.state.v_W_mps);
  out->q_WB = dds::ToQuat(e.state.q_WB);
  out->w_WB_B = dds::ToVec3(e.state.w_B_radps);
  out->gyro_bias_B = dds::ToVec3(e.gyro_bias_B_radps);
  out->buoyancy_N = e.buoyancy_N;
  for (int i = 0; i < 12; ++i) out->covariance_diag[i] = e.covariance_diag(i);
  out->covariance_diag[12] = 0;
  out->status = in.has_estimate ? ToIdl(e.status) : sblimp_ESTIMATOR_STATUS_UNINITIALISED;
}

void ToVehicleStatus(std::uint16_t vehicle_id, std::uint64_t tick, std::int64_t t_ns, bool ready,
                     std::uint32_t mission_id, const core::FlightComputerOutput& in,
                     sblimp_VehicleStatus* out) {
  out->header.stamp_ns = t_ns;
  out->vehicle_id = vehicle_id;
  out->state = ToIdl(in.supervisor.state);
  out->ready = ready;
  out->last_tick = tick;
  out->mission_id = mission_id;
  for (int i = 0; i < 4; ++i)
    out->saturation.rotor[i] =
        ((in.saturation.below_min_mask | in.saturation.above_max_mask) >> i) & 1u;
  out->saturation.yaw_reduced = in.saturation.yaw_scale < 1;
  out->saturation.horizontal_force_reduced = in.saturation.horizontal_scale < 1;
  out->saturation.vertical_force_reduced = in.saturation.vertical_scale < 1;
  std::snprintf(out->reason, sizeof out->reason, "%s", core::ToString(in.supervisor.last_reason));
}

}  // namespace sblimp::agents
