#pragma once
/// @file
/// VirtualCrazyflie: the firmware side of CRTP for one simulated SBlimp, so
/// software-in-the-loop tests fly a blimp in the Bullet world through the
/// same packets a real Crazyflie answers.
///
/// Contract
/// - Pure: no sockets, no clock, no threads. Time is passed in as int64 ns on
///   one monotonic clock (the simulator's). The first time any call sees is
///   the boot time: log timestamps are ms since it (24 bits, wrapping, like
///   the firmware's tick count), and the battery drains from it.
/// - Not thread-safe (VirtualCrazyflieServer wraps it in a mutex).
/// - HandlePacket(uplink, now_ns, out) executes one uplink packet as the
///   firmware does and APPENDS its answers to *out (a fixed-capacity buffer:
///   a full buffer drops the answer and counts it). What it answers:
///     platform   port 13 ch 1 `00` -> `00 version` (params.protocol_version,
///                default 12; lower versions make the firmware's choices:
///                at <= 8 generic commander types 8/9/10 are unknown, below
///                12 the supervisor port 9 is unknown).
///     link       null packets (any payload) are counted and ignored;
///                `FF 05 e` turns safelink on/off and is echoed verbatim
///                (nrf esb.c). With
///                safelink on, both sequence bits start at 1 (esb.c) and
///                a packet whose up bit (0x08) equals the last accepted one
///                is a resend: counted, not executed. Answers carry the
///                down bit (0x04) the nrf would put on its ack; when the
///                uplink's down bit repeats (the client lost our answer),
///                the previous answers are sent again. No empty acks: over
///                UDP there is nothing to ack. (A radio carries one answer
///                per ack; here all answers to one packet share its down
///                bit. CrazySim-style UDP links do not use safelink.)
///     log        TOC info/items (V2), control (reset, create, append,
///                start, start V2, stop, delete) answered `cmd id errno`:
///                ENOENT unknown block or variable, EEXIST block exists,
///                E2BIG more than 26 data bytes, ENOMEM more than 16 blocks
///                or 128 variables, ENOEXEC unknown command (log.c).
///     param      TOC info/items (V2), read `id` -> `id 00 value` (ENOENT
///                when unknown), write `id value` echoed (unknown id:
///                `id ENOENT`; read-only: no answer, as param_logic.c),
///                set by name -> `00 group\0name\0 errno` (ENOENT, EINVAL
///                type mismatch, EACCES read-only). sblimp.kv/kvz/kp
///                retune the on-board controller; a value the gain table
///                refuses is not applied (counted in param_rejected).
///     commander  generic: stop (motors off until the next setpoint),
///                velocity_world, full_state, position; notify_setpoint_stop
///                keeps the last setpoint valid for remain_valid_ms and then
///                lets the watchdog age it (there is no high-level
///                commander to take over). Hover, zdistance, manual, RPYT
///                and the high-level commander are counted as ignored.
///     localization  extpos, extpose, packed extpose (ch 1 type 9) and
///                packed extpos (ch 2): items whose id is the radio
///                address's low byte; others counted. Poses go to the
///                estimator stamped at receipt (a second pose at the same
///                now_ns is stamped 1 ns later). extpos has no attitude:
///                it is fused as a pose with the filter's own attitude.
///                Legacy emergency stop (ch 1 type 3) and its watchdog
///                (type 4) at every protocol version.
///     supervisor (>= 12) ch 1: emergency stop (latches), emergency-stop
///                watchdog (once fed, it must be fed every 1000 ms or it
///                stops the motors), arming (answered, always armed: the
///                CF 2.1 auto-arms), ch 0 state request -> state bits.
///   Unknown, malformed or unsupported packets are counted (rejected;
///   unknown_port for ports CRTP does not assign), never answered, never
///   crash.
/// - HandleBroadcast(packet, now_ns): the same without safelink and
///   without answers (a broadcast is never acked; Crazyswarm broadcasts
///   packed positions).
/// - CollectDue(now_ns, out): appends a LogData packet `block ts_ms:u24
///   values` for every started block that is due (first one period after
///   the start; missed periods are skipped, not bunched; period 0 runs once).
/// - OnImu(gyro_B_radps, accel_B_mps2, t_ns): the vehicle's IMU (body rates
///   rad/s and specific force m/s^2, body frame, +g on z when level at rest).
/// - Step(now_ns): one firmware control step. The commander watchdog
///   (docs/crtp.md "Firmware behaviour on silence"): a setpoint younger than
///   hold_after_s flies (kFlying); older, the blimp levels out and holds
///   zero velocity at the held yaw (kLevel; hover thrust from a level state
///   at rest while there is no estimate); motors_off_after_s old, the
///   motors go off and stay off (kLocked) until a reboot, i.e. a new
///   VirtualCrazyflie. A stop setpoint turns the motors off (kStopped)
///   until the next setpoint; so does stabilizer.stop while it is nonzero.
///   Neither locks on silence (the firmware locks only a flying vehicle).
///   An emergency stop latches the
///   motors off (kEmergencyStop). The SBlimp controller on board runs on
///   the estimate with the believed vehicle parameters: velocity_world ->
///   VelocityController (yaw setpoint integrated from the yaw rate, starting
///   at the estimate's yaw), full_state/position -> TrackingController;
///   both with the lift observer's estimate as vertical feedforward, as
///   core::FlightComputer does. The command goes back to the estimator's
///   lift observer. Step allocates nothing.
///
/// Reference: docs/crtp.md; crazyflie-firmware
/// modules/src/{log.c, param_logic.c, crtp_commander_generic.c,
/// supervisor.c, crtp_localization_service.c, platformservice.c};
/// crazyflie2-nrf-firmware src/esb.c (safelink).

