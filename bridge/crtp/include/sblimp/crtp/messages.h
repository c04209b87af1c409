#pragma once
/// @file
/// Messages: one typed struct per CRTP packet the codec knows, and Message,
/// the variant of all of them.
///
/// Contract
/// - Each struct holds exactly what its packet carries, in wire precision:
///   float fields are the float32s on the wire, integer fields are the
///   integers on the wire (full_state and the packed items carry millimetres
///   and a compressed quaternion; quantize.h builds them from SI values the
///   way cflib and crazyflie_cpp round). So decode(encode(m)) == m exactly.
/// - Units are in the field names (m, m_s = m/s, deg, dps = deg/s, rad,
///   mm, ms, s). Frames: "world" is the Crazyflie's world frame, "body" its
///   body frame, as the firmware defines them.
/// - Sign conventions that cflib applies on the way out (RPYT and manual
///   send -pitch; legacy velocity_world and hover send -yawrate) are applied
///   by the encoder and undone by the decoder: the struct holds what the
///   caller passes to cflib, not the flipped wire value.
/// - Direction: messages marked "uplink" travel host -> Crazyflie (what cflib
///   sends); "downlink" ones travel Crazyflie -> host (what the firmware
///   sends). NullPacket and SafelinkEnable occur both ways.
///
/// Reference: docs/crtp.md; cflib crazyflie/{commander,
/// high_level_commander,localization,supervisor,log,param,platformservice}.py;
/// firmware modules/src/{crtp_commander_generic,crtp_commander_high_level,
/// crtp_localization_service,log,param_logic,crtp_supervisor}.c.

#include <array>
#include <cstddef>
#include <cstdint>
#include <tuple>
#include <type_traits>
#include <utility>
#include <variant>

#include "sblimp/crtp/fixed.h"

