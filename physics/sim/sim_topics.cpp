#include "sim_topics.h"

#include "sblimp/dds/vectors.h"

namespace sblimp::sim {
namespace {

sblimp_BodyRef Body(const physics::BodyRef& b) {
  sblimp_BodyRef out{};
  out.kind = b.kind == physics::BodyRef::Kind::kBlimp ? sblimp_BODY_KIND_VEHICLE
                                                     : sblimp_BODY_KIND_OBSTACLE;
  out.id = b.id;
  return out;
}

sblimp_VehiclePart Part(physics::VehiclePart p) {
  switch (p) {
    case physics::VehiclePart::kBalloon: return sblimp_VEHICLE_PART_BALLOON;
    case physics::VehiclePart::kGondola: return sblimp_VEHICLE_PART_GONDOLA;
    case physics::VehiclePart::kNone: break;
  }
  return sblimp_VEHICLE_PART_NONE;
}

}  // namespace

void ToMocapPose(std::uint16_t vehicle_id, const physics::MocapSample& in, sblimp_MocapPose* out) {
  out->header.stamp_ns = in.deliver_ns;
  out->vehicle_id = vehicle_id;
  out->capture_ns = in.capture_ns;
  out->frame_number = static_cast<std::uint32_t>(in.seq);
  out->p_WB = dds::ToVec3(in.p_W_m);
  out->q_WB = dds::ToQuat(in.q_WB);
  out->tracking_valid = in.tracking_valid;
  out->marker_error_m = 0;
}

void ToImu(std::uint16_t vehicle_id, const physics::ImuSample& in, sblimp_Imu* out) {
  out->header.stamp_ns = in.stamp_ns;
  out->vehicle_id = vehicle_id;
  out->gyro_B = dds::ToVec3(in.gyro_B_radps);
  out->accel_B = dds::ToVec3(in.accel_B_mps2);
}

void ToGroundTruth(std::uint16_t vehicle_id, std::int64_t t_ns,
                   const physics::VehicleTickOutputs& in, const core::VehicleParams& true_params,
                   sblimp_GroundTruth* out) {
  out->header.stamp_ns = t_ns;
  out->vehicle_id = vehicle_id;
  out->p_WB = dds::ToVec3(in.truth.p_W_m);
  out->q_WB = dds::ToQuat(in.truth.q_WB);
  out->v_WB_W = dds::ToVec3(in.truth.v_W_mps);
  out->w_WB_B = dds::ToVec3(in.truth.w_B_radps);
  out->a_WB_W = dds::ToVec3(in.accel_W_mps2);
  for (int i = 0; i < 4; ++i) out->thrust_N[i] = in.truth.thrust_N(i);
  out->buoyancy_N = true_params.buoyancy.f_b_N;
  out->wind_W = dds::ToVec3(in.wind_W_mps);
}

void ToContactEvent(std::uint16_t vehicle_id, std::uint64_t contact_id, std::int64_t t_ns,
                    const physics::ContactEvent& in, sblimp_ContactEvent* out) {
  out->header.stamp_ns = t_ns;
  out->vehicle_id = vehicle_id;
  out->contact_id = contact_id;
  const bool reported_by_b = in.b.kind == physics::BodyRef::Kind::kBlimp &&
                             in.b.id == vehicle_id &&
                             !(in.a.kind == physics::BodyRef::Kind::kBlimp && in.a.id == vehicle_id);
  out->body_a = Body(reported_by_b ? in.b : in.a);
  out->body_b = Body(reported_by_b ? in.a : in.b);
  out->point_W = dds::ToVec3(in.point_W_m);
  // From body_b to body_a: swapping the bodies turns it around.
  out->normal_W = dds::ToVec3(reported_by_b ? Eigen::Vector3d(-in.normal_W) : in.normal_W);
  out->normal_speed_mps = in.closing_speed_mps;
  out->impulse_Ns = in.impulse_Ns;
  out->part_a = Part(reported_by_b ? in.part_b : in.part_a);
  out->part_b = Part(reported_by_b ? in.part_a : in.part_b);
}

core::Status FromRotorCommand(const sblimp_RotorCommand& in, double u_min_N, double u_max_N,
                              Eigen::Vector4d* thrust_N) {
  Eigen::Vector4d u;
  for (int i = 0; i < 4; ++i) u(i) = in.thrust_N[i];
  if (!u.allFinite()) return core::Status::Reject("thrust_N", "must be finite");
  constexpr double kSlack_N = 1e-9;
  if (u.minCoeff() < u_min_N - kSlack_N || u.maxCoeff() > u_max_N + kSlack_N)
    return core::Status::Reject("thrust_N", "out of the rotor range [u_min, u_max]");
  *thrust_N = u;
  return core::Status::Ok();
}

}  // namespace sblimp::sim
