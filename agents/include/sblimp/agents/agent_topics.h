#pragma once
/// @file
/// The agent's one seam between topic types and core types. In: MocapPose
/// and Imu to the estimator's measurements, refusing samples for another
/// vehicle and non-finite fields (the reason names the field, and
/// RejectionCounters says which counter it feeds). Out: one tick's
/// FlightComputerOutput to RotorCommand, VelocitySetpoint,
/// FullStateSetpoint, StateEstimate and VehicleStatus. Conversions out
/// leave header.seq to the writer.

#include "sblimp.h"
#include "sblimp/core/estimator.h"
#include "sblimp/core/flight_computer.h"
#include "sblimp/core/status.h"

namespace sblimp::agents {

/// Which RejectionCounters field a seam rejection counts in.
enum class Rejection {
  kNonFinite,
  kUnknownVehicle,
  kTrackingInvalid,
  kOutOfRange,
  kForeignWriter,  ///< a tick from a writer that is not this agent's world
  kOutOfWindow,    ///< stamped outside the agent's clock +- its window
  kOutOfOrder,     ///< older than its writer's last
  kDuplicate,      ///< its writer's last again
};

core::Status FromMocapPose(const sblimp_MocapPose& in, std::uint16_t vehicle_id,
                           core::PoseMeasurement* out, Rejection* why);
core::Status FromImu(const sblimp_Imu& in, std::uint16_t vehicle_id, core::ImuMeasurement* out,
                     Rejection* why);

/// Adds one rejection to the counters.
void Count(Rejection why, sblimp_RejectionCounters* counters);
/// counter += n, saturating at UINT32_MAX instead of wrapping.
void AddSaturating(std::uint32_t* counter, std::uint64_t n);

void ToRotorCommand(std::uint16_t vehicle_id, std::uint64_t tick, std::int64_t t_ns,
                    const core::FlightComputerOutput& in, sblimp_RotorCommand* out);
void ToVelocitySetpoint(std::uint16_t vehicle_id, std::int64_t t_ns,
                        const core::FlightComputerOutput& in, sblimp_VelocitySetpoint* out);
/// The reference after the geofence; attitude level at the reference yaw
/// (the blimp does not control roll and pitch).
void ToFullStateSetpoint(std::uint16_t vehicle_id, std::int64_t t_ns,
                         const core::FlightComputerOutput& in, sblimp_FullStateSetpoint* out);
/// Covariance layout as the IDL: p, v, attitude, gyro bias, buoyancy (the
/// last is 0: the lift observer keeps no variance).
void ToStateEstimate(std::uint16_t vehicle_id, std::uint64_t tick, std::int64_t t_ns,
                     const core::FlightComputerOutput& in, sblimp_StateEstimate* out);
/// Everything but the rejection counters, which the caller keeps.
void ToVehicleStatus(std::uint16_t vehicle_id, std::uint64_t tick, std::int64_t t_ns,
                     bool ready, std::uint32_t mission_id, const core::FlightComputerOutput& in,
                     sblimp_VehicleStatus* out);

}  // namespace sblimp::agents