#include <Eigen/Core>
#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <type_traits>
#include <variant>

#include "sblimp/core/controller.h"
#include "sblimp/core/estimator.h"
#include "sblimp/core/onboard.h"
#include "sblimp/core/params.h"
#include "sblimp/crtp/codec.h"
#include "sblimp/crtp/messages.h"
#include "sblimp/crtp/packet.h"
#include "sblimp/virtual_cf/tocs.h"

namespace sblimp::virtual_cf {

/// Answers of one call, in order; fixed capacity, no heap.
class Replies {
 public:
  static constexpr std::size_t kCapacity = 24;
  std::size_t size() const { return size_; }
  bool empty() const { return size_ == 0; }
  bool full() const { return size_ == kCapacity; }
  const crtp::Packet& operator[](std::size_t i) const { return packets_[i]; }
  const crtp::Packet* begin() const { return packets_.data(); }
  const crtp::Packet* end() const { return packets_.data() + size_; }
  /// False (and no change) when full.
  bool push_back(const crtp::Packet& p) {
    if (size_ >= kCapacity) return false;
    packets_[size_++] = p;
    return true;
  }
  void clear() { size_ = 0; }

 private:
  std::array<crtp::Packet, kCapacity> packets_{};
  std::size_t size_ = 0;
};

/// The commander watchdog's stage (see Step in the file contract).
enum class Stage : std::uint8_t {
  kIdle,           ///< no setpoint since boot: motors off
  kFlying,         ///< setpoint fresh: the controller flies
  kLevel,          ///< setpoint older than hold_after_s: level, zero velocity
  kLocked,         ///< setpoint older than motors_off_after_s: off until reboot
  kStopped,        ///< stop setpoint (or stabilizer.stop): off until the next setpoint
  kEmergencyStop,  ///< emergency stop: off, latched until reboot
};
const char* ToString(Stage s);

/// The battery the pm.vbat log reads: a linear drain, never below empty_V.
struct BatteryModel {
  double full_V = 4.1;                   ///< [V] at boot, (empty_V, 5]
  double empty_V = 3.0;                  ///< [V] floor, (0, full_V)
  double idle_drain_V_per_s = 1e-4;      ///< [V/s] motors off, [0, 1]
  double flying_drain_V_per_s = 1e-3;    ///< [V/s] motors on, [0, 1]
};

struct VirtualCrazyflieParams {
  /// What the firmware believes about its vehicle (controller, estimator).
  /// Default: docs/model.md's 3-D vehicle set. Validated by core::Validate.
  core::VehicleParams believed;
  /// The on-board pose estimator. Validated by EstimatorParams::Validate.
  core::EstimatorParams estimator;
  /// [-] CRTP protocol version reported on port 13 ch 1, [4, 12] (log and
  /// param V2 need >= 4). Default 12, the current firmware's.
  int protocol_version = 12;
  /// [-] low byte of the radio address, the id packed localization items
  /// carry, [0, 255]. Default 0xE7 (address E7E7E7E7E7).
  int radio_address_low_byte = 0xE7;
  /// [s] commander watchdog: level out after this, (0, motors_off_after_s).
  double hold_after_s = 0.5;
  /// [s] commander watchdog: motors off and locked after this, (hold_after_s, 60].
  double motors_off_after_s = 2.0;
  /// [s] an armed emergency-stop watchdog must be fed this often, (0, 60].
  double estop_watchdog_s = 1.0;
  BatteryModel battery;
  /// "" when valid, else "field: why" naming the first bad field
  /// ("protocol_version: ...", "believed.body.mass_kg: ...",
  /// "estimator.gate_chi2: ...", "battery.empty_V: ...").
  std::string Validate() const;
};

/// The index of T in std::variant Ts... (for counting packets by kind).
template <typename T, typename V>
struct VariantIndex;
template <typename T, typename... Ts>
struct VariantIndex<T, std::variant<Ts...>> {
  static constexpr std::size_t Find() {
    constexpr bool same[] = {std::is_same_v<T, Ts>...};
    for (std::size_t i = 0; i < sizeof...(Ts); ++i)
      if (same[i]) return i;
    return sizeof...(Ts);
  }
  static constexpr std::size_t value = Find();
};

inline constexpr std::size_t kMessageKinds = std::variant_size_v<crtp::Message>;
/// The codec's kind name of crtp::Message alternative `index`
/// ("velocity_world", "extpose", ...), for printing by_kind; "unknown" past
/// the end.
const char* MessageKindName(std::size_t index);

struct VirtualCrazyflieCounters {
  std::uint64_t packets = 0;  ///< uplink packets handed in (unicast and broadcast)
  /// Decoded, accepted packets by codec message kind (crtp::Message index);
  /// read with count<T>().
  std::array<std::uint64_t, kMessageKinds> by_kind{};
  std::uint64_t rejected = 0;        ///< malformed, unknown or unsupported at this version
  std::uint64_t unknown_port = 0;    ///< of rejected: a port CRTP does not assign
  std::uint64_t resends = 0;         ///< safelink duplicates (up bit repeated), not executed
  std::uint64_t resent_replies = 0;  ///< answers sent again (down bit repeated)
  std::uint64_t ignored = 0;         ///< valid but not implemented (hover, high-level, ...)
  std::uint64_t packed_items_for_others = 0;  ///< packed localization items with another id
  std::uint64_t param_rejected = 0;  ///< gain writes the gain table refused
  std::uint64_t replies_dropped = 0; ///< answers lost to a full Replies
  std::uint64_t log_packets = 0;     ///< LogData packets emitted
  std::uint64_t imu_rejected = 0;    ///< estimator refused an IMU sample
  std::uint64_t pose_rejected = 0;   ///< estimator refused a pose
  std::uint64_t control_rejected = 0;  ///< controller refused (no estimate, non-finite)
  std::uint64_t steps = 0;           ///< Step calls
  Stage stage = Stage::kIdle;        ///< after the last Step

