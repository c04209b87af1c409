#pragma once
/// @file
/// The one seam between the simulation's types and the DDS topic types of
/// sblimp-sim: samples out (MocapPose, Imu, GroundTruth, ContactEvent),
/// rotor commands in. Conversions out fill every field except
/// header.seq, which the writer stamps. The conversion in validates.

#include <Eigen/Core>

#include "sblimp.h"
#include "sblimp/core/params.h"
#include "sblimp/core/status.h"
#include "sblimp/physics/sensors.h"
#include "sblimp/physics/simulation.h"

namespace sblimp::sim {

/// header.stamp_ns = deliver time (capture + latency), capture_ns = capture.
void ToMocapPose(std::uint16_t vehicle_id, const physics::MocapSample& in, sblimp_MocapPose* out);
/// header.stamp_ns = the sample time.
void ToImu(std::uint16_t vehicle_id, const physics::ImuSample& in, sblimp_Imu* out);
/// The truth at t_ns, with the true buoyancy and the wind.
void ToGroundTruth(std::uint16_t vehicle_id, std::int64_t t_ns,
                   const physics::VehicleTickOutputs& in, const core::VehicleParams& true_params,
                   sblimp_GroundTruth* out);
/// Bodies as the IDL names them: a blimp is its vehicle id, an obstacle its
/// index in the world (floors and ceilings first, then boxes, cylinders,
/// windows: the world file's order within each kind). t_ns is the end of
/// the step it began in. The sample is vehicle_id's report, so vehicle_id
/// is body_a (the IDL's rule): for the second blimp of a blimp-blimp
/// contact the bodies and parts swap and the normal turns around.
void ToContactEvent(std::uint16_t vehicle_id, std::uint64_t contact_id, std::int64_t t_ns,
                    const physics::ContactEvent& in, sblimp_ContactEvent* out);

/// A rotor command, checked: thrusts finite ("thrust_N") and within the
/// true rotors' [u_min_N, u_max_N] plus 1e-9 N ("thrust_N": out of range).
core::Status FromRotorCommand(const sblimp_RotorCommand& in, double u_min_N, double u_max_N,
                              Eigen::Vector4d* thrust_N);

}  // namespace sblimp::sim
