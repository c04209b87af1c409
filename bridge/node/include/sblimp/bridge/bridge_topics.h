#pragma once
/// @file
/// The one seam between the DDS topic types and what crosses the radio, for
/// sblimp-bridge. Uplink: the agent's setpoints and the motion-capture pose
/// become CRTP messages, checked (a non-finite field is refused, never sent).
/// Downlink: the firmware's log records become Imu, OnboardEstimate and
/// Battery samples in SI units and our frames; the link's state becomes
/// LinkStatus. Conversions out fill every field but header.seq (the writer
/// stamps it); stamp_ns is passed in, in the swarm's clock (ClockOffset).

#include <cstdint>
#include <optional>
#include <string>

#include "sblimp.h"
#include "sblimp/connection/connection.h"
#include "sblimp/crtp/messages.h"

namespace sblimp::bridge {

/// The most a setpoint may ask of a blimp, whoever sent it: twice the
/// mission table's top speed (core::mission_limits), a turn in 0.6 s, and
/// 5 g. Beyond them the bridge refuses it rather than fly it.
inline constexpr double kMaxSetpointSpeed_mps = 10.0;
inline constexpr double kMaxSetpointRate_radps = 10.0;
inline constexpr double kMaxSetpointAccel_mps2 = 50.0;

/// velocity_world(vx, vy, vz, yaw rate in deg/s): what SBlimp firmware
/// takes. The desired yaw itself does not fit the packet; the on-board
/// controller integrates the rate. nullopt when a field is not finite or
/// beyond the limits above.
std::optional<crtp::Message> ToVelocityWorld(const sblimp_VelocitySetpoint& in);
/// full_state, quantized as cflib does (mm, mm/s, compressed quaternion,
/// mrad/s). nullopt when a field is not finite, beyond the limits above,
/// or does not fit int16 mm.
std::optional<crtp::Message> ToFullState(const sblimp_FullStateSetpoint& in);
/// extpose (x, y, z, qx, qy, qz, qw). nullopt when not tracked or not finite.
std::optional<crtp::Message> ToExtPose(const sblimp_MocapPose& in);
/// A packed pose of one vehicle (item id = the low byte of its radio
/// address), for firmware fed by packed broadcasts.
std::optional<crtp::Message> ToPackedPose(const sblimp_MocapPose& in, std::uint8_t item_id);

/// acc in g -> m/s^2 (standard gravity), gyro deg/s -> rad/s; the
/// Crazyflie's body frame is the blimp's B.
void ToImu(std::uint16_t vehicle_id, std::int64_t stamp_ns, const connection::ImuSample& in,
           sblimp_Imu* out);
/// The firmware's estimate; w_WB_B is the latest gyro reading (rad/s), zero
/// before the first.
void ToOnboardEstimate(std::uint16_t vehicle_id, std::int64_t stamp_ns,
                       const connection::EstimateSample& in, const float gyro_dps[3],
                       sblimp_OnboardEstimate* out);
/// State of charge from the one-cell LiPo curve the Crazyflie firmware uses
/// (pm_stm32f4.c), 0 below 3.0 V, 1 above 4.2 V.
double StateOfCharge(double vbat_V);
void ToBattery(std::uint16_t vehicle_id, std::int64_t stamp_ns,
               const connection::BatterySample& in, sblimp_Battery* out);
/// link_up: connected; ack_rate: the last second's (radio acks, or UDP
/// null-packet echoes; -1 when not measurable, 0 when lost); retries;
/// radio_acks: which; latency_s: the last request round trip, else the last
/// echo's (0 when unknown); packets per second each way; decode errors;
/// uri (truncated to the IDL bound).
void ToLinkStatus(std::uint16_t vehicle_id, std::int64_t stamp_ns,
                  const connection::Status& in, sblimp_LinkStatus* out);

/// Maps this process's clock onto the swarm's. Header stamps are sim time
/// while a world runs and CLOCK_REALTIME otherwise (idl/sblimp.idl); the
/// bridge stamps the firmware's samples in whichever clock its mocap poses
/// use, learnt from their arrival: the offset (pose stamp - local realtime
/// at arrival) is the least-delayed one seen, drifting towards newer ones
/// by a small factor per pose so a world that falls behind real time is
/// followed. Before the first pose it is 0 (CLOCK_REALTIME).
class ClockOffset {
 public:
  /// A pose stamped stamp_ns arrived at local realtime local_ns.
  void Observe(std::int64_t stamp_ns, std::int64_t local_ns);
  std::int64_t ToSwarm(std::int64_t local_ns) const { return local_ns + offset_ns_; }
  bool known() const { return known_; }
  std::int64_t offset_ns() const { return offset_ns_; }

 private:
  bool known_ = false;
  std::int64_t offset_ns_ = 0;
};

}  // namespace sblimp::bridge