  template <typename T>
  std::uint64_t count() const {
    return by_kind[VariantIndex<T, crtp::Message>::value];
  }
};

/// What the world applies to the vehicle's rotors after a Step.
struct Actuation {
  Eigen::Vector4d thrust_N = Eigen::Vector4d::Zero();  ///< [N] rotor commands, within limits
  bool armed = false;                                  ///< motors on
  Stage stage = Stage::kIdle;
};

class VirtualCrazyflie {
 public:
  /// Throws std::invalid_argument with VirtualCrazyflieParams::Validate()'s
  /// message. Allocates the estimator here, never afterwards.
  explicit VirtualCrazyflie(const VirtualCrazyflieParams& params = {});

  void HandlePacket(const crtp::Packet& uplink, std::int64_t now_ns, Replies* out);
  void HandleBroadcast(const crtp::Packet& packet, std::int64_t now_ns);
  void CollectDue(std::int64_t now_ns, Replies* out);
  void OnImu(const Eigen::Vector3d& gyro_B_radps, const Eigen::Vector3d& accel_B_mps2,
             std::int64_t t_ns);
  Actuation Step(std::int64_t now_ns);

  const VirtualCrazyflieCounters& counters() const { return counters_; }
  Stage stage() const { return counters_.stage; }
  bool safelink() const { return safelink_; }
  const core::PoseEstimator& estimator() const { return estimator_; }
  const VirtualCrazyflieParams& params() const { return params_; }
  /// The believed vehicle with the gains params have set.
  const core::VehicleParams& believed() const { return believed_; }
  /// [rad] the yaw setpoint velocity_world integrates (or full_state's).
  double yaw_setpoint_rad() const {
    return setpoint_kind_ == SetpointKind::kTrack ? ref_.yaw_rad : vsp_.yaw_rad;
  }
  /// A param's current value as a double (TOC id); NaN for an unknown id.
  double ParamValueOf(int id) const;
  /// [V] pm.vbat at now_ns.
  double BatteryVoltage(std::int64_t now_ns) const;

