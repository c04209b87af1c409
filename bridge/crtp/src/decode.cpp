// Packet -> Message. Dispatch on port, channel and the first byte; each
// layout checks its length before reading, then its field values.
// Uplink layouts (what cflib sends) must match exactly: whatever decodes
// re-encodes to the same bytes (crtp_fuzz checks it). Downlink replies are
// read as cflib reads them: their fields must all be there, and bytes after
// them are ignored where cflib ignores them (IgnoresTrailingBytes), because
// the firmware sends such bytes: its version reply is `00` and a 4-byte int.

#include <cmath>
#include <initializer_list>

#include "detail/wire.h"
#include "sblimp/crtp/codec.h"

namespace sblimp::crtp {

namespace {

using detail::Reader;

Error Err(ErrorCode code, const char* reason) { return Error{code, reason}; }

// Exact payload length of a fixed layout.
bool Size(const Packet& p, std::size_t n, Error* e, const char* short_reason,
          const char* long_reason) {
  if (p.size() < n) {
    *e = Err(ErrorCode::kTooShort, short_reason);
    return false;
  }
  if (p.size() > n) {
    *e = Err(ErrorCode::kTooLong, long_reason);
    return false;
  }
  return true;
}

#define SBLIMP_CRTP_SIZE(packet, n, what)                                         \
  do {                                                                            \
    Error size_error_;                                                            \
    if (!Size(packet, n, &size_error_, what ": payload too short for its layout", \
              what ": payload longer than its layout"))                           \
      return size_error_;                                                         \
  } while (0)

bool AllFinite(std::initializer_list<float> values) {
  for (float v : values) {
    if (!std::isfinite(v)) return false;
  }
  return true;
}

// A bool byte must be 0 or 1 (struct.pack('?') writes nothing else).
bool ReadBool(Reader& r, bool* out) {
  const std::uint8_t b = r.u8();
  if (b > 1) return false;
  *out = b == 1;
  return true;
}

// At least n payload bytes: a downlink reply whose fields are the first n
// bytes. cflib reads those and ignores whatever follows (platformservice.py
// reads data[1] of a 5-byte version reply; toc.py unpacks payload[:6]), so
// a longer reply from the firmware is taken; a shorter one is not.
#define SBLIMP_CRTP_AT_LEAST(packet, n, what)                                         \
  do {                                                                                \
    if ((packet).size() < (n))                                                        \
      return Err(ErrorCode::kTooShort, what ": payload too short for its layout");    \
  } while (0)

#define SBLIMP_CRTP_BOOL(reader, field, what)                                  \
  do {                                                                         \
    if (!ReadBool(reader, &(field)))                                           \
      return Err(ErrorCode::kBadValue, what ": bool byte is neither 0 nor 1"); \
  } while (0)

// Four floats after a type byte (velocity_world, zdistance, hover, position).
struct Four {
  float a, b, c, d;
};
Four ReadFour(Reader& r) {
  Four f{};
  f.a = r.f32();
  f.b = r.f32();
  f.c = r.f32();
  f.d = r.f32();
  return f;
}

// "group\0name\0" from pos to the end of the payload, then `tail` more bytes
// (set-by-name has type + value or errno after the names).
struct Names {
  Name group;
  Name name;
  std::size_t end = 0;  // index just past the second NUL
};
bool ReadNames(const Packet& p, std::size_t pos, Names* out) {
  std::size_t i = pos;
  std::size_t starts[2] = {0, 0};
  std::size_t lens[2] = {0, 0};
  for (int k = 0; k < 2; ++k) {
    starts[k] = i;
    while (i < p.size() && p[i] != 0) ++i;
    if (i >= p.size()) return false;  // no NUL before the end
    lens[k] = i - starts[k];
    ++i;  // past the NUL
  }
  auto view = [&p](std::size_t s, std::size_t n) {
    return std::string_view(reinterpret_cast<const char*>(p.data()) + s, n);
  };
  if (!Name::Make(view(starts[0], lens[0]), &out->group)) return false;
  if (!Name::Make(view(starts[1], lens[1]), &out->name)) return false;
  out->end = i;
  return true;
}

bool IsValueSize(std::size_t n) { return n == 1 || n == 2 || n == 4 || n == 8; }

void CopyBytes(const Packet& p, std::size_t from, ParamValue* v) {
  for (std::size_t i = from; i < p.size(); ++i) (void)v->push_back(p[i]);
}

// --- generic commander (port 7) ---------------------------------------------

Result<Message> DecodeGenericCommander(const Packet& p, Direction dir) {
  if (dir != Direction::kToCrazyflie) {
    return Err(ErrorCode::kUnsupportedPort,
               "generic commander: nothing travels from the Crazyflie");
  }
  if (p.empty()) return Err(ErrorCode::kTooShort, "generic commander: no type byte");
  Reader r(p, 1);
  const std::uint8_t type = p[0];
  if (p.channel() == 1) {
    if (type != 0) return Err(ErrorCode::kUnknownType, "generic commander meta: unknown type");
    SBLIMP_CRTP_SIZE(p, 5, "notify_stop");
    return Message{NotifySetpointStop{r.u32()}};
  }
  if (p.channel() != 0)
    return Err(ErrorCode::kUnknownChannel, "generic commander: channel not 0 or 1");
  switch (type) {
    case 0:
      SBLIMP_CRTP_SIZE(p, 1, "stop");
      return Message{Stop{}};
    case 1:
    case 8: {
      SBLIMP_CRTP_SIZE(p, 17, "velocity_world");
      const Four f = ReadFour(r);
      if (!AllFinite({f.a, f.b, f.c, f.d})) {
        return Err(ErrorCode::kNotFinite, "velocity_world: field not finite");
      }
      return Message{VelocityWorld{f.a, f.b, f.c, type == 1 ? -f.d : f.d}};
    }
    case 2:
    case 9: {
      SBLIMP_CRTP_SIZE(p, 17, "zdistance");
      const Four f = ReadFour(r);
      if (!AllFinite({f.a, f.b, f.c, f.d})) {
        return Err(ErrorCode::kNotFinite, "zdistance: field not finite");
      }
      return Message{ZDistance{f.a, f.b, f.c, f.d}};
    }
    case 5:
    case 10: {
      SBLIMP_CRTP_SIZE(p, 17, "hover");
      const Four f = ReadFour(r);
      if (!AllFinite({f.a, f.b, f.c, f.d})) {
        return Err(ErrorCode::kNotFinite, "hover: field not finite");
      }
      return Message{Hover{f.a, f.b, type == 5 ? -f.c : f.c, f.d}};
    }
    case 6: {
      SBLIMP_CRTP_SIZE(p, 29, "full_state");
      FullState m;
      for (auto& v : m.p_mm) v = r.i16();
      for (auto& v : m.v_mm_s) v = r.i16();
      for (auto& v : m.a_mm_s2) v = r.i16();
      m.quat_compressed = r.u32();
      for (auto& v : m.omega_mrad_s) v = r.i16();
      return Message{m};
    }
    case 7: {
      SBLIMP_CRTP_SIZE(p, 17, "position");
      const Four f = ReadFour(r);
      if (!AllFinite({f.a, f.b, f.c, f.d})) {
        return Err(ErrorCode::kNotFinite, "position: field not finite");
      }
      return Message{Position{f.a, f.b, f.c, f.d}};
    }
    case 11: {
      SBLIMP_CRTP_SIZE(p, 16, "manual");
      Manual m;
      m.roll_deg = r.f32();
      m.pitch_deg = -r.f32();
      m.yawrate_dps = r.f32();
      m.thrust = r.u16();
      SBLIMP_CRTP_BOOL(r, m.rate_mode, "manual");
      if (!AllFinite({m.roll_deg, m.pitch_deg, m.yawrate_dps})) {
        return Err(ErrorCode::kNotFinite, "manual: field not finite");
      }
      return Message{m};
    }
    default:
      return Err(ErrorCode::kUnknownType,
                 "generic commander: unknown setpoint type (cppm 3 and althold 4 not decoded)");
  }
}

// --- legacy commander (port 3) ----------------------------------------------

Result<Message> DecodeCommander(const Packet& p, Direction dir) {
  if (dir != Direction::kToCrazyflie) {
    return Err(ErrorCode::kUnsupportedPort, "rpyt: nothing travels from the Crazyflie");
  }
  if (p.channel() != 0) return Err(ErrorCode::kUnknownChannel, "rpyt: channel not 0");
  SBLIMP_CRTP_SIZE(p, 14, "rpyt");
  Reader r(p);
  Rpyt m;
  m.roll_deg = r.f32();
  m.pitch_deg = -r.f32();
  m.yawrate_dps = r.f32();
  m.thrust = r.u16();
  if (!AllFinite({m.roll_deg, m.pitch_deg, m.yawrate_dps})) {
    return Err(ErrorCode::kNotFinite, "rpyt: field not finite");
  }
  return Message{m};
}

// --- localization (port 6) --------------------------------------------------

Result<Message> DecodeLocalization(const Packet& p, Direction dir) {
  if (dir != Direction::kToCrazyflie) {
    return Err(ErrorCode::kUnsupportedPort,
               "localization: replies from the Crazyflie (range reports) are not decoded");
  }
  Reader r(p);
  switch (p.channel()) {
    case 0: {
      SBLIMP_CRTP_SIZE(p, 12, "extpos");
      ExtPos m;
      m.x_m = r.f32();
      m.y_m = r.f32();
      m.z_m = r.f32();
      if (!AllFinite({m.x_m, m.y_m, m.z_m})) {
        return Err(ErrorCode::kNotFinite, "extpos: field not finite");
      }
      return Message{m};
    }
    case 1: {
      if (p.empty()) return Err(ErrorCode::kTooShort, "localization generic: no type byte");
      const std::uint8_t type = r.u8();
      switch (type) {
        case 3:
          SBLIMP_CRTP_SIZE(p, 1, "emergency_stop (localization)");
          return Message{EmergencyStop{}};
        case 4:
          SBLIMP_CRTP_SIZE(p, 1, "emergency_stop_watchdog (localization)");
          return Message{EmergencyStopWatchdog{}};
        case 8: {
          SBLIMP_CRTP_SIZE(p, 29, "extpose");
          ExtPose m;
          m.x_m = r.f32();
          m.y_m = r.f32();
          m.z_m = r.f32();
          m.qx = r.f32();
          m.qy = r.f32();
          m.qz = r.f32();
          m.qw = r.f32();
          if (!AllFinite({m.x_m, m.y_m, m.z_m, m.qx, m.qy, m.qz, m.qw})) {
            return Err(ErrorCode::kNotFinite, "extpose: field not finite");
          }
          return Message{m};
        }
        case 9: {
          constexpr std::size_t kItem = 11;
          const std::size_t body = p.size() - 1;
          if (body == 0) return Err(ErrorCode::kTooShort, "packed_extpose: no items");
          if (body % kItem != 0) {
            return Err(ErrorCode::kBadLength,
                       "packed_extpose: not a whole number of 11-byte items");
          }
          // 30 payload bytes hold at most 2 items, so the count always fits.
          PackedExtPose m;
          for (std::size_t k = 0; k < body / kItem; ++k) {
            PackedPoseItem item;
            item.id = r.u8();
            item.x_mm = r.i16();
            item.y_mm = r.i16();
            item.z_mm = r.i16();
            item.quat_compressed = r.u32();
            (void)m.items.push_back(item);
          }
          return Message{m};
        }
        default:
          return Err(ErrorCode::kUnknownType, "localization generic: unknown type");
      }
    }
    case 2: {
      constexpr std::size_t kItem = 7;
      if (p.empty()) return Err(ErrorCode::kTooShort, "packed_extpos: no items");
      if (p.size() % kItem != 0) {
        return Err(ErrorCode::kBadLength, "packed_extpos: not a whole number of 7-byte items");
      }
      PackedExtPos m;  // 30 bytes hold at most 4 items
      for (std::size_t k = 0; k < p.size() / kItem; ++k) {
        PackedPositionItem item;
        item.id = r.u8();
        item.x_mm = r.i16();
        item.y_mm = r.i16();
        item.z_mm = r.i16();
        (void)m.items.push_back(item);
      }
      return Message{m};
    }
    default:
      return Err(ErrorCode::kUnknownChannel, "localization: channel 3 not used");
  }
}

// --- high-level commander (port 8) ------------------------------------------

template <typename TakeoffOrLand>
Result<Message> DecodeTakeoffLand(const Packet& p, const char* bad_bool, const char* not_finite) {
  Reader r(p, 1);
  TakeoffOrLand m;
  m.group_mask = r.u8();
  m.height_m = r.f32();
  m.yaw_rad = r.f32();
  if (!ReadBool(r, &m.use_current_yaw)) return Err(ErrorCode::kBadValue, bad_bool);
  m.duration_s = r.f32();
  if (!AllFinite({m.height_m, m.yaw_rad, m.duration_s})) {
    return Err(ErrorCode::kNotFinite, not_finite);
  }
  return Message{m};
}

Result<Message> DecodeHighLevel(const Packet& p, Direction dir) {
  if (dir != Direction::kToCrazyflie) {
    return Err(ErrorCode::kUnsupportedPort,
               "high-level commander: nothing travels from the Crazyflie");
  }
  if (p.channel() != 0)
    return Err(ErrorCode::kUnknownChannel, "high-level commander: channel not 0");
  if (p.empty()) return Err(ErrorCode::kTooShort, "high-level commander: no command byte");
  Reader r(p, 1);
  switch (p[0]) {
    case 3:
      SBLIMP_CRTP_SIZE(p, 2, "hl_stop");
      return Message{HlStop{r.u8()}};
    case 4:
    case 12: {
      const bool v2 = p[0] == 12;
      SBLIMP_CRTP_SIZE(p, v2 ? 24u : 23u, "go_to");
      GoTo m;
      m.group_mask = r.u8();
      SBLIMP_CRTP_BOOL(r, m.relative, "go_to");
      if (v2) SBLIMP_CRTP_BOOL(r, m.linear, "go_to");
      m.x_m = r.f32();
      m.y_m = r.f32();
      m.z_m = r.f32();
      m.yaw_rad = r.f32();
      m.duration_s = r.f32();
      if (!AllFinite({m.x_m, m.y_m, m.z_m, m.yaw_rad, m.duration_s})) {
        return Err(ErrorCode::kNotFinite, "go_to: field not finite");
      }
      return Message{m};
    }
    case 6: {
      SBLIMP_CRTP_SIZE(p, 9, "define_trajectory");
      DefineTrajectory m;
      m.trajectory_id = r.u8();
      if (r.u8() != 1)
        return Err(ErrorCode::kBadValue, "define_trajectory: location is not 1 (memory)");
      m.trajectory_type = r.u8();
      m.offset_bytes = r.u32();
      m.n_pieces = r.u8();
      return Message{m};
    }
    case 7:
      SBLIMP_CRTP_SIZE(p, 15, "takeoff");
      return DecodeTakeoffLand<Takeoff>(p, "takeoff: bool byte is neither 0 nor 1",
                                        "takeoff: field not finite");
    case 8:
      SBLIMP_CRTP_SIZE(p, 15, "land");
      return DecodeTakeoffLand<Land>(p, "land: bool byte is neither 0 nor 1",
                                     "land: field not finite");
    case 13: {
      SBLIMP_CRTP_SIZE(p, 10, "start_trajectory");
      StartTrajectory m;
      m.group_mask = r.u8();
      SBLIMP_CRTP_BOOL(r, m.relative_position, "start_trajectory");
      SBLIMP_CRTP_BOOL(r, m.relative_yaw, "start_trajectory");
      SBLIMP_CRTP_BOOL(r, m.reversed, "start_trajectory");
      m.trajectory_id = r.u8();
      m.time_scale = r.f32();
      if (!std::isfinite(m.time_scale)) {
        return Err(ErrorCode::kNotFinite, "start_trajectory: time_scale not finite");
      }
      return Message{m};
    }
    default:
      return Err(
          ErrorCode::kUnknownType,
          "high-level commander: unknown command (legacy 1, 2, 5 and spiral 11 not decoded)");
  }
}

// --- supervisor (port 9) ----------------------------------------------------

Result<Message> DecodeSupervisor(const Packet& p, Direction dir) {
  if (p.channel() > 1) return Err(ErrorCode::kUnknownChannel, "supervisor: channel not 0 or 1");
  if (p.empty()) return Err(ErrorCode::kTooShort, "supervisor: no command byte");
  Reader r(p, 1);
  const std::uint8_t cmd = p[0];
  if (dir == Direction::kToCrazyflie) {
    if (p.channel() == 0) {
      if (cmd != 0x0C) {
        return Err(ErrorCode::kUnknownType,
                   "supervisor info: only the bitfield request (0x0C) is decoded");
      }
      SBLIMP_CRTP_SIZE(p, 1, "read_bitfield");
      return Message{SupervisorStateRequest{}};
    }
    switch (cmd) {
      case 1: {
        SBLIMP_CRTP_SIZE(p, 2, "arming_request");
        ArmingRequest m;
        SBLIMP_CRTP_BOOL(r, m.arm, "arming_request");
        return Message{m};
      }
      case 2:
        SBLIMP_CRTP_SIZE(p, 1, "crash_recovery_request");
        return Message{CrashRecoveryRequest{}};
      case 3:
        SBLIMP_CRTP_SIZE(p, 1, "emergency_stop");
        return Message{EmergencyStop{}};
      case 4:
        SBLIMP_CRTP_SIZE(p, 1, "emergency_stop_watchdog");
        return Message{EmergencyStopWatchdog{}};
      default:
        return Err(ErrorCode::kUnknownType, "supervisor command: unknown command");
    }
  }
  if (p.channel() == 0) {
    if (cmd != 0x8C) {
      return Err(ErrorCode::kUnknownType,
                 "supervisor info reply: only the bitfield (0x8C) is decoded");
    }
    SBLIMP_CRTP_AT_LEAST(p, 3, "supervisor_state");
    return Message{SupervisorState{r.u16()}};
  }
  switch (cmd) {
    case 0x81: {
      SBLIMP_CRTP_AT_LEAST(p, 3, "arming_reply");
      ArmingReply m;
      SBLIMP_CRTP_BOOL(r, m.success, "arming_reply");
      SBLIMP_CRTP_BOOL(r, m.is_armed, "arming_reply");
      return Message{m};
    }
    case 0x82: {
      SBLIMP_CRTP_AT_LEAST(p, 3, "crash_recovery_reply");
      CrashRecoveryReply m;
      SBLIMP_CRTP_BOOL(r, m.success, "crash_recovery_reply");
      SBLIMP_CRTP_BOOL(r, m.recovered, "crash_recovery_reply");
      return Message{m};
    }
    default:
      return Err(ErrorCode::kUnknownType, "supervisor command reply: unknown command");
  }
}

// --- log (port 5) -----------------------------------------------------------

template <typename CreateOrAppend>
Result<Message> DecodeBlock(const Packet& p, const char* short_reason, const char* bad_multiple,
                            const char* bad_type) {
  if (p.size() < 2) return Err(ErrorCode::kTooShort, short_reason);
  if ((p.size() - 2) % 3 != 0) return Err(ErrorCode::kBadLength, bad_multiple);
  Reader r(p, 1);
  CreateOrAppend m;
  m.block_id = r.u8();
  const std::size_t n = (p.size() - 2) / 3;  // <= 9 in 30 bytes
  for (std::size_t k = 0; k < n; ++k) {
    LogBlockEntry e;
    e.type = r.u8();
    e.var_id = r.u16();
    if (LogTypeSize(e.type & 0x0Fu) == 0) return Err(ErrorCode::kBadValue, bad_type);
    (void)m.entries.push_back(e);
  }
  return Message{m};
}

// Log port, to the Crazyflie: TOC requests (channel 0), block control (1).
Result<Message> DecodeLogUplink(const Packet& p) {
  const std::uint8_t ch = p.channel();
  Reader r(p, 1);
  if (ch == 2)
    return Err(ErrorCode::kUnknownChannel, "log: data channel 2 only travels from the Crazyflie");
  if (p.empty()) return Err(ErrorCode::kTooShort, "log: no command byte");
  const std::uint8_t cmd = p[0];
  if (ch == 0) {
    if (cmd == 3) {
      SBLIMP_CRTP_SIZE(p, 1, "log_toc_info");
      return Message{LogTocInfoRequest{}};
    }
    if (cmd == 2) {
      SBLIMP_CRTP_SIZE(p, 3, "log_toc_item");
      return Message{LogTocItemRequest{r.u16()}};
    }
    return Err(ErrorCode::kUnknownType,
               "log toc: unknown command (V1 commands 0 and 1 not decoded)");
  }
  switch (cmd) {
    case 2:
      SBLIMP_CRTP_SIZE(p, 2, "log_delete_block");
      return Message{LogDeleteBlock{r.u8()}};
    case 3: {
      SBLIMP_CRTP_SIZE(p, 3, "log_start_block");
      LogStartBlock m;
      m.block_id = r.u8();
      m.period_10ms = r.u8();
      return Message{m};
    }
    case 4:
      SBLIMP_CRTP_SIZE(p, 2, "log_stop_block");
      return Message{LogStopBlock{r.u8()}};
    case 5:
      SBLIMP_CRTP_SIZE(p, 1, "log_reset");
      return Message{LogReset{}};
    case 6:
      return DecodeBlock<LogCreateBlock>(
          p, "log_create_block: no block id", "log_create_block: entries are not 3 bytes each",
          "log_create_block: entry type's low nibble is not a log type");
    case 7:
      return DecodeBlock<LogAppendBlock>(
          p, "log_append_block: no block id", "log_append_block: entries are not 3 bytes each",
          "log_append_block: entry type's low nibble is not a log type");
    default:
      return Err(ErrorCode::kUnknownType,
                 "log control: unknown command (V1 0/1 and start V2 8 not decoded)");
  }
}

// Log port, from the Crazyflie, TOC channel 0: info and item replies.
Result<Message> DecodeLogTocReply(const Packet& p, std::uint8_t cmd) {
  Reader r(p, 1);
  if (cmd == 3) {
    if (p.size() < 9)
      return Err(ErrorCode::kTooShort, "log_toc_info_reply: bad TOC reply, under 9 bytes");
    LogTocInfo m;
    m.count = r.u16();
    m.crc = r.u32();
    m.max_blocks = r.u8();
    m.max_ops = r.u8();
    return Message{m};
  }
  if (cmd == 2) {
    if (p.size() == 1) {
      return Err(ErrorCode::kTocIndexOutOfRange,
                 "log_toc_item_reply: the Crazyflie has no item at that index");
    }
    if (p.size() < 8)
      return Err(ErrorCode::kTooShort, "log_toc_item_reply: bad TOC reply, too short");
    LogTocItem m;
    m.id = r.u16();
    m.type = r.u8();
    if (LogTypeSize(m.type & 0x0Fu) == 0) {
      return Err(ErrorCode::kBadToc, "log_toc_item_reply: bad TOC reply, type is not a log type");
    }
    Names names;
    if (!ReadNames(p, 4, &names)) {
      return Err(ErrorCode::kBadToc,
                 "log_toc_item_reply: bad TOC reply, group and name not two NUL-terminated "
                 "printable names");
    }
    // Bytes after the name's NUL are ignored, as cflib's LogTocElement does
    // (it splits on NUL and keeps the first two strings).
    m.group = names.group;
    m.name = names.name;
    return Message{m};
  }
  return Err(ErrorCode::kUnknownType, "log toc reply: unknown command");
}

// Log port, from the Crazyflie: TOC replies (0), control replies (1), data (2).
Result<Message> DecodeLogDownlink(const Packet& p) {
  const std::uint8_t ch = p.channel();
  Reader r(p, 1);
  if (ch == 2) {
    if (p.size() < 4) return Err(ErrorCode::kTooShort, "log_data: no block id and timestamp");
    Reader d(p);
    LogData m;
    m.block_id = d.u8();
    m.timestamp_ms = d.u24();
    for (std::size_t i = 4; i < p.size(); ++i) (void)m.values.push_back(p[i]);
    return Message{m};
  }
  if (p.empty()) return Err(ErrorCode::kTooShort, "log: no command byte");
  const std::uint8_t cmd = p[0];
  if (ch == 1) {
    if (cmd < 2 || cmd > 8)
      return Err(ErrorCode::kUnknownType, "log_control_reply: unknown command");
    SBLIMP_CRTP_AT_LEAST(p, 3, "log_control_reply");
    LogControlReply m;
    m.command = cmd;
    m.block_id = r.u8();
    m.error_code = r.u8();
    return Message{m};
  }
  return DecodeLogTocReply(p, cmd);
}

Result<Message> DecodeLog(const Packet& p, Direction dir) {
  if (p.channel() == 3) return Err(ErrorCode::kUnknownChannel, "log: channel 3 not used");
  return dir == Direction::kToCrazyflie ? DecodeLogUplink(p) : DecodeLogDownlink(p);
}

// --- param (port 2) ---------------------------------------------------------

// Param port, to the Crazyflie, misc channel 3: set by name.
Result<Message> DecodeParamSetByName(const Packet& p) {
  if (p.empty()) return Err(ErrorCode::kTooShort, "param misc: no command byte");
  if (p[0] != 0) {
    return Err(ErrorCode::kUnknownType, "param misc: only set-by-name (0) is decoded");
  }
  Names names;
  if (!ReadNames(p, 1, &names)) {
    return Err(ErrorCode::kBadValue,
               "param_set_by_name: group and name not two NUL-terminated printable names");
  }
  if (names.end >= p.size())
    return Err(ErrorCode::kTooShort, "param_set_by_name: no type byte");
  const std::uint8_t type = p[names.end];
  const std::size_t size = ParamTypeSize(type);
  if (size == 0)
    return Err(ErrorCode::kBadValue, "param_set_by_name: type is not a param type");
  const std::size_t need = names.end + 1 + size;
  if (p.size() < need)
    return Err(ErrorCode::kTooShort, "param_set_by_name: value shorter than its type");
  if (p.size() > need)
    return Err(ErrorCode::kTooLong, "param_set_by_name: bytes after the value");
  ParamSetByName m;
  m.group = names.group;
  m.name = names.name;
  m.type = static_cast<ParamType>(type);
  CopyBytes(p, names.end + 1, &m.value);
  return Message{m};
}

// Param port, to the Crazyflie: TOC (0), read (1), write (2), misc (3).
Result<Message> DecodeParamUplink(const Packet& p) {
  const std::uint8_t ch = p.channel();
  Reader r(p);
  switch (ch) {
    case 0: {
      if (p.empty()) return Err(ErrorCode::kTooShort, "param toc: no command byte");
      r.u8();
      if (p[0] == 3) {
        SBLIMP_CRTP_SIZE(p, 1, "param_toc_info");
        return Message{ParamTocInfoRequest{}};
      }
      if (p[0] == 2) {
        SBLIMP_CRTP_SIZE(p, 3, "param_toc_item");
        return Message{ParamTocItemRequest{r.u16()}};
      }
      return Err(ErrorCode::kUnknownType,
                 "param toc: unknown command (V1 commands 0 and 1 not decoded)");
    }
    case 1:
      SBLIMP_CRTP_SIZE(p, 2, "param_read");
      return Message{ParamReadRequest{r.u16()}};
    case 2: {
      if (p.size() < 3) return Err(ErrorCode::kTooShort, "param_write: no value");
      if (!IsValueSize(p.size() - 2)) {
        return Err(ErrorCode::kBadLength, "param_write: value not 1, 2, 4 or 8 bytes");
      }
      ParamWriteRequest m;
      m.id = r.u16();
      CopyBytes(p, 2, &m.value);
      return Message{m};
    }
    default: return DecodeParamSetByName(p);
  }
}

// Param port, from the Crazyflie, TOC channel 0: info and item replies.
Result<Message> DecodeParamTocReply(const Packet& p) {
  Reader r(p);
  if (p.empty()) return Err(ErrorCode::kTooShort, "param toc reply: no command byte");
  r.u8();
  if (p[0] == 3) {
    if (p.size() < 7) {
      return Err(ErrorCode::kTooShort,
                 "param_toc_info_reply: bad TOC reply, under 7 bytes");
    }
    ParamTocInfo m;
    m.count = r.u16();
    m.crc = r.u32();
    return Message{m};
  }
  if (p[0] == 2) {
    if (p.size() == 1) {
      return Err(ErrorCode::kTocIndexOutOfRange,
                 "param_toc_item_reply: the Crazyflie has no item at that index");
    }
    if (p.size() < 8)
      return Err(ErrorCode::kTooShort, "param_toc_item_reply: bad TOC reply, too short");
    ParamTocItem m;
    m.id = r.u16();
    m.metadata = r.u8();
    if (ParamTypeSize(m.metadata & 0x0Fu) == 0 || (m.metadata & 0x80u) != 0) {
      return Err(ErrorCode::kBadToc,
                 "param_toc_item_reply: bad TOC reply, metadata is not a param type");
    }
    Names names;
    if (!ReadNames(p, 4, &names)) {
      return Err(ErrorCode::kBadToc,
                 "param_toc_item_reply: bad TOC reply, group and name not two NUL-terminated "
                 "printable names");
    }
    // Bytes after the name's NUL are ignored (cflib's ParamTocElement).
    m.group = names.group;
    m.name = names.name;
    return Message{m};
  }
  return Err(ErrorCode::kUnknownType, "param toc reply: unknown command");
}

// Param port, from the Crazyflie: TOC (0), read (1), write (2), misc (3) replies.
Result<Message> DecodeParamDownlink(const Packet& p) {
  const std::uint8_t ch = p.channel();
  Reader r(p);
  switch (ch) {
    case 0: return DecodeParamTocReply(p);
    case 1: {
      if (p.size() < 3) return Err(ErrorCode::kTooShort, "param_read_reply: no status byte");
      ParamReadReply m;
      m.id = r.u16();
      m.status = r.u8();
      if (m.status != 0) {
        if (p.size() != 3)
          return Err(ErrorCode::kTooLong, "param_read_reply: error reply carries a value");
      } else if (!IsValueSize(p.size() - 3)) {
        return Err(p.size() == 3 ? ErrorCode::kTooShort : ErrorCode::kBadLength,
                   "param_read_reply: value not 1, 2, 4 or 8 bytes");
      }
      CopyBytes(p, 3, &m.value);
      return Message{m};
    }
    case 2: {
      if (p.size() < 3) return Err(ErrorCode::kTooShort, "param_write_reply: no value");
      if (!IsValueSize(p.size() - 2)) {
        return Err(ErrorCode::kBadLength, "param_write_reply: value not 1, 2, 4 or 8 bytes");
      }
      ParamWriteReply m;
      m.id = r.u16();
      CopyBytes(p, 2, &m.value);
      return Message{m};
    }
    default: {
      if (p.empty()) return Err(ErrorCode::kTooShort, "param misc reply: no command byte");
      if (p[0] != 0) {
        return Err(ErrorCode::kUnknownType, "param misc reply: only set-by-name (0) is decoded");
      }
      Names names;
      if (!ReadNames(p, 1, &names)) {
        return Err(
            ErrorCode::kBadValue,
            "param_set_by_name_reply: group and name not two NUL-terminated printable names");
      }
      if (names.end >= p.size()) {
        return Err(ErrorCode::kTooShort,
                   "param_set_by_name_reply: no errno byte after the names");
      }
      ParamSetByNameReply m;
      m.group = names.group;
      m.name = names.name;
      m.error_code = p[names.end];
      return Message{m};
    }
  }
}

Result<Message> DecodeParam(const Packet& p, Direction dir) {
  return dir == Direction::kToCrazyflie ? DecodeParamUplink(p) : DecodeParamDownlink(p);
}

// --- platform, console, link -------------------------------------------------

Result<Message> DecodePlatform(const Packet& p, Direction dir) {
  if (p.channel() != 1) {
    return Err(ErrorCode::kUnknownChannel, "platform: only the version channel (1) is decoded");
  }
  if (p.empty()) return Err(ErrorCode::kTooShort, "platform version: no command byte");
  if (p[0] != 0) {
    return Err(ErrorCode::kUnknownType,
               "platform version: only the protocol version (0) is decoded");
  }
  if (dir == Direction::kToCrazyflie) {
    SBLIMP_CRTP_SIZE(p, 1, "protocol_version");
    return Message{ProtocolVersionRequest{}};
  }
  // The firmware writes an int (4 bytes LE) after the command byte, payload
  // size 5 (platformservice.c); cflib reads data[1] only.
  SBLIMP_CRTP_AT_LEAST(p, 2, "protocol_version_reply");
  return Message{ProtocolVersionReply{p[1]}};
}

Result<Message> DecodeConsole(const Packet& p, Direction dir) {
  if (dir != Direction::kFromCrazyflie) {
    return Err(ErrorCode::kUnsupportedPort, "console: nothing travels to the Crazyflie");
  }
  if (p.channel() != 0) return Err(ErrorCode::kUnknownChannel, "console: channel not 0");
  ConsoleText m;
  for (std::size_t i = 0; i < p.size(); ++i) (void)m.text.push_back(p[i]);
  return Message{m};
}

Result<Message> DecodeLink(const Packet& p) {
  if (!p.is_null()) {
    return Err(ErrorCode::kUnknownChannel, "link: only the null channel (3) is decoded");
  }
  if (p.empty()) return Message{NullPacket{}};
  if (p[0] != 0x05) return Err(ErrorCode::kUnknownType, "null packet: unknown radio side channel");
  SBLIMP_CRTP_SIZE(p, 2, "safelink");
  if (p[1] > 1) return Err(ErrorCode::kBadValue, "safelink: bool byte is neither 0 nor 1");
  return Message{SafelinkEnable{p[1] == 1}};
}

}  // namespace

Result<Message> Decode(const Packet& packet, Direction direction) {
  switch (packet.port_number()) {
    case static_cast<std::uint8_t>(Port::kConsole):
      return DecodeConsole(packet, direction);
    case static_cast<std::uint8_t>(Port::kParam):
      return DecodeParam(packet, direction);
    case static_cast<std::uint8_t>(Port::kCommander):
      return DecodeCommander(packet, direction);
    case static_cast<std::uint8_t>(Port::kMem):
      return Err(ErrorCode::kUnsupportedPort, "mem: port 4 is not decoded");
    case static_cast<std::uint8_t>(Port::kLog):
      return DecodeLog(packet, direction);
    case static_cast<std::uint8_t>(Port::kLocalization):
      return DecodeLocalization(packet, direction);
    case static_cast<std::uint8_t>(Port::kGenericCommander):
      return DecodeGenericCommander(packet, direction);
    case static_cast<std::uint8_t>(Port::kHighLevelCommander):
      return DecodeHighLevel(packet, direction);
    case static_cast<std::uint8_t>(Port::kSupervisor):
      return DecodeSupervisor(packet, direction);
    case static_cast<std::uint8_t>(Port::kPlatform):
      return DecodePlatform(packet, direction);
    case static_cast<std::uint8_t>(Port::kLink):
      return DecodeLink(packet);
    default:
      return Err(ErrorCode::kUnknownPort, "port is not assigned (1, 10, 11, 12, 14)");
  }
}

}  // namespace sblimp::crtp