namespace sblimp::crtp {

// ---------------------------------------------------------------------------
// Generic commander, port 7 (uplink). Channel 0 setpoints, channel 1 meta.

/// Type 0: motors off.
struct Stop {
  constexpr auto Tie() const { return std::tie(); }
};

/// Type 8 (protocol >= 9) or legacy 1 (protocol <= 8, yaw rate negated on
/// the wire). World-frame velocity plus yaw rate: what SBlimp firmware takes.
struct VelocityWorld {
  float vx_m_s = 0;
  float vy_m_s = 0;
  float vz_m_s = 0;
  float yawrate_dps = 0;
  constexpr auto Tie() const { return std::tie(vx_m_s, vy_m_s, vz_m_s, yawrate_dps); }
};

/// Type 9 (protocol >= 9) or legacy 2 (sent unchanged, per docs/crtp.md).
/// Roll/pitch angles, yaw rate and an absolute height.
struct ZDistance {
  float roll_deg = 0;
  float pitch_deg = 0;
  float yawrate_dps = 0;
  float z_m = 0;
  constexpr auto Tie() const { return std::tie(roll_deg, pitch_deg, yawrate_dps, z_m); }
};

/// Type 10 (protocol >= 9) or legacy 5 (yaw rate negated on the wire).
/// Body-frame horizontal velocity, yaw rate, height above the floor.
struct Hover {
  float vx_m_s = 0;  ///< body frame
  float vy_m_s = 0;  ///< body frame
  float yawrate_dps = 0;
  float z_distance_m = 0;
  constexpr auto Tie() const { return std::tie(vx_m_s, vy_m_s, yawrate_dps, z_distance_m); }
};

/// Type 6, `<BhhhhhhhhhIhhh`: the quantized full state. Build it from SI
/// values with MakeFullState() (quantize.h), which truncates as cflib does.
struct FullState {
  std::array<std::int16_t, 3> p_mm{};          ///< position x, y, z, world
  std::array<std::int16_t, 3> v_mm_s{};        ///< velocity, world
  std::array<std::int16_t, 3> a_mm_s2{};       ///< acceleration, world
  std::uint32_t quat_compressed = 0;           ///< CompressQuaternion(qx, qy, qz, qw)
  std::array<std::int16_t, 3> omega_mrad_s{};  ///< roll, pitch, yaw rates
  constexpr auto Tie() const {
    return std::tie(p_mm, v_mm_s, a_mm_s2, quat_compressed, omega_mrad_s);
  }
};

/// Type 7: absolute position and yaw.
struct Position {
  float x_m = 0;
  float y_m = 0;
  float z_m = 0;
  float yaw_deg = 0;
  constexpr auto Tie() const { return std::tie(x_m, y_m, z_m, yaw_deg); }
};

/// Type 11, `<BfffHB`: manual flight. Pitch is negated on the wire.
/// Roll/pitch are angles (deg) or, with rate_mode, rates (deg/s).
struct Manual {
  float roll_deg = 0;
  float pitch_deg = 0;
  float yawrate_dps = 0;
  std::uint16_t thrust = 0;  ///< raw 0..65535 wire value (cflib maps a percentage onto it)
  bool rate_mode = false;
  constexpr auto Tie() const {
    return std::tie(roll_deg, pitch_deg, yawrate_dps, thrust, rate_mode);
  }
};

/// Channel 1 type 0, `<BI`: hand control back to the high-level commander.
struct NotifySetpointStop {
  std::uint32_t remain_valid_ms = 0;
  constexpr auto Tie() const { return std::tie(remain_valid_ms); }
};

// ---------------------------------------------------------------------------
// Legacy commander, port 3 channel 0 (uplink).

/// `<fffH` roll, -pitch, yaw rate, thrust. Thrust is locked until a packet
/// with thrust 0 arrives.
struct Rpyt {
  float roll_deg = 0;
  float pitch_deg = 0;  ///< as passed to cflib; the wire carries -pitch_deg
  float yawrate_dps = 0;
  std::uint16_t thrust = 0;  ///< raw 0..60000
  constexpr auto Tie() const { return std::tie(roll_deg, pitch_deg, yawrate_dps, thrust); }
};

// ---------------------------------------------------------------------------
// Localization, port 6 (uplink).

/// Channel 0 `<fff`: external position (motion capture), world frame.
struct ExtPos {
  float x_m = 0;
  float y_m = 0;
  float z_m = 0;
  constexpr auto Tie() const { return std::tie(x_m, y_m, z_m); }
};

/// Channel 1 type 8 `<Bfffffff`: external pose, world frame.
struct ExtPose {
  float x_m = 0;
  float y_m = 0;
  float z_m = 0;
  float qx = 0;
  float qy = 0;
  float qz = 0;
  float qw = 1;
  constexpr auto Tie() const { return std::tie(x_m, y_m, z_m, qx, qy, qz, qw); }
};

/// One vehicle in a packed-position broadcast. id is the low byte of the
/// Crazyflie's radio address.
struct PackedPositionItem {
  std::uint8_t id = 0;
  std::int16_t x_mm = 0;
  std::int16_t y_mm = 0;
  std::int16_t z_mm = 0;
  constexpr auto Tie() const { return std::tie(id, x_mm, y_mm, z_mm); }
};

/// Channel 2, no type byte: 1..4 positions, broadcast to a swarm without acks.
struct PackedExtPos {
  static constexpr std::size_t kMaxItems = 4;
  FixedVec<PackedPositionItem, kMaxItems> items;
  constexpr auto Tie() const { return std::tie(items); }
};

/// One vehicle in a packed-pose broadcast.
struct PackedPoseItem {
  std::uint8_t id = 0;
  std::int16_t x_mm = 0;
  std::int16_t y_mm = 0;
  std::int16_t z_mm = 0;
  std::uint32_t quat_compressed = 0;
  constexpr auto Tie() const { return std::tie(id, x_mm, y_mm, z_mm, quat_compressed); }
};

/// Channel 1 type 9: 1..2 poses.
struct PackedExtPose {
  static constexpr std::size_t kMaxItems = 2;
  FixedVec<PackedPoseItem, kMaxItems> items;
  constexpr auto Tie() const { return std::tie(items); }
};

// ---------------------------------------------------------------------------
// Emergency stop and supervisor (uplink). Protocol >= 12 uses the supervisor
// port 9 channel 1; older firmware the localization port 6 channel 1.

/// Supervisor cmd 3 (or localization type 3): motors off, vehicle locked.
struct EmergencyStop {
  constexpr auto Tie() const { return std::tie(); }
};
/// Supervisor cmd 4 (or localization type 4): arms/feeds the emergency-stop
/// watchdog; once armed it must be fed every 1000 ms.
struct EmergencyStopWatchdog {
  constexpr auto Tie() const { return std::tie(); }
};
/// Supervisor cmd 1 `<BB`: arm (true) or disarm. Protocol >= 12.
struct ArmingRequest {
  bool arm = false;
  constexpr auto Tie() const { return std::tie(arm); }
};
/// Supervisor cmd 2: recover from a crash. Protocol >= 12.
struct CrashRecoveryRequest {
  constexpr auto Tie() const { return std::tie(); }
};
/// Supervisor channel 0 cmd 0x0C: ask for the state bitfield.
struct SupervisorStateRequest {
  constexpr auto Tie() const { return std::tie(); }
};

// ---------------------------------------------------------------------------
// High-level commander, port 8 channel 0 (uplink).

/// TAKEOFF_2 = 7, `<BBff?f`.
struct Takeoff {
  std::uint8_t group_mask = 0;  ///< 0 = all groups
  float height_m = 0;           ///< absolute
  float yaw_rad = 0;
  bool use_current_yaw = false;
  float duration_s = 0;
  constexpr auto Tie() const {
    return std::tie(group_mask, height_m, yaw_rad, use_current_yaw, duration_s);
  }
};

/// LAND_2 = 8, same layout as Takeoff.
struct Land {
  std::uint8_t group_mask = 0;
  float height_m = 0;
  float yaw_rad = 0;
  bool use_current_yaw = false;
  float duration_s = 0;
  constexpr auto Tie() const {
    return std::tie(group_mask, height_m, yaw_rad, use_current_yaw, duration_s);
  }
};

/// STOP = 3, `<BB`: stop the trajectory (motors off).
struct HlStop {
  std::uint8_t group_mask = 0;
  constexpr auto Tie() const { return std::tie(group_mask); }
};

/// GO_TO_2 = 12 `<BBBBfffff` (protocol >= 8), or GO_TO = 4 `<BBBfffff`
/// without `linear` (protocol < 8; linear must then be false).
struct GoTo {
  std::uint8_t group_mask = 0;
  bool relative = false;
  bool linear = false;
  float x_m = 0;
  float y_m = 0;
  float z_m = 0;
  float yaw_rad = 0;
  float duration_s = 0;
  constexpr auto Tie() const {
    return std::tie(group_mask, relative, linear, x_m, y_m, z_m, yaw_rad, duration_s);
  }
};

/// START_TRAJECTORY_2 = 13, `<BBBBBBf`.
struct StartTrajectory {
  std::uint8_t group_mask = 0;
  bool relative_position = false;
  bool relative_yaw = false;
  bool reversed = false;
  std::uint8_t trajectory_id = 0;
  float time_scale = 1;  ///< 1 = as defined, > 1 slower
  constexpr auto Tie() const {
    return std::tie(group_mask, relative_position, relative_yaw, reversed, trajectory_id,
                    time_scale);
  }
};

/// DEFINE_TRAJECTORY = 6, `<BBBBIB` (location is always 1 = memory).
struct DefineTrajectory {
  std::uint8_t trajectory_id = 0;
  std::uint8_t trajectory_type = 0;  ///< 0 poly4d, 1 poly4d compressed
  std::uint32_t offset_bytes = 0;    ///< into the trajectory memory
  std::uint8_t n_pieces = 0;
  constexpr auto Tie() const {
    return std::tie(trajectory_id, trajectory_type, offset_bytes, n_pieces);
  }
};

// ---------------------------------------------------------------------------
// Log, port 5 (V2 commands, protocol >= 4).

/// Log variable types (low nibble of the TOC type byte and of a block
/// entry's type byte).
enum class LogType : std::uint8_t {
  kUint8 = 1,
  kUint16 = 2,
  kUint32 = 3,
  kInt8 = 4,
  kInt16 = 5,
  kInt32 = 6,
  kFloat = 7,
  kFp16 = 8,
};
/// Wire size of a log type, bytes; 0 for a byte that is not a LogType.
std::size_t LogTypeSize(std::uint8_t type_nibble);

/// Uplink channel 0 `03`: TOC info request.
struct LogTocInfoRequest {
  constexpr auto Tie() const { return std::tie(); }
};
/// Uplink channel 0 `02 index:u16`: TOC item request.
struct LogTocItemRequest {
  std::uint16_t index = 0;
  constexpr auto Tie() const { return std::tie(index); }
};
/// Uplink channel 1 `05`: delete every block.
struct LogReset {
  constexpr auto Tie() const { return std::tie(); }
};

/// One variable in a block: `type var_id:u16`. type = fetch | stored << 4;
/// cflib fetches as stored, so a float is 0x77.
struct LogBlockEntry {
  std::uint8_t type = 0x77;
  std::uint16_t var_id = 0;  ///< TOC id, looked up from the TOC, never hard-coded
  constexpr auto Tie() const { return std::tie(type, var_id); }
};
/// Block entries per create/append packet: (30 - 2) / 3.
inline constexpr std::size_t kMaxLogEntriesPerPacket = 9;
/// Data bytes one block may log (30 - block id - 3 timestamp bytes).
inline constexpr std::size_t kMaxLogBlockBytes = 26;

/// Uplink channel 1 `06 block_id entries...`: CREATE_BLOCK_V2.
struct LogCreateBlock {
  std::uint8_t block_id = 0;
  FixedVec<LogBlockEntry, kMaxLogEntriesPerPacket> entries;
  constexpr auto Tie() const { return std::tie(block_id, entries); }
};
/// Uplink channel 1 `07 block_id entries...`: APPEND_BLOCK_V2.
struct LogAppendBlock {
  std::uint8_t block_id = 0;
  FixedVec<LogBlockEntry, kMaxLogEntriesPerPacket> entries;
  constexpr auto Tie() const { return std::tie(block_id, entries); }
};
/// Uplink channel 1 `03 block_id period`: start logging every period_10ms * 10 ms.
struct LogStartBlock {
  std::uint8_t block_id = 0;
  std::uint8_t period_10ms = 10;  ///< cflib: int(period_ms / 10), 1..254
  constexpr auto Tie() const { return std::tie(block_id, period_10ms); }
};
/// Uplink channel 1 `04 block_id`.
struct LogStopBlock {
  std::uint8_t block_id = 0;
  constexpr auto Tie() const { return std::tie(block_id); }
};
/// Uplink channel 1 `02 block_id`.
struct LogDeleteBlock {
  std::uint8_t block_id = 0;
  constexpr auto Tie() const { return std::tie(block_id); }
};

/// Downlink channel 0 `03 count:u16 crc:u32 max_blocks max_ops`.
struct LogTocInfo {
  std::uint16_t count = 0;
  std::uint32_t crc = 0;
  std::uint8_t max_blocks = 0;
  std::uint8_t max_ops = 0;
  constexpr auto Tie() const { return std::tie(count, crc, max_blocks, max_ops); }
};
/// Downlink channel 0 `02 id:u16 type group\0name\0`. type & 0x0F is a LogType.
struct LogTocItem {
  std::uint16_t id = 0;
  std::uint8_t type = 0;
  Name group;
  Name name;
  constexpr auto Tie() const { return std::tie(id, type, group, name); }
};
/// Downlink channel 1 `command block_id errno` (the answer to every control
/// command; errno 0 ok, 17 EEXIST on create counts as ok for cflib).
struct LogControlReply {
  std::uint8_t command = 0;  ///< 2 delete .. 8 start V2
  std::uint8_t block_id = 0;
  std::uint8_t error_code = 0;  ///< errno
  constexpr auto Tie() const { return std::tie(command, block_id, error_code); }
};
/// Downlink channel 2 `block_id timestamp:u24 values...`; values are decoded
/// with the block's own layout (not known to the packet).
struct LogData {
  std::uint8_t block_id = 0;
  std::uint32_t timestamp_ms = 0;  ///< 24-bit firmware tick count
  Bytes<kMaxLogBlockBytes> values;
  constexpr auto Tie() const { return std::tie(block_id, timestamp_ms, values); }
};

// ---------------------------------------------------------------------------
// Param, port 2 (V2, protocol >= 4).

/// Param type byte, low nibble (bit 2 float, bit 3 unsigned, bits 1-0 size).
enum class ParamType : std::uint8_t {
  kInt8 = 0x00,
  kInt16 = 0x01,
  kInt32 = 0x02,
  kInt64 = 0x03,
  kFp16 = 0x05,
  kFloat = 0x06,
  kDouble = 0x07,
  kUint8 = 0x08,
  kUint16 = 0x09,
  kUint32 = 0x0A,
  kUint64 = 0x0B,
};
/// TOC metadata flags above the type nibble.
inline constexpr std::uint8_t kParamExtended = 0x10;
inline constexpr std::uint8_t kParamCore = 0x20;
inline constexpr std::uint8_t kParamReadOnly = 0x40;
/// Wire size of a param type, bytes; 0 for a nibble that is not a ParamType.
std::size_t ParamTypeSize(std::uint8_t type_nibble);

/// A param value as raw little-endian bytes (1, 2, 4 or 8 of them); see
/// quantize.h for typed construction and reading.
using ParamValue = Bytes<8>;

/// Uplink channel 0 `03`.
struct ParamTocInfoRequest {
  constexpr auto Tie() const { return std::tie(); }
};
/// Uplink channel 0 `02 index:u16`.
struct ParamTocItemRequest {
  std::uint16_t index = 0;
  constexpr auto Tie() const { return std::tie(index); }
};
/// Uplink channel 1 `id:u16`.
struct ParamReadRequest {
  std::uint16_t id = 0;
  constexpr auto Tie() const { return std::tie(id); }
};
/// Uplink channel 2 `id:u16 value`; the value's size is the TOC type's.
struct ParamWriteRequest {
  std::uint16_t id = 0;
  ParamValue value;
  constexpr auto Tie() const { return std::tie(id, value); }
};
/// Uplink channel 3 `00 group\0name\0 type value`: set without a TOC
/// (e.g. stabilizer.controller uint8: 0 auto, 1 PID, 2 Mellinger, 3 INDI,
/// 4 Brescianini, 5 Lee).
struct ParamSetByName {
  Name group;
  Name name;
  ParamType type = ParamType::kUint8;
  ParamValue value;  ///< ParamTypeSize(type) bytes
  constexpr auto Tie() const { return std::tie(group, name, type, value); }
};

/// Downlink channel 0 `03 count:u16 crc:u32`.
struct ParamTocInfo {
  std::uint16_t count = 0;
  std::uint32_t crc = 0;
  constexpr auto Tie() const { return std::tie(count, crc); }
};
/// Downlink channel 0 `02 id:u16 metadata group\0name\0`. metadata & 0x0F is
/// a ParamType; kParamReadOnly etc. flag the rest.
struct ParamTocItem {
  std::uint16_t id = 0;
  std::uint8_t metadata = 0;
  Name group;
  Name name;
  constexpr auto Tie() const { return std::tie(id, metadata, group, name); }
};
/// Downlink channel 1 `id:u16 status value`: status 0 and the value, or an
/// errno and no value.
struct ParamReadReply {
  std::uint16_t id = 0;
  std::uint8_t status = 0;
  ParamValue value;
  constexpr auto Tie() const { return std::tie(id, status, value); }
};
/// Downlink channel 2: the write echoed, `id:u16 value`. (An unknown id is
/// answered `id:u16 ENOENT`, indistinguishable from a 1-byte echo.)
struct ParamWriteReply {
  std::uint16_t id = 0;
  ParamValue value;
  constexpr auto Tie() const { return std::tie(id, value); }
};
/// Downlink channel 3 `00 group\0name\0 errno` (0 ok, 2 ENOENT, 22 EINVAL
/// type mismatch, 13 EACCES read-only).
struct ParamSetByNameReply {
  Name group;
  Name name;
  std::uint8_t error_code = 0;
  constexpr auto Tie() const { return std::tie(group, name, error_code); }
};

// ---------------------------------------------------------------------------
// Platform, supervisor replies, console, link.

/// Uplink platform port 13 channel 1 `00`.
struct ProtocolVersionRequest {
  constexpr auto Tie() const { return std::tie(); }
};
/// Downlink platform port 13 channel 1 `00 version`.
struct ProtocolVersionReply {
  std::uint8_t version = 0;
  constexpr auto Tie() const { return std::tie(version); }
};
/// Downlink supervisor channel 0 `8C bitfield:u16` (bit 0 can be armed,
/// 1 armed, 2 auto-armed, 3 can fly, 4 flying, 5 tumbled, 6 locked,
/// 7 crashed, 8 HL active, 9 HL trajectory finished, 10 HL disabled).
struct SupervisorState {
  std::uint16_t bitfield = 0;
  constexpr auto Tie() const { return std::tie(bitfield); }
};
/// Downlink supervisor channel 1 `81 success is_armed`.
struct ArmingReply {
  bool success = false;
  bool is_armed = false;
  constexpr auto Tie() const { return std::tie(success, is_armed); }
};
/// Downlink supervisor channel 1 `82 success recovered`.
struct CrashRecoveryReply {
  bool success = false;
  bool recovered = false;
  constexpr auto Tie() const { return std::tie(success, recovered); }
};
/// Downlink console port 0 channel 0: raw text bytes (not NUL-terminated).
struct ConsoleText {
  Bytes<30> text;
  constexpr auto Tie() const { return std::tie(text); }
};
/// Port 15 channel 3 with no payload: the idle poll (uplink `FF`) or an empty
/// ack (downlink `F3 | down << 2`). Ignored by the Crazyflie.
struct NullPacket {
  constexpr auto Tie() const { return std::tie(); }
};
/// Null packet `05 enable` (`FF 05 01` turns safelink on; the radio echoes it
/// in the ack payload when it agrees).
struct SafelinkEnable {
  bool enable = true;
  constexpr auto Tie() const { return std::tie(enable); }
};

// ---------------------------------------------------------------------------

/// Every message the codec encodes and decodes.
using Message = std::variant<
    // generic commander, legacy commander
    Stop, VelocityWorld, ZDistance, Hover, FullState, Position, Manual, NotifySetpointStop, Rpyt,
    // localization
    ExtPos, ExtPose, PackedExtPos, PackedExtPose,
    // emergency stop, supervisor
    EmergencyStop, EmergencyStopWatchdog, ArmingRequest, CrashRecoveryRequest,
    SupervisorStateRequest, SupervisorState, ArmingReply, CrashRecoveryReply,
    // high-level commander
    Takeoff, Land, HlStop, GoTo, StartTrajectory, DefineTrajectory,
    // log
    LogTocInfoRequest, LogTocItemRequest, LogReset, LogCreateBlock, LogAppendBlock, LogStartBlock,
    LogStopBlock, LogDeleteBlock, LogTocInfo, LogTocItem, LogControlReply, LogData,
    // param
    ParamTocInfoRequest, ParamTocItemRequest, ParamReadRequest, ParamWriteRequest, ParamSetByName,
    ParamTocInfo, ParamTocItem, ParamReadReply, ParamWriteReply, ParamSetByNameReply,
    // platform, console, link
    ProtocolVersionRequest, ProtocolVersionReply, ConsoleText, NullPacket, SafelinkEnable>;

/// Field-wise equality for every message struct (they all expose Tie()).
/// Floats compare with ==, so encode a message to compare bit patterns.
template <typename T, typename = decltype(std::declval<const T&>().Tie())>
constexpr bool operator==(const T& a, const T& b) {
  return a.Tie() == b.Tie();
}
template <typename T, typename = decltype(std::declval<const T&>().Tie())>
constexpr bool operator!=(const T& a, const T& b) {
  return !(a == b);
}

}  // namespace sblimp::crtp