 private:
  enum class SetpointKind : std::uint8_t { kNone, kVelocityWorld, kTrack };
  struct LogBlock {
    bool used = false;
    std::uint8_t id = 0;
    std::uint8_t n_vars = 0;
    std::uint8_t bytes = 0;
    std::array<std::uint8_t, 26> var_toc{};   // TOC index per entry
    std::array<std::uint8_t, 26> fetch_type{};  // LogType the value is sent as
    bool started = false;
    bool single_shot = false;
    std::int64_t period_ns = 0;
    std::int64_t next_due_ns = 0;
  };

  // The uplink handlers and their table (virtual_crazyflie.cpp).
  struct Commands;
  friend struct Commands;

  void Boot(std::int64_t now_ns);
  void Execute(const crtp::Packet& p, std::int64_t now_ns, Replies* out);
  void Reply(const crtp::Message& m, Replies* out);
  void PushReply(const crtp::Packet& p, Replies* out);
  void Reject(const crtp::Error& e);

  void OnLogControl(const crtp::Packet& p, const crtp::Message& m, std::int64_t now_ns,
                    Replies* out);
  std::uint8_t AppendToBlock(LogBlock* b, const crtp::LogBlockEntry* entries, std::size_t n);
  void OnParam(const crtp::Message& m, Replies* out);
  std::uint8_t WriteParam(std::size_t id, const crtp::ParamValue& value);
  void OnSetpoint(const crtp::Message& m, std::int64_t now_ns);
  void OnPose(const Eigen::Vector3d& p_W_m, const Eigen::Quaterniond& q_WB, std::int64_t now_ns);
  void OnPosition(const Eigen::Vector3d& p_W_m, std::int64_t now_ns);
  void OnPackedItem(std::uint8_t id);
  void LatchEmergencyStop() { estop_ = true; }

  double LogValue(LogVar v, std::int64_t now_ns, const core::EstimatorOutput* est) const;
  Stage WatchdogStage(std::int64_t now_ns);
  void RebuildControllers();

  VirtualCrazyflieParams params_;
  core::WatchdogParams watchdog_timing_;  // params_'s hold and motors-off times, in ns
  core::VehicleParams believed_;
  core::PoseEstimator estimator_;
  core::VelocityController velocity_;
  core::TrackingController tracking_;

  bool booted_ = false;
  std::int64_t boot_ns_ = 0;

  // Safelink (nrf esb.c).
  bool safelink_ = false;
  std::uint8_t curr_up_ = 1;
  std::uint8_t curr_down_ = 1;
  Replies last_replies_;

  // Log and params.
  std::array<LogBlock, 16> blocks_{};
  std::size_t ops_used_ = 0;
  std::array<double, 16> param_values_{};

  // Commander.
  SetpointKind setpoint_kind_ = SetpointKind::kNone;
  bool has_setpoint_ = false;
  bool stop_ = false;
  std::int64_t setpoint_valid_from_ns_ = 0;  // watchdog age counts from here
  core::VelocitySetpoint vsp_;               // velocity_world (yaw integrated)
  core::TrajectorySample ref_;               // full_state / position
  bool yaw_initialised_ = false;
  bool locked_ = false;
  bool estop_ = false;
  bool estop_watchdog_armed_ = false;
  std::int64_t estop_watchdog_fed_ns_ = 0;
  std::int64_t last_step_ns_ = 0;
  bool stepped_ = false;
  double hold_yaw_rad_ = 0;
  Stage prev_stage_ = Stage::kIdle;

  // Estimator bookkeeping.
  std::int64_t last_imu_ns_ = 0;
  bool has_imu_ = false;
  Eigen::Vector3d gyro_B_radps_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d accel_B_mps2_ = Eigen::Vector3d::Zero();
  std::int64_t last_pose_ns_ = 0;
  bool has_pose_ = false;

  // Battery.
  double flying_s_ = 0;  // [s] motors-on time

  Actuation last_;
  VirtualCrazyflieCounters counters_;
};

}  // namespace sblimp::virtual_cf
