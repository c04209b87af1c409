#include "sblimp/bridge/bridge_topics.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>

#include "sblimp/crtp/quantize.h"
#include "sblimp/dds/vectors.h"

namespace sblimp::bridge {
namespace {

constexpr double kRadToDeg = 180.0 / 3.14159265358979323846;
constexpr double kStandardGravity_mps2 = 9.80665;

using dds::AllFinite;
sblimp_Vec3 V(const std::array<float, 3>& a) { return sblimp_Vec3{a[0], a[1], a[2]}; }
double Norm(const sblimp_Vec3& v) { return std::sqrt(v.x * v.x + v.y * v.y + v.z * v.z); }

}  // namespace

std::optional<crtp::Message> ToVelocityWorld(const sblimp_VelocitySetpoint& in) {
  if (!AllFinite(in.v_WB_W) || !std::isfinite(in.yaw_rate_radps)) return std::nullopt;
  if (Norm(in.v_WB_W) > kMaxSetpointSpeed_mps || std::abs(in.yaw_rate_radps) > kMaxSetpointRate_radps)
    return std::nullopt;
  crtp::VelocityWorld m;
  m.vx_m_s = static_cast<float>(in.v_WB_W.x);
  m.vy_m_s = static_cast<float>(in.v_WB_W.y);
  m.vz_m_s = static_cast<float>(in.v_WB_W.z);
  m.yawrate_dps = static_cast<float>(in.yaw_rate_radps * kRadToDeg);
  return crtp::Message{m};
}

std::optional<crtp::Message> ToFullState(const sblimp_FullStateSetpoint& in) {
  if (!AllFinite(in.p_WB) || !AllFinite(in.v_WB_W) || !AllFinite(in.a_WB_W) ||
      !AllFinite(in.q_WB) || !AllFinite(in.w_WB_B))
    return std::nullopt;
  if (Norm(in.v_WB_W) > kMaxSetpointSpeed_mps || Norm(in.a_WB_W) > kMaxSetpointAccel_mps2 ||
      Norm(in.w_WB_B) > kMaxSetpointRate_radps)
    return std::nullopt;
  crtp::FullStateSi si;
  si.p_m = {in.p_WB.x, in.p_WB.y, in.p_WB.z};
  si.v_m_s = {in.v_WB_W.x, in.v_WB_W.y, in.v_WB_W.z};
  si.a_m_s2 = {in.a_WB_W.x, in.a_WB_W.y, in.a_WB_W.z};
  si.q_xyzw = {in.q_WB.x, in.q_WB.y, in.q_WB.z, in.q_WB.w};
  si.omega_rad_s = {in.w_WB_B.x, in.w_WB_B.y, in.w_WB_B.z};
  auto quantized = crtp::MakeFullState(si);
  if (!quantized) return std::nullopt;
  return crtp::Message{quantized.value()};
}

std::optional<crtp::Message> ToExtPose(const sblimp_MocapPose& in) {
  if (!in.tracking_valid || !AllFinite(in.p_WB) || !AllFinite(in.q_WB)) return std::nullopt;
  crtp::ExtPose m;
  m.x_m = static_cast<float>(in.p_WB.x);
  m.y_m = static_cast<float>(in.p_WB.y);
  m.z_m = static_cast<float>(in.p_WB.z);
  m.qx = static_cast<float>(in.q_WB.x);
  m.qy = static_cast<float>(in.q_WB.y);
  m.qz = static_cast<float>(in.q_WB.z);
  m.qw = static_cast<float>(in.q_WB.w);
  return crtp::Message{m};
}

std::optional<crtp::Message> ToPackedPose(const sblimp_MocapPose& in, std::uint8_t item_id) {
  if (!in.tracking_valid || !AllFinite(in.p_WB) || !AllFinite(in.q_WB)) return std::nullopt;
  auto item = crtp::MakePackedPoseItem(item_id, in.p_WB.x, in.p_WB.y, in.p_WB.z, in.q_WB.x,
                                       in.q_WB.y, in.q_WB.z, in.q_WB.w);
  if (!item) return std::nullopt;
  crtp::PackedExtPose m;
  m.items.push_back(item.value());
  return crtp::Message{m};
}

void ToImu(std::uint16_t vehicle_id, std::int64_t stamp_ns, const connection::ImuSample& in,
           sblimp_Imu* out) {
  out->header.stamp_ns = stamp_ns;
  out->vehicle_id = vehicle_id;
  const double deg = 1.0 / kRadToDeg;
  out->gyro_B = sblimp_Vec3{in.gyro_dps[0] * deg, in.gyro_dps[1] * deg, in.gyro_dps[2] * deg};
  out->accel_B = sblimp_Vec3{in.accel_g[0] * kStandardGravity_mps2,
                             in.accel_g[1] * kStandardGravity_mps2,
                             in.accel_g[2] * kStandardGravity_mps2};
}

void ToOnboardEstimate(std::uint16_t vehicle_id, std::int64_t stamp_ns,
                       const connection::EstimateSample& in, const float gyro_dps[3],
                       sblimp_OnboardEstimate* out) {
  out->header.stamp_ns = stamp_ns;
  out->vehicle_id = vehicle_id;
  out->firmware_time_ms = static_cast<std::uint32_t>(in.firmware_ms);
  out->p_WB = V(in.p_m);
  out->v_WB_W = V(in.v_mps);
  out->q_WB = sblimp_Quat{in.q_xyzw[3], in.q_xyzw[0], in.q_xyzw[1], in.q_xyzw[2]};
  const double deg = 1.0 / kRadToDeg;
  out->w_WB_B = sblimp_Vec3{gyro_dps[0] * deg, gyro_dps[1] * deg, gyro_dps[2] * deg};
}

double StateOfCharge(double vbat_V) {
  // Volts at 0 %, 10 %, ..., 100 % (crazyflie-firmware pm_stm32f4.c,
  // bat671723HS25C).
  static constexpr std::array<double, 11> kVolts{3.00, 3.78, 3.83, 3.87, 3.89, 3.92,
                                                 3.96, 4.02, 4.08, 4.15, 4.20};
  if (!(vbat_V > kVolts.front())) return 0;
  if (vbat_V >= kVolts.back()) return 1;
  const auto hi = std::upper_bound(kVolts.begin(), kVolts.end(), vbat_V);
  const auto i = static_cast<std::size_t>(hi - kVolts.begin());
  const double f = (vbat_V - kVolts[i - 1]) / (kVolts[i] - kVolts[i - 1]);
  return (static_cast<double>(i - 1) + f) / 10.0;
}

void ToBattery(std::uint16_t vehicle_id, std::int64_t stamp_ns,
               const connection::BatterySample& in, sblimp_Battery* out) {
  out->header.stamp_ns = stamp_ns;
  out->vehicle_id = vehicle_id;
  out->voltage_V = in.vbat_V;
  out->state_of_charge = StateOfCharge(in.vbat_V);
  out->charging = false;  // not in the logged variables
}

void ToLinkStatus(std::uint16_t vehicle_id, std::int64_t stamp_ns,
                  const connection::Status& in, sblimp_LinkStatus* out) {
  out->header.stamp_ns = stamp_ns;
  out->vehicle_id = vehicle_id;
  out->link_up = in.state == connection::State::kConnected;
  // -1 passes through: not measurable (a UDP peer that does not echo, or
  // the first second), never a made-up 1.
  out->ack_rate = !out->link_up ? 0.0 : in.link.ack_rate;
  out->radio_acks = in.link.ack_source == connection::AckSource::kRadioAcks;
  out->retries = static_cast<std::uint32_t>(std::min<std::uint64_t>(in.link.retries, UINT32_MAX));
  out->tx_packets_per_s = in.link.tx_packets_per_s;
  out->rx_packets_per_s = in.link.rx_packets_per_s;
  out->decode_errors =
      static_cast<std::uint32_t>(std::min<std::uint64_t>(in.counters.decode_errors, UINT32_MAX));
  out->latency_s = in.link.rtt_s >= 0 ? in.link.rtt_s : in.link.echo_rtt_s >= 0 ? in.link.echo_rtt_s : 0.0;
  const std::size_t n = std::min(in.uri.size(), sizeof out->uri - 1);
  std::memcpy(out->uri, in.uri.data(), n);
  out->uri[n] = '\0';
}

void ClockOffset::Observe(std::int64_t stamp_ns, std::int64_t local_ns) {
  const std::int64_t o = stamp_ns - local_ns;
  if (!known_ || o > offset_ns_) {
    offset_ns_ = o;  // a less-delayed pose: the better estimate
  } else {
    offset_ns_ += (o - offset_ns_) / 256;  // follow a drifting clock slowly
  }
  known_ = true;
}

}  // namespace sblimp::bridge
