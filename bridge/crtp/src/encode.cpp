// Message -> Packet. One function per message type; Encode() dispatches.
// Each writes the bytes cflib's corresponding call writes (uplink) or the
// firmware's reply (downlink); the file:line sources are in docs/crtp.md.

#include <cmath>
#include <initializer_list>
#include <variant>

#include "detail/wire.h"
#include "sblimp/crtp/codec.h"

namespace sblimp::crtp {

namespace {

using detail::Writer;

// Protocol versions at which cflib switches packet types.
constexpr std::uint8_t kProtoFixedYawTypes = 9;  // generic types 8/9/10
constexpr std::uint8_t kProtoGoTo2 = 8;          // GO_TO_2 (adds `linear`)
constexpr std::uint8_t kProtoSupervisor = 12;    // supervisor port 9 commands
constexpr std::uint8_t kProtoV2 = 4;             // log/param V2 commands

constexpr std::uint8_t kHlTakeoff2 = 7;
constexpr std::uint8_t kHlLand2 = 8;
constexpr std::uint8_t kHlStop = 3;
constexpr std::uint8_t kHlGoTo = 4;
constexpr std::uint8_t kHlGoTo2 = 12;
constexpr std::uint8_t kHlStartTrajectory2 = 13;
constexpr std::uint8_t kHlDefineTrajectory = 6;
constexpr std::uint8_t kTrajectoryLocationMem = 1;

bool AllFinite(std::initializer_list<float> values) {
  for (float v : values) {
    if (!std::isfinite(v)) return false;
  }
  return true;
}

Packet Up(Port port, std::uint8_t channel) { return Packet(MakeHeader(port, channel)); }
Packet Down(Port port, std::uint8_t channel) { return Packet(MakeHeader(port, channel, 0)); }

Result<Packet> Checked(const Writer& w, const Packet& p, const char* overflow_reason) {
  if (!w.ok()) return Error{ErrorCode::kTooLong, overflow_reason};
  return p;
}

Error NeedsV2() {
  return Error{ErrorCode::kUnsupportedProtocol, "log/param: V2 commands need protocol >= 4"};
}

// --- generic commander ----------------------------------------------------

Result<Packet> Enc(const Stop&, std::uint8_t) {
  Packet p = Up(Port::kGenericCommander, 0);
  Writer w(p);
  w.u8(0);
  return p;
}

Result<Packet> Enc(const VelocityWorld& m, std::uint8_t proto) {
  if (!AllFinite({m.vx_m_s, m.vy_m_s, m.vz_m_s, m.yawrate_dps})) {
    return Error{ErrorCode::kNotFinite, "velocity_world: field not finite"};
  }
  Packet p = Up(Port::kGenericCommander, 0);
  Writer w(p);
  const bool fixed = proto >= kProtoFixedYawTypes;
  w.u8(fixed ? 8 : 1);
  w.f32(m.vx_m_s);
  w.f32(m.vy_m_s);
  w.f32(m.vz_m_s);
  w.f32(fixed ? m.yawrate_dps : -m.yawrate_dps);  // legacy firmware negates it back
  return p;
}

Result<Packet> Enc(const ZDistance& m, std::uint8_t proto) {
  if (!AllFinite({m.roll_deg, m.pitch_deg, m.yawrate_dps, m.z_m})) {
    return Error{ErrorCode::kNotFinite, "zdistance: field not finite"};
  }
  Packet p = Up(Port::kGenericCommander, 0);
  Writer w(p);
  w.u8(proto >= kProtoFixedYawTypes ? 9 : 2);  // docs/crtp.md: legacy type 2 sent unchanged
  w.f32(m.roll_deg);
  w.f32(m.pitch_deg);
  w.f32(m.yawrate_dps);
  w.f32(m.z_m);
  return p;
}

Result<Packet> Enc(const Hover& m, std::uint8_t proto) {
  if (!AllFinite({m.vx_m_s, m.vy_m_s, m.yawrate_dps, m.z_distance_m})) {
    return Error{ErrorCode::kNotFinite, "hover: field not finite"};
  }
  Packet p = Up(Port::kGenericCommander, 0);
  Writer w(p);
  const bool fixed = proto >= kProtoFixedYawTypes;
  w.u8(fixed ? 10 : 5);
  w.f32(m.vx_m_s);
  w.f32(m.vy_m_s);
  w.f32(fixed ? m.yawrate_dps : -m.yawrate_dps);
  w.f32(m.z_distance_m);
  return p;
}

Result<Packet> Enc(const FullState& m, std::uint8_t) {
  Packet p = Up(Port::kGenericCommander, 0);
  Writer w(p);
  w.u8(6);
  for (auto v : m.p_mm) w.i16(v);
  for (auto v : m.v_mm_s) w.i16(v);
  for (auto v : m.a_mm_s2) w.i16(v);
  w.u32(m.quat_compressed);
  for (auto v : m.omega_mrad_s) w.i16(v);
  return p;
}

Result<Packet> Enc(const Position& m, std::uint8_t) {
  if (!AllFinite({m.x_m, m.y_m, m.z_m, m.yaw_deg})) {
    return Error{ErrorCode::kNotFinite, "position: field not finite"};
  }
  Packet p = Up(Port::kGenericCommander, 0);
  Writer w(p);
  w.u8(7);
  w.f32(m.x_m);
  w.f32(m.y_m);
  w.f32(m.z_m);
  w.f32(m.yaw_deg);
  return p;
}

Result<Packet> Enc(const Manual& m, std::uint8_t) {
  if (!AllFinite({m.roll_deg, m.pitch_deg, m.yawrate_dps})) {
    return Error{ErrorCode::kNotFinite, "manual: field not finite"};
  }
  Packet p = Up(Port::kGenericCommander, 0);
  Writer w(p);
  w.u8(11);
  w.f32(m.roll_deg);
  w.f32(-m.pitch_deg);
  w.f32(m.yawrate_dps);
  w.u16(m.thrust);
  w.boolean(m.rate_mode);
  return p;
}

Result<Packet> Enc(const NotifySetpointStop& m, std::uint8_t) {
  Packet p = Up(Port::kGenericCommander, 1);
  Writer w(p);
  w.u8(0);
  w.u32(m.remain_valid_ms);
  return p;
}

Result<Packet> Enc(const Rpyt& m, std::uint8_t) {
  if (!AllFinite({m.roll_deg, m.pitch_deg, m.yawrate_dps})) {
    return Error{ErrorCode::kNotFinite, "rpyt: field not finite"};
  }
  Packet p = Up(Port::kCommander, 0);
  Writer w(p);
  w.f32(m.roll_deg);
  w.f32(-m.pitch_deg);
  w.f32(m.yawrate_dps);
  w.u16(m.thrust);
  return p;
}

// --- localization -----------------------------------------------------------

Result<Packet> Enc(const ExtPos& m, std::uint8_t) {
  if (!AllFinite({m.x_m, m.y_m, m.z_m})) {
    return Error{ErrorCode::kNotFinite, "extpos: field not finite"};
  }
  Packet p = Up(Port::kLocalization, 0);
  Writer w(p);
  w.f32(m.x_m);
  w.f32(m.y_m);
  w.f32(m.z_m);
  return p;
}

Result<Packet> Enc(const ExtPose& m, std::uint8_t) {
  if (!AllFinite({m.x_m, m.y_m, m.z_m, m.qx, m.qy, m.qz, m.qw})) {
    return Error{ErrorCode::kNotFinite, "extpose: field not finite"};
  }
  Packet p = Up(Port::kLocalization, 1);
  Writer w(p);
  w.u8(8);
  for (float v : {m.x_m, m.y_m, m.z_m, m.qx, m.qy, m.qz, m.qw}) w.f32(v);
  return p;
}

Result<Packet> Enc(const PackedExtPos& m, std::uint8_t) {
  if (m.items.empty()) return Error{ErrorCode::kTooShort, "packed_extpos: no items"};
  Packet p = Up(Port::kLocalization, 2);
  Writer w(p);
  for (const auto& item : m.items) {
    w.u8(item.id);
    w.i16(item.x_mm);
    w.i16(item.y_mm);
    w.i16(item.z_mm);
  }
  return p;
}

Result<Packet> Enc(const PackedExtPose& m, std::uint8_t) {
  if (m.items.empty()) return Error{ErrorCode::kTooShort, "packed_extpose: no items"};
  Packet p = Up(Port::kLocalization, 1);
  Writer w(p);
  w.u8(9);
  for (const auto& item : m.items) {
    w.u8(item.id);
    w.i16(item.x_mm);
    w.i16(item.y_mm);
    w.i16(item.z_mm);
    w.u32(item.quat_compressed);
  }
  return p;
}

// --- emergency stop, supervisor ----------------------------------------------

Result<Packet> SupervisorOrLocalization(std::uint8_t cmd, std::uint8_t proto) {
  Packet p = proto >= kProtoSupervisor ? Up(Port::kSupervisor, 1) : Up(Port::kLocalization, 1);
  Writer w(p);
  w.u8(cmd);  // the supervisor command and the localization type share 3 and 4
  return p;
}

Result<Packet> Enc(const EmergencyStop&, std::uint8_t proto) {
  return SupervisorOrLocalization(3, proto);
}

Result<Packet> Enc(const EmergencyStopWatchdog&, std::uint8_t proto) {
  return SupervisorOrLocalization(4, proto);
}

Result<Packet> Enc(const ArmingRequest& m, std::uint8_t proto) {
  if (proto < kProtoSupervisor) {
    return Error{ErrorCode::kUnsupportedProtocol, "arming_request: needs protocol >= 12"};
  }
  Packet p = Up(Port::kSupervisor, 1);
  Writer w(p);
  w.u8(1);
  w.boolean(m.arm);
  return p;
}

Result<Packet> Enc(const CrashRecoveryRequest&, std::uint8_t proto) {
  if (proto < kProtoSupervisor) {
    return Error{ErrorCode::kUnsupportedProtocol, "crash_recovery_request: needs protocol >= 12"};
  }
  Packet p = Up(Port::kSupervisor, 1);
  Writer w(p);
  w.u8(2);
  return p;
}

Result<Packet> Enc(const SupervisorStateRequest&, std::uint8_t proto) {
  if (proto < kProtoSupervisor) {
    return Error{ErrorCode::kUnsupportedProtocol, "read_bitfield: needs protocol >= 12"};
  }
  Packet p = Up(Port::kSupervisor, 0);
  Writer w(p);
  w.u8(0x0C);
  return p;
}

Result<Packet> Enc(const SupervisorState& m, std::uint8_t) {
  Packet p = Down(Port::kSupervisor, 0);
  Writer w(p);
  w.u8(0x8C);
  w.u16(m.bitfield);
  return p;
}

Result<Packet> Enc(const ArmingReply& m, std::uint8_t) {
  Packet p = Down(Port::kSupervisor, 1);
  Writer w(p);
  w.u8(0x81);
  w.boolean(m.success);
  w.boolean(m.is_armed);
  return p;
}

Result<Packet> Enc(const CrashRecoveryReply& m, std::uint8_t) {
  Packet p = Down(Port::kSupervisor, 1);
  Writer w(p);
  w.u8(0x82);
  w.boolean(m.success);
  w.boolean(m.recovered);
  return p;
}

// --- high-level commander ---------------------------------------------------

template <typename TakeoffOrLand>
Result<Packet> EncTakeoffLand(const TakeoffOrLand& m, std::uint8_t cmd, const char* not_finite) {
  if (!AllFinite({m.height_m, m.yaw_rad, m.duration_s})) {
    return Error{ErrorCode::kNotFinite, not_finite};
  }
  Packet p = Up(Port::kHighLevelCommander, 0);
  Writer w(p);
  w.u8(cmd);
  w.u8(m.group_mask);
  w.f32(m.height_m);
  w.f32(m.yaw_rad);
  w.boolean(m.use_current_yaw);
  w.f32(m.duration_s);
  return p;
}

Result<Packet> Enc(const Takeoff& m, std::uint8_t) {
  return EncTakeoffLand(m, kHlTakeoff2, "takeoff: field not finite");
}

Result<Packet> Enc(const Land& m, std::uint8_t) {
  return EncTakeoffLand(m, kHlLand2, "land: field not finite");
}

Result<Packet> Enc(const HlStop& m, std::uint8_t) {
  Packet p = Up(Port::kHighLevelCommander, 0);
  Writer w(p);
  w.u8(kHlStop);
  w.u8(m.group_mask);
  return p;
}

Result<Packet> Enc(const GoTo& m, std::uint8_t proto) {
  if (!AllFinite({m.x_m, m.y_m, m.z_m, m.yaw_rad, m.duration_s})) {
    return Error{ErrorCode::kNotFinite, "go_to: field not finite"};
  }
  const bool v2 = proto >= kProtoGoTo2;
  if (!v2 && m.linear) {
    // cflib only warns and drops the flag; a silent behaviour change is worse.
    return Error{ErrorCode::kUnsupportedProtocol, "go_to: linear needs protocol >= 8"};
  }
  Packet p = Up(Port::kHighLevelCommander, 0);
  Writer w(p);
  w.u8(v2 ? kHlGoTo2 : kHlGoTo);
  w.u8(m.group_mask);
  w.boolean(m.relative);
  if (v2) w.boolean(m.linear);
  for (float v : {m.x_m, m.y_m, m.z_m, m.yaw_rad, m.duration_s}) w.f32(v);
  return p;
}

Result<Packet> Enc(const StartTrajectory& m, std::uint8_t) {
  if (!std::isfinite(m.time_scale)) {
    return Error{ErrorCode::kNotFinite, "start_trajectory: time_scale not finite"};
  }
  Packet p = Up(Port::kHighLevelCommander, 0);
  Writer w(p);
  w.u8(kHlStartTrajectory2);
  w.u8(m.group_mask);
  w.boolean(m.relative_position);
  w.boolean(m.relative_yaw);
  w.boolean(m.reversed);
  w.u8(m.trajectory_id);
  w.f32(m.time_scale);
  return p;
}

Result<Packet> Enc(const DefineTrajectory& m, std::uint8_t) {
  Packet p = Up(Port::kHighLevelCommander, 0);
  Writer w(p);
  w.u8(kHlDefineTrajectory);
  w.u8(m.trajectory_id);
  w.u8(kTrajectoryLocationMem);
  w.u8(m.trajectory_type);
  w.u32(m.offset_bytes);
  w.u8(m.n_pieces);
  return p;
}

// --- log --------------------------------------------------------------------

Result<Packet> OneByte(Port port, std::uint8_t channel, std::uint8_t b, std::uint8_t proto) {
  if (proto < kProtoV2) return NeedsV2();
  Packet p = Up(port, channel);
  Writer w(p);
  w.u8(b);
  return p;
}

Result<Packet> CmdU16(Port port, std::uint8_t channel, std::uint8_t cmd, std::uint16_t v,
                      std::uint8_t proto) {
  if (proto < kProtoV2) return NeedsV2();
  Packet p = Up(port, channel);
  Writer w(p);
  w.u8(cmd);
  w.u16(v);
  return p;
}

Result<Packet> Enc(const LogTocInfoRequest&, std::uint8_t proto) {
  return OneByte(Port::kLog, 0, 3, proto);
}

Result<Packet> Enc(const LogTocItemRequest& m, std::uint8_t proto) {
  return CmdU16(Port::kLog, 0, 2, m.index, proto);
}

Result<Packet> Enc(const LogReset&, std::uint8_t proto) { return OneByte(Port::kLog, 1, 5, proto); }

template <typename CreateOrAppend>
Result<Packet> EncBlock(const CreateOrAppend& m, std::uint8_t cmd, std::uint8_t proto,
                        const char* bad_type) {
  if (proto < kProtoV2) return NeedsV2();
  Packet p = Up(Port::kLog, 1);
  Writer w(p);
  w.u8(cmd);
  w.u8(m.block_id);
  for (const auto& e : m.entries) {
    if (LogTypeSize(e.type & 0x0Fu) == 0) return Error{ErrorCode::kBadValue, bad_type};
    w.u8(e.type);
    w.u16(e.var_id);
  }
  return p;
}

Result<Packet> Enc(const LogCreateBlock& m, std::uint8_t proto) {
  return EncBlock(m, 6, proto, "log_create_block: entry type's low nibble is not a log type");
}

Result<Packet> Enc(const LogAppendBlock& m, std::uint8_t proto) {
  return EncBlock(m, 7, proto, "log_append_block: entry type's low nibble is not a log type");
}

Result<Packet> Enc(const LogStartBlock& m, std::uint8_t proto) {
  if (proto < kProtoV2) return NeedsV2();
  Packet p = Up(Port::kLog, 1);
  Writer w(p);
  w.u8(3);
  w.u8(m.block_id);
  w.u8(m.period_10ms);
  return p;
}

Result<Packet> Enc(const LogStopBlock& m, std::uint8_t proto) {
  if (proto < kProtoV2) return NeedsV2();
  Packet p = Up(Port::kLog, 1);
  Writer w(p);
  w.u8(4);
  w.u8(m.block_id);
  return p;
}

Result<Packet> Enc(const LogDeleteBlock& m, std::uint8_t proto) {
  if (proto < kProtoV2) return NeedsV2();
  Packet p = Up(Port::kLog, 1);
  Writer w(p);
  w.u8(2);
  w.u8(m.block_id);
  return p;
}

Result<Packet> Enc(const LogTocInfo& m, std::uint8_t) {
  Packet p = Down(Port::kLog, 0);
  Writer w(p);
  w.u8(3);
  w.u16(m.count);
  w.u32(m.crc);
  w.u8(m.max_blocks);
  w.u8(m.max_ops);
  return p;
}

template <typename TocItem>
Result<Packet> EncTocItem(const TocItem& m, Port port, std::uint8_t type, const char* too_long) {
  Packet p = Down(port, 0);
  Writer w(p);
  w.u8(2);
  w.u16(m.id);
  w.u8(type);
  w.cstr(m.group.view());
  w.cstr(m.name.view());
  return Checked(w, p, too_long);
}

Result<Packet> Enc(const LogTocItem& m, std::uint8_t) {
  if (LogTypeSize(m.type & 0x0Fu) == 0) {
    return Error{ErrorCode::kBadValue, "log_toc_item_reply: type's low nibble is not a log type"};
  }
  if (m.group.size() == 0 || m.name.size() == 0) {
    return Error{ErrorCode::kBadValue, "log_toc_item_reply: empty group or name"};
  }
  return EncTocItem(m, Port::kLog, m.type, "log_toc_item_reply: names longer than 24 bytes");
}

Result<Packet> Enc(const LogControlReply& m, std::uint8_t) {
  Packet p = Down(Port::kLog, 1);
  Writer w(p);
  w.u8(m.command);
  w.u8(m.block_id);
  w.u8(m.error_code);
  return p;
}

Result<Packet> Enc(const LogData& m, std::uint8_t) {
  if (m.timestamp_ms > 0xFFFFFFu) {
    return Error{ErrorCode::kOutOfRange, "log_data: timestamp_ms needs more than 24 bits"};
  }
  Packet p = Down(Port::kLog, 2);
  Writer w(p);
  w.u8(m.block_id);
  w.u24(m.timestamp_ms);
  w.bytes(m.values.data(), m.values.size());
  return p;
}

// --- param ------------------------------------------------------------------

bool IsValueSize(std::size_t n) { return n == 1 || n == 2 || n == 4 || n == 8; }

Result<Packet> Enc(const ParamTocInfoRequest&, std::uint8_t proto) {
  return OneByte(Port::kParam, 0, 3, proto);
}

Result<Packet> Enc(const ParamTocItemRequest& m, std::uint8_t proto) {
  return CmdU16(Port::kParam, 0, 2, m.index, proto);
}

Result<Packet> Enc(const ParamReadRequest& m, std::uint8_t proto) {
  if (proto < kProtoV2) return NeedsV2();
  Packet p = Up(Port::kParam, 1);
  Writer w(p);
  w.u16(m.id);
  return p;
}

Result<Packet> Enc(const ParamWriteRequest& m, std::uint8_t proto) {
  if (proto < kProtoV2) return NeedsV2();
  if (!IsValueSize(m.value.size())) {
    return Error{ErrorCode::kBadLength, "param_write: value must be 1, 2, 4 or 8 bytes"};
  }
  Packet p = Up(Port::kParam, 2);
  Writer w(p);
  w.u16(m.id);
  w.bytes(m.value.data(), m.value.size());
  return p;
}

Result<Packet> Enc(const ParamSetByName& m, std::uint8_t proto) {
  if (proto < kProtoV2) return NeedsV2();
  const auto type = static_cast<std::uint8_t>(m.type);
  const std::size_t size = ParamTypeSize(type);
  if (size == 0) return Error{ErrorCode::kBadValue, "param_set_by_name: not a param type"};
  if (m.value.size() != size) {
    return Error{ErrorCode::kBadLength, "param_set_by_name: value size does not match type"};
  }
  if (m.group.size() == 0 || m.name.size() == 0) {
    return Error{ErrorCode::kBadValue, "param_set_by_name: empty group or name"};
  }
  Packet p = Up(Port::kParam, 3);
  Writer w(p);
  w.u8(0);
  w.cstr(m.group.view());
  w.cstr(m.name.view());
  w.u8(type);
  w.bytes(m.value.data(), m.value.size());
  return Checked(w, p, "param_set_by_name: names and value longer than 30 bytes");
}

Result<Packet> Enc(const ParamTocInfo& m, std::uint8_t) {
  Packet p = Down(Port::kParam, 0);
  Writer w(p);
  w.u8(3);
  w.u16(m.count);
  w.u32(m.crc);
  return p;
}

Result<Packet> Enc(const ParamTocItem& m, std::uint8_t) {
  if (ParamTypeSize(m.metadata & 0x0Fu) == 0 || (m.metadata & 0x80u) != 0) {
    return Error{ErrorCode::kBadValue, "param_toc_item_reply: metadata is not a param type"};
  }
  if (m.group.size() == 0 || m.name.size() == 0) {
    return Error{ErrorCode::kBadValue, "param_toc_item_reply: empty group or name"};
  }
  return EncTocItem(m, Port::kParam, m.metadata,
                    "param_toc_item_reply: names longer than 24 bytes");
}

Result<Packet> Enc(const ParamReadReply& m, std::uint8_t) {
  if (m.status == 0 ? !IsValueSize(m.value.size()) : !m.value.empty()) {
    return Error{ErrorCode::kBadLength,
                 "param_read_reply: status 0 needs a 1/2/4/8-byte value, an errno none"};
  }
  Packet p = Down(Port::kParam, 1);
  Writer w(p);
  w.u16(m.id);
  w.u8(m.status);
  w.bytes(m.value.data(), m.value.size());
  return p;
}

Result<Packet> Enc(const ParamWriteReply& m, std::uint8_t) {
  if (!IsValueSize(m.value.size())) {
    return Error{ErrorCode::kBadLength, "param_write_reply: value must be 1, 2, 4 or 8 bytes"};
  }
  Packet p = Down(Port::kParam, 2);
  Writer w(p);
  w.u16(m.id);
  w.bytes(m.value.data(), m.value.size());
  return p;
}

Result<Packet> Enc(const ParamSetByNameReply& m, std::uint8_t) {
  if (m.group.size() == 0 || m.name.size() == 0) {
    return Error{ErrorCode::kBadValue, "param_set_by_name_reply: empty group or name"};
  }
  Packet p = Down(Port::kParam, 3);
  Writer w(p);
  w.u8(0);
  w.cstr(m.group.view());
  w.cstr(m.name.view());
  w.u8(m.error_code);
  return Checked(w, p, "param_set_by_name_reply: names longer than 26 bytes");
}

// --- platform, console, link ------------------------------------------------

Result<Packet> Enc(const ProtocolVersionRequest&, std::uint8_t) {
  Packet p = Up(Port::kPlatform, 1);
  Writer w(p);
  w.u8(0);
  return p;
}

// As the firmware answers (platformservice.c): the command byte, then the
// version as a 4-byte little-endian int, payload size 5.
Result<Packet> Enc(const ProtocolVersionReply& m, std::uint8_t) {
  Packet p = Down(Port::kPlatform, 1);
  Writer w(p);
  w.u8(0);
  w.u32(m.version);
  return p;
}

Result<Packet> Enc(const ConsoleText& m, std::uint8_t) {
  Packet p = Down(Port::kConsole, 0);
  Writer w(p);
  w.bytes(m.text.data(), m.text.size());
  return p;
}

Result<Packet> Enc(const NullPacket&, std::uint8_t) { return Up(Port::kLink, 3); }

Result<Packet> Enc(const SafelinkEnable& m, std::uint8_t) {
  Packet p = Up(Port::kLink, 3);
  Writer w(p);
  w.u8(0x05);
  w.boolean(m.enable);
  return p;
}

}  // namespace

Result<Packet> Encode(const Message& message, std::uint8_t protocol_version) {
  return std::visit([protocol_version](const auto& m) { return Enc(m, protocol_version); },
                    message);
}

}  // namespace sblimp::crtp
