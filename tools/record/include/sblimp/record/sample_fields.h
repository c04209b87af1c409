#pragma once
/// @file
/// One description of every topic type's fields, walked by visitors: the
/// recorder derives its SQLite columns and binds its rows from it, and
/// sblimp-cmd echo prints JSON from it, so a member appended to the IDL is
/// added here once.
///
/// VisitBody(sample, v) walks every member except `header` and
/// `vehicle_id` (which every consumer handles itself), in IDL order. A
/// visitor provides:
///   value(const char* name, T x)   T: double, std::int64_t, std::uint64_t,
///                                  std::uint32_t, std::uint16_t, bool, or
///                                  const char* (a bounded string)
///   begin_struct(name) / end_struct()        a nested struct
///   begin_array(name) / end_array()          a fixed-size array
///   begin_sequence(name) / end_sequence()    a bounded sequence
/// Inside arrays and sequences, elements are visited with name == nullptr.
/// Enums are visited as std::int64_t.

#include <cstdint>
#include <type_traits>

#include "sblimp/dds/topics.h"

namespace sblimp::record {

/// True for the topic types keyed by vehicle_id (all but EmergencyStop and
/// SimStatus).
template <typename T, typename = void>
struct HasVehicleId : std::false_type {};
template <typename T>
struct HasVehicleId<T, std::void_t<decltype(std::declval<T>().vehicle_id)>> : std::true_type {};

namespace detail {

template <typename V>
void Vec3(V& v, const char* name, const sblimp_Vec3& x) {
  v.begin_struct(name);
  v.value("x", x.x);
  v.value("y", x.y);
  v.value("z", x.z);
  v.end_struct();
}
template <typename V>
void Quat(V& v, const char* name, const sblimp_Quat& q) {
  v.begin_struct(name);
  v.value("w", q.w);
  v.value("x", q.x);
  v.value("y", q.y);
  v.value("z", q.z);
  v.end_struct();
}
template <typename V, typename E>
void Enum(V& v, const char* name, E e) {
  v.value(name, static_cast<std::int64_t>(e));
}
template <typename V, typename X, std::size_t N>
void Array(V& v, const char* name, const X (&a)[N]) {
  v.begin_array(name);
  for (std::size_t i = 0; i < N; ++i) v.value(nullptr, a[i]);
  v.end_array();
}
template <typename V>
void BodyRef(V& v, const char* name, const sblimp_BodyRef& b) {
  v.begin_struct(name);
  Enum(v, "kind", b.kind);
  v.value("id", b.id);
  v.end_struct();
}

}  // namespace detail

template <typename V>
void VisitBody(const sblimp_Tick& s, V& v) {
  v.value("tick_index", s.tick_index);
  v.value("t_ns", s.t_ns);
  v.value("dt_ns", s.dt_ns);
  v.begin_sequence("samples");
  for (std::uint32_t i = 0; i < s.samples._length && s.samples._buffer != nullptr; ++i) {
    v.begin_struct(nullptr);
    detail::Enum(v, "kind", s.samples._buffer[i].kind);
    v.value("seq", s.samples._buffer[i].seq);
    v.end_struct();
  }
  v.end_sequence();
}

template <typename V>
void VisitBody(const sblimp_MocapPose& s, V& v) {
  v.value("capture_ns", s.capture_ns);
  v.value("frame_number", s.frame_number);
  detail::Vec3(v, "p_WB", s.p_WB);
  detail::Quat(v, "q_WB", s.q_WB);
  v.value("tracking_valid", s.tracking_valid);
  v.value("marker_error_m", s.marker_error_m);
}

template <typename V>
void VisitBody(const sblimp_Imu& s, V& v) {
  detail::Vec3(v, "gyro_B", s.gyro_B);
  detail::Vec3(v, "accel_B", s.accel_B);
}

template <typename V>
void VisitBody(const sblimp_Battery& s, V& v) {
  v.value("voltage_V", s.voltage_V);
  v.value("state_of_charge", s.state_of_charge);
  v.value("charging", s.charging);
}

template <typename V>
void VisitBody(const sblimp_RotorCommand& s, V& v) {
  v.value("tick", s.tick);
  detail::Array(v, "thrust_N", s.thrust_N);
  v.value("armed", s.armed);
}

template <typename V>
void VisitBody(const sblimp_VelocitySetpoint& s, V& v) {
  detail::Vec3(v, "v_WB_W", s.v_WB_W);
  v.value("yaw_rad", s.yaw_rad);
  v.value("yaw_rate_radps", s.yaw_rate_radps);
}

template <typename V>
void VisitBody(const sblimp_FullStateSetpoint& s, V& v) {
  detail::Vec3(v, "p_WB", s.p_WB);
  detail::Vec3(v, "v_WB_W", s.v_WB_W);
  detail::Vec3(v, "a_WB_W", s.a_WB_W);
  detail::Quat(v, "q_WB", s.q_WB);
  detail::Vec3(v, "w_WB_B", s.w_WB_B);
}

template <typename V>
void VisitBody(const sblimp_Mission& s, V& v) {
  v.value("mission_id", s.mission_id);
  detail::Enum(v, "kind", s.kind);
  detail::Vec3(v, "centre_W", s.centre_W);
  detail::Vec3(v, "normal_W", s.normal_W);
  v.value("radius_m", s.radius_m);
  v.value("speed_start_mps", s.speed_start_mps);
  v.value("speed_end_mps", s.speed_end_mps);
  v.value("height_start_m", s.height_start_m);
  v.value("height_end_m", s.height_end_m);
  v.value("duration_s", s.duration_s);
  v.value("yaw_rad", s.yaw_rad);
  v.begin_sequence("waypoints");
  for (std::uint32_t i = 0; i < s.waypoints._length && s.waypoints._buffer != nullptr; ++i) {
    const sblimp_Waypoint& w = s.waypoints._buffer[i];
    v.begin_struct(nullptr);
    detail::Vec3(v, "p_W", w.p_W);
    v.value("yaw_rad", w.yaw_rad);
    v.value("hold_s", w.hold_s);
    v.end_struct();
  }
  v.end_sequence();
}

template <typename V>
void VisitBody(const sblimp_EmergencyStop& s, V& v) {
  v.value("engaged", s.engaged);
  v.value("issuer", static_cast<const char*>(s.issuer));
  v.value("reason", static_cast<const char*>(s.reason));
}

template <typename V>
void VisitBody(const sblimp_CommandAck& s, V& v) {
  detail::Enum(v, "kind", s.kind);
  v.value("command_id", s.command_id);
  v.value("command_stamp_ns", s.command_stamp_ns);
  v.value("applied", s.applied);
  v.value("field", static_cast<const char*>(s.field));
  v.value("reason", static_cast<const char*>(s.reason));
}

template <typename V>
void VisitBody(const sblimp_StateEstimate& s, V& v) {
  v.value("tick", s.tick);
  detail::Vec3(v, "p_WB", s.p_WB);
  detail::Vec3(v, "v_WB_W", s.v_WB_W);
  detail::Quat(v, "q_WB", s.q_WB);
  detail::Vec3(v, "w_WB_B", s.w_WB_B);
  detail::Vec3(v, "gyro_bias_B", s.gyro_bias_B);
  v.value("buoyancy_N", s.buoyancy_N);
  detail::Array(v, "covariance_diag", s.covariance_diag);
  detail::Enum(v, "status", s.status);
}

template <typename V>
void VisitBody(const sblimp_OnboardEstimate& s, V& v) {
  v.value("firmware_time_ms", s.firmware_time_ms);
  detail::Vec3(v, "p_WB", s.p_WB);
  detail::Vec3(v, "v_WB_W", s.v_WB_W);
  detail::Quat(v, "q_WB", s.q_WB);
  detail::Vec3(v, "w_WB_B", s.w_WB_B);
}

template <typename V>
void VisitBody(const sblimp_VehicleStatus& s, V& v) {
  detail::Enum(v, "state", s.state);
  v.value("ready", s.ready);
  v.value("last_tick", s.last_tick);
  v.value("mission_id", s.mission_id);
  const sblimp_RejectionCounters& r = s.rejections;
  v.begin_struct("rejections");
  v.value("non_finite_input", r.non_finite_input);
  v.value("stale_input", r.stale_input);
  v.value("out_of_range", r.out_of_range);
  v.value("unknown_vehicle", r.unknown_vehicle);
  v.value("wrong_tick", r.wrong_tick);
  v.value("sequence_gap", r.sequence_gap);
  v.value("tracking_invalid", r.tracking_invalid);
  v.value("foreign_writer", r.foreign_writer);
  v.value("out_of_window", r.out_of_window);
  v.value("out_of_order", r.out_of_order);
  v.value("duplicate", r.duplicate);
  v.value("missions_rejected", r.missions_rejected);
  v.end_struct();
  v.begin_struct("saturation");
  detail::Array(v, "rotor", s.saturation.rotor);
  v.value("yaw_reduced", s.saturation.yaw_reduced);
  v.value("horizontal_force_reduced", s.saturation.horizontal_force_reduced);
  v.value("vertical_force_reduced", s.saturation.vertical_force_reduced);
  v.end_struct();
  v.value("reason", static_cast<const char*>(s.reason));
}

template <typename V>
void VisitBody(const sblimp_LinkStatus& s, V& v) {
  v.value("link_up", s.link_up);
  v.value("ack_rate", s.ack_rate);
  v.value("radio_acks", s.radio_acks);
  v.value("retries", s.retries);
  v.value("latency_s", s.latency_s);
  v.value("tx_packets_per_s", s.tx_packets_per_s);
  v.value("rx_packets_per_s", s.rx_packets_per_s);
  v.value("decode_errors", s.decode_errors);
  v.value("uri", static_cast<const char*>(s.uri));
}

template <typename V>
void VisitBody(const sblimp_GroundTruth& s, V& v) {
  detail::Vec3(v, "p_WB", s.p_WB);
  detail::Quat(v, "q_WB", s.q_WB);
  detail::Vec3(v, "v_WB_W", s.v_WB_W);
  detail::Vec3(v, "w_WB_B", s.w_WB_B);
  detail::Vec3(v, "a_WB_W", s.a_WB_W);
  detail::Array(v, "thrust_N", s.thrust_N);
  v.value("buoyancy_N", s.buoyancy_N);
  detail::Vec3(v, "wind_W", s.wind_W);
}

template <typename V>
void VisitBody(const sblimp_ContactEvent& s, V& v) {
  v.value("contact_id", s.contact_id);
  detail::BodyRef(v, "body_a", s.body_a);
  detail::BodyRef(v, "body_b", s.body_b);
  detail::Vec3(v, "point_W", s.point_W);
  detail::Vec3(v, "normal_W", s.normal_W);
  v.value("normal_speed_mps", s.normal_speed_mps);
  v.value("impulse_Ns", s.impulse_Ns);
  detail::Enum(v, "part_a", s.part_a);
  detail::Enum(v, "part_b", s.part_b);
}

template <typename V>
void VisitBody(const sblimp_SimStatus& s, V& v) {
  detail::Enum(v, "mode", s.mode);
  v.value("sim_time_ns", s.sim_time_ns);
  v.value("step_count", s.step_count);
  v.value("real_time_factor", s.real_time_factor);
  v.value("missed_steps", s.missed_steps);
  v.value("vehicle_count", s.vehicle_count);
  v.value("ready_count", s.ready_count);
  v.value("seed", s.seed);
  v.value("world", static_cast<const char*>(s.world));
}

/// Calls f.template operator()<T>() -- spelled f(Tag<T>{}) -- for every
/// topic type, in a fixed order.
template <typename T>
struct Tag {
  using type = T;
};
template <typename F>
void ForEachTopicType(F&& f) {
  f(Tag<sblimp_Tick>{});
  f(Tag<sblimp_MocapPose>{});
  f(Tag<sblimp_Imu>{});
  f(Tag<sblimp_GroundTruth>{});
  f(Tag<sblimp_ContactEvent>{});
  f(Tag<sblimp_RotorCommand>{});
  f(Tag<sblimp_VelocitySetpoint>{});
  f(Tag<sblimp_FullStateSetpoint>{});
  f(Tag<sblimp_StateEstimate>{});
  f(Tag<sblimp_OnboardEstimate>{});
  f(Tag<sblimp_LinkStatus>{});
  f(Tag<sblimp_Battery>{});
  f(Tag<sblimp_Mission>{});
  f(Tag<sblimp_VehicleStatus>{});
  f(Tag<sblimp_EmergencyStop>{});
  f(Tag<sblimp_SimStatus>{});
  f(Tag<sblimp_CommandAck>{});
}

/// The table of T in a recording: its topic name without "sblimp_"
/// ("GroundTruth").
template <typename T>
constexpr const char* TableName() {
  return dds::TopicTraits<T>::kName + 7;  // strlen("sblimp_")
}

}  // namespace sblimp::record
