// Hex, one-line descriptions and command-line parsing for the CRTP codec.

#include "sblimp/crtp/text.h"

#include <cfloat>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <map>
#include <system_error>
#include <type_traits>
#include <variant>

#include "sblimp/crtp/quantize.h"

namespace sblimp::crtp {

namespace {

constexpr char kHexLower[] = "0123456789abcdef";
constexpr char kHexUpper[] = "0123456789ABCDEF";

void AppendHex(std::string& s, std::uint8_t b, const char* digits) {
  s.push_back(digits[b >> 4]);
  s.push_back(digits[b & 0x0F]);
}

int HexDigit(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

// Hex digits to bytes; separators ' ', ':', '-' allowed between bytes.
bool ParseHexBytes(std::string_view s, std::vector<std::uint8_t>* out, std::string* error) {
  if (s.size() >= 2 && s[0] == '0' && (s[1] == 'x' || s[1] == 'X')) s.remove_prefix(2);
  int pending = -1;
  for (char c : s) {
    if (c == ' ' || c == ':' || c == '-') {
      if (pending >= 0) {
        *error = "odd number of hex digits before a separator";
        return false;
      }
      continue;
    }
    const int d = HexDigit(c);
    if (d < 0) {
      *error = std::string("'") + c + "' is not a hex digit";
      return false;
    }
    if (pending < 0) {
      pending = d;
    } else {
      out->push_back(static_cast<std::uint8_t>(pending * 16 + d));
      pending = -1;
    }
  }
  if (pending >= 0) {
    *error = "odd number of hex digits";
    return false;
  }
  return true;
}

std::string FloatText(double v) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}
std::string FloatText(float v) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

// --- Describe ---------------------------------------------------------------

class Line {
 public:
  explicit Line(const char* kind) : s_(kind) {}
  Line& f(const char* name, float v) { return put(name, FloatText(v)); }
  Line& u(const char* name, std::uint64_t v) { return put(name, std::to_string(v)); }
  Line& i(const char* name, std::int64_t v) { return put(name, std::to_string(v)); }
  Line& b(const char* name, bool v) { return put(name, v ? "true" : "false"); }
  Line& x(const char* name, std::uint64_t v, int digits) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "0x%0*llx", digits, static_cast<unsigned long long>(v));
    return put(name, buf);
  }
  Line& str(const char* name, std::string_view v) { return put(name, std::string(v)); }
  Line& hex(const char* name, const std::uint8_t* data, std::size_t n) {
    std::string h;
    for (std::size_t k = 0; k < n; ++k) AppendHex(h, data[k], kHexLower);
    return put(name, h.empty() ? "-" : h);
  }
  Line& arr(const char* name, const std::array<std::int16_t, 3>& a) {
    return put(name, "[" + std::to_string(a[0]) + "," + std::to_string(a[1]) + "," +
                         std::to_string(a[2]) + "]");
  }
  Line& quat(const char* name, std::uint32_t compressed) {
    const auto q = DecompressQuaternion(compressed);
    std::string v = "[";
    for (std::size_t k = 0; k < 4; ++k) {
      if (k) v += ",";
      v += FloatText(static_cast<float>(q[k]));
    }
    return put(name, v + "]");
  }
  Line& raw(const std::string& text) {
    s_ += " " + text;
    return *this;
  }
  std::string done() { return std::move(s_); }

 private:
  Line& put(const char* name, const std::string& v) {
    s_ += " ";
    s_ += name;
    s_ += "=";
    s_ += v;
    return *this;
  }
  std::string s_;
};

void Fields(Line&, const Stop&) {}
void Fields(Line& l, const VelocityWorld& m) {
  l.f("vx_m_s", m.vx_m_s)
      .f("vy_m_s", m.vy_m_s)
      .f("vz_m_s", m.vz_m_s)
      .f("yawrate_dps", m.yawrate_dps);
}
void Fields(Line& l, const ZDistance& m) {
  l.f("roll_deg", m.roll_deg)
      .f("pitch_deg", m.pitch_deg)
      .f("yawrate_dps", m.yawrate_dps)
      .f("z_m", m.z_m);
}
void Fields(Line& l, const Hover& m) {
  l.f("vx_m_s", m.vx_m_s)
      .f("vy_m_s", m.vy_m_s)
      .f("yawrate_dps", m.yawrate_dps)
      .f("z_distance_m", m.z_distance_m);
}
void Fields(Line& l, const FullState& m) {
  l.arr("p_mm", m.p_mm).arr("v_mm_s", m.v_mm_s).arr("a_mm_s2", m.a_mm_s2);
  l.x("quat_compressed", m.quat_compressed, 8).quat("q_xyzw", m.quat_compressed);
  l.arr("omega_mrad_s", m.omega_mrad_s);
}
void Fields(Line& l, const Position& m) {
  l.f("x_m", m.x_m).f("y_m", m.y_m).f("z_m", m.z_m).f("yaw_deg", m.yaw_deg);
}
void Fields(Line& l, const Manual& m) {
  l.f("roll_deg", m.roll_deg).f("pitch_deg", m.pitch_deg).f("yawrate_dps", m.yawrate_dps);
  l.u("thrust", m.thrust).b("rate_mode", m.rate_mode);
}
void Fields(Line& l, const NotifySetpointStop& m) { l.u("remain_valid_ms", m.remain_valid_ms); }
void Fields(Line& l, const Rpyt& m) {
  l.f("roll_deg", m.roll_deg)
      .f("pitch_deg", m.pitch_deg)
      .f("yawrate_dps", m.yawrate_dps)
      .u("thrust", m.thrust);
}
void Fields(Line& l, const ExtPos& m) { l.f("x_m", m.x_m).f("y_m", m.y_m).f("z_m", m.z_m); }
void Fields(Line& l, const ExtPose& m) {
  l.f("x_m", m.x_m).f("y_m", m.y_m).f("z_m", m.z_m);
  l.f("qx", m.qx).f("qy", m.qy).f("qz", m.qz).f("qw", m.qw);
}
void Fields(Line& l, const PackedExtPos& m) {
  for (const auto& it : m.items) {
    l.raw("{id=" + std::to_string(it.id) + " x_mm=" + std::to_string(it.x_mm) +
          " y_mm=" + std::to_string(it.y_mm) + " z_mm=" + std::to_string(it.z_mm) + "}");
  }
}
void Fields(Line& l, const PackedExtPose& m) {
  for (const auto& it : m.items) {
    Line item("{");
    item.u("id", it.id).i("x_mm", it.x_mm).i("y_mm", it.y_mm).i("z_mm", it.z_mm);
    item.x("quat_compressed", it.quat_compressed, 8).quat("q_xyzw", it.quat_compressed);
    std::string s = item.done();
    s.erase(1, 1);  // "{ id=" -> "{id="
    l.raw(s + "}");
  }
}
void Fields(Line&, const EmergencyStop&) {}
void Fields(Line&, const EmergencyStopWatchdog&) {}
void Fields(Line& l, const ArmingRequest& m) { l.b("arm", m.arm); }
void Fields(Line&, const CrashRecoveryRequest&) {}
void Fields(Line&, const SupervisorStateRequest&) {}
void Fields(Line& l, const SupervisorState& m) {
  static const char* const kBits[] = {"can_be_armed",     "is_armed",           "is_auto_armed",
                                      "can_fly",          "is_flying",          "is_tumbled",
                                      "is_locked",        "is_crashed",         "hl_control_active",
                                      "hl_traj_finished", "hl_control_disabled"};
  l.x("bitfield", m.bitfield, 4);
  std::string set;
  for (unsigned k = 0; k < 11; ++k) {
    if (m.bitfield & (1u << k)) set += std::string(set.empty() ? "" : ",") + kBits[k];
  }
  l.str("states", set.empty() ? "-" : set);
}
void Fields(Line& l, const ArmingReply& m) { l.b("success", m.success).b("is_armed", m.is_armed); }
void Fields(Line& l, const CrashRecoveryReply& m) {
  l.b("success", m.success).b("recovered", m.recovered);
}
template <typename TakeoffOrLand>
void TakeoffLandFields(Line& l, const TakeoffOrLand& m) {
  l.u("group_mask", m.group_mask).f("height_m", m.height_m).f("yaw_rad", m.yaw_rad);
  l.b("use_current_yaw", m.use_current_yaw).f("duration_s", m.duration_s);
}
void Fields(Line& l, const Takeoff& m) { TakeoffLandFields(l, m); }
void Fields(Line& l, const Land& m) { TakeoffLandFields(l, m); }
void Fields(Line& l, const HlStop& m) { l.u("group_mask", m.group_mask); }
void Fields(Line& l, const GoTo& m) {
  l.u("group_mask", m.group_mask).b("relative", m.relative).b("linear", m.linear);
  l.f("x_m", m.x_m)
      .f("y_m", m.y_m)
      .f("z_m", m.z_m)
      .f("yaw_rad", m.yaw_rad)
      .f("duration_s", m.duration_s);
}
void Fields(Line& l, const StartTrajectory& m) {
  l.u("group_mask", m.group_mask).b("relative_position", m.relative_position);
  l.b("relative_yaw", m.relative_yaw).b("reversed", m.reversed);
  l.u("trajectory_id", m.trajectory_id).f("time_scale", m.time_scale);
}
void Fields(Line& l, const DefineTrajectory& m) {
  l.u("trajectory_id", m.trajectory_id).u("trajectory_type", m.trajectory_type);
  l.u("offset_bytes", m.offset_bytes).u("n_pieces", m.n_pieces);
}
void Fields(Line&, const LogTocInfoRequest&) {}
void Fields(Line& l, const LogTocItemRequest& m) { l.u("index", m.index); }
void Fields(Line&, const LogReset&) {}
template <typename Block>
void BlockFields(Line& l, const Block& m) {
  l.u("block_id", m.block_id);
  for (const auto& e : m.entries) {
    char buf[40];
    std::snprintf(buf, sizeof buf, "{type=0x%02x var_id=%u}", e.type,
                  static_cast<unsigned>(e.var_id));
    l.raw(buf);
  }
}
void Fields(Line& l, const LogCreateBlock& m) { BlockFields(l, m); }
void Fields(Line& l, const LogAppendBlock& m) { BlockFields(l, m); }
void Fields(Line& l, const LogStartBlock& m) {
  l.u("block_id", m.block_id).u("period_10ms", m.period_10ms);
}
void Fields(Line& l, const LogStopBlock& m) { l.u("block_id", m.block_id); }
void Fields(Line& l, const LogDeleteBlock& m) { l.u("block_id", m.block_id); }
void Fields(Line& l, const LogTocInfo& m) {
  l.u("count", m.count).x("crc", m.crc, 8).u("max_blocks", m.max_blocks).u("max_ops", m.max_ops);
}
void Fields(Line& l, const LogTocItem& m) {
  l.u("id", m.id).x("type", m.type, 2).str("group", m.group.view()).str("name", m.name.view());
}
void Fields(Line& l, const LogControlReply& m) {
  l.u("command", m.command).u("block_id", m.block_id).u("errno", m.error_code);
}
void Fields(Line& l, const LogData& m) {
  l.u("block_id", m.block_id)
      .u("timestamp_ms", m.timestamp_ms)
      .hex("values", m.values.data(), m.values.size());
}
void Fields(Line&, const ParamTocInfoRequest&) {}
void Fields(Line& l, const ParamTocItemRequest& m) { l.u("index", m.index); }
void Fields(Line& l, const ParamReadRequest& m) { l.u("id", m.id); }
void Fields(Line& l, const ParamWriteRequest& m) {
  l.u("id", m.id).hex("value", m.value.data(), m.value.size());
}
const char* ParamTypeName(ParamType t) {
  switch (t) {
    case ParamType::kInt8:
      return "int8";
    case ParamType::kInt16:
      return "int16";
    case ParamType::kInt32:
      return "int32";
    case ParamType::kInt64:
      return "int64";
    case ParamType::kFp16:
      return "fp16";
    case ParamType::kFloat:
      return "float";
    case ParamType::kDouble:
      return "double";
    case ParamType::kUint8:
      return "uint8";
    case ParamType::kUint16:
      return "uint16";
    case ParamType::kUint32:
      return "uint32";
    case ParamType::kUint64:
      return "uint64";
  }
  return "?";
}
std::string TypedValue(ParamType t, const ParamValue& v) {
  if (t == ParamType::kFloat || t == ParamType::kDouble) {
    const auto d = ParamAsFloat(t, v);
    if (!d) return "?";
    return t == ParamType::kFloat ? FloatText(static_cast<float>(*d)) : FloatText(*d);
  }
  if (t == ParamType::kUint64) {
    const auto u = ParamAsUint(t, v);
    return u ? std::to_string(*u) : "?";
  }
  const auto i = ParamAsInt(t, v);
  return i ? std::to_string(*i) : "?";
}
void Fields(Line& l, const ParamSetByName& m) {
  l.str("group", m.group.view()).str("name", m.name.view()).str("type", ParamTypeName(m.type));
  l.str("value", TypedValue(m.type, m.value));
}
void Fields(Line& l, const ParamTocInfo& m) { l.u("count", m.count).x("crc", m.crc, 8); }
void Fields(Line& l, const ParamTocItem& m) {
  l.u("id", m.id).x("metadata", m.metadata, 2);
  const auto nibble = static_cast<std::uint8_t>(m.metadata & 0x0Fu);
  l.str("type", ParamTypeSize(nibble) ? ParamTypeName(static_cast<ParamType>(nibble)) : "?");
  l.b("read_only", (m.metadata & kParamReadOnly) != 0);
  l.str("group", m.group.view()).str("name", m.name.view());
}
void Fields(Line& l, const ParamReadReply& m) {
  l.u("id", m.id).u("status", m.status).hex("value", m.value.data(), m.value.size());
}
void Fields(Line& l, const ParamWriteReply& m) {
  l.u("id", m.id).hex("value", m.value.data(), m.value.size());
}
void Fields(Line& l, const ParamSetByNameReply& m) {
  l.str("group", m.group.view()).str("name", m.name.view()).u("errno", m.error_code);
}
void Fields(Line&, const ProtocolVersionRequest&) {}
void Fields(Line& l, const ProtocolVersionReply& m) { l.u("version", m.version); }
void Fields(Line& l, const ConsoleText& m) {
  std::string t;
  for (std::uint8_t c : m.text) {
    if (c >= 0x20 && c < 0x7F && c != '\\') {
      t.push_back(static_cast<char>(c));
    } else {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02x", c);
      t += buf;
    }
  }
  l.str("text", "\"" + t + "\"");
}
void Fields(Line&, const NullPacket&) {}
void Fields(Line& l, const SafelinkEnable& m) { l.b("enable", m.enable); }

// --- ParseCommand -----------------------------------------------------------

// Decimal or 0x-prefixed hex, at most max.
bool ParseUintWord(std::string_view s, std::uint64_t max, std::uint64_t* out) {
  int base = 10;
  if (s.size() > 2 && s[0] == '0' && (s[1] == 'x' || s[1] == 'X')) {
    s.remove_prefix(2);
    base = 16;
  }
  std::uint64_t v = 0;
  const auto r = std::from_chars(s.data(), s.data() + s.size(), v, base);
  if (s.empty() || r.ec != std::errc() || r.ptr != s.data() + s.size() || v > max) return false;
  *out = v;
  return true;
}

// Reads command-line words for one kind; the first failure wins.
class Args {
 public:
  Args(std::string_view kind, const std::vector<std::string>& words) : kind_(kind), words_(words) {}

  std::size_t size() const { return words_.size(); }
  bool has(std::size_t i) const { return i < words_.size(); }
  bool ok() const { return error_.empty(); }
  const std::string& error() const { return error_; }
  void fail(const std::string& why) {
    if (error_.empty()) error_ = std::string(kind_) + ": " + why;
  }

  /// Argument count within [lo, hi]; synopsis for the message.
  bool count(std::size_t lo, std::size_t hi, const char* synopsis) {
    if (words_.size() < lo || words_.size() > hi) {
      std::string want =
          lo == hi ? std::to_string(lo) : std::to_string(lo) + " to " + std::to_string(hi);
      fail("expected " + want + " argument" + (hi == 1 ? "" : "s") + " (" + synopsis + "), got " +
           std::to_string(words_.size()));
      return false;
    }
    return true;
  }

  double d(std::size_t i) {
    if (!has(i)) return 0;
    const std::string& w = words_[i];
    double v = 0;
    const char* first = w.data();
    const char* last = w.data() + w.size();
    if (!w.empty() && *first == '+') ++first;  // from_chars rejects a leading '+'
    const auto r = std::from_chars(first, last, v);
    if (r.ec != std::errc() || r.ptr != last || w.empty()) {
      fail("argument " + std::to_string(i + 1) + " '" + w + "' is not a number");
      return 0;
    }
    return v;
  }
  float f(std::size_t i) {
    const double v = d(i);
    if (std::isfinite(v) && std::fabs(v) > static_cast<double>(FLT_MAX)) {
      fail("argument " + std::to_string(i + 1) + " '" + words_[i] + "' is beyond float32 range");
      return 0;
    }
    return static_cast<float>(v);  // round to nearest, as struct.pack('<f')
  }
  std::uint64_t uint(std::size_t i, std::uint64_t max) {
    if (!has(i)) return 0;
    std::uint64_t v = 0;
    if (!ParseUintWord(words_[i], max, &v)) {
      fail("argument " + std::to_string(i + 1) + " '" + words_[i] + "' is not an integer in 0.." +
           std::to_string(max));
      return 0;
    }
    return v;
  }
  std::uint8_t u8(std::size_t i) { return static_cast<std::uint8_t>(uint(i, 0xFF)); }
  std::uint16_t u16(std::size_t i) { return static_cast<std::uint16_t>(uint(i, 0xFFFF)); }
  std::uint32_t u32(std::size_t i) { return static_cast<std::uint32_t>(uint(i, 0xFFFFFFFFu)); }
  bool boolean(std::size_t i) {
    if (!has(i)) return false;
    const std::string& w = words_[i];
    if (w == "1" || w == "true" || w == "True") return true;
    if (w == "0" || w == "false" || w == "False") return false;
    fail("argument " + std::to_string(i + 1) + " '" + w + "' is not a bool (0, 1, true, false)");
    return false;
  }
  const std::string& word(std::size_t i) const { return words_[i]; }
  /// Records a codec error.
  void codec(const Error& e) { fail(FormatError(e)); }

 private:
  std::string_view kind_;
  const std::vector<std::string>& words_;
  std::string error_;
};

Parsed<Message> Done(Args& a, Message m) {
  Parsed<Message> out;
  if (a.ok()) {
    out.value = std::move(m);
  } else {
    out.error = a.error();
  }
  return out;
}

bool ParseParamType(std::string_view s, ParamType* out) {
  static const std::pair<const char*, ParamType> kNames[] = {
      {"int8", ParamType::kInt8},     {"int16", ParamType::kInt16},
      {"int32", ParamType::kInt32},   {"int64", ParamType::kInt64},
      {"float", ParamType::kFloat},   {"double", ParamType::kDouble},
      {"uint8", ParamType::kUint8},   {"uint16", ParamType::kUint16},
      {"uint32", ParamType::kUint32}, {"uint64", ParamType::kUint64},
  };
  if (s.size() > 2 && s.substr(s.size() - 2) == "_t") s.remove_suffix(2);  // cflib's C names
  for (const auto& [name, type] : kNames) {
    if (s == name) {
      *out = type;
      return true;
    }
  }
  return false;
}

ParamValue ParseParamValue(Args& a, ParamType type, std::size_t i) {
  Result<ParamValue> v = ParamValue{};
  if (type == ParamType::kFloat || type == ParamType::kDouble) {
    const double d = a.d(i);
    if (!a.ok()) return {};
    if (!std::isfinite(d)) {
      a.fail("argument " + std::to_string(i + 1) + " is not finite");
      return {};
    }
    v = MakeParamFloat(type, d);
  } else if (type == ParamType::kUint64) {
    v = MakeParamUint(type, a.uint(i, std::numeric_limits<std::uint64_t>::max()));
  } else {
    const std::string& w = a.word(i);
    std::int64_t n = 0;
    const auto r = std::from_chars(w.data(), w.data() + w.size(), n);
    if (r.ec != std::errc() || r.ptr != w.data() + w.size() || w.empty()) {
      a.fail("argument " + std::to_string(i + 1) + " '" + w + "' is not an integer");
      return {};
    }
    v = MakeParamInt(type, n);
  }
  if (!a.ok()) return {};
  if (!v) {
    a.codec(v.error());
    return {};
  }
  return *v;
}

bool ParseLogType(std::string_view s, std::uint8_t* nibble) {
  static const std::pair<const char*, std::uint8_t> kNames[] = {
      {"uint8", 1}, {"uint16", 2}, {"uint32", 3}, {"int8", 4},
      {"int16", 5}, {"int32", 6},  {"float", 7},  {"fp16", 8},
  };
  if (s.size() > 2 && s.substr(s.size() - 2) == "_t") s.remove_suffix(2);
  for (const auto& [name, n] : kNames) {
    if (s == name) {
      *nibble = n;
      return true;
    }
  }
  return false;
}

template <typename Block>
Parsed<Message> ParseBlock(Args& a, const char* synopsis) {
  Block m;
  if (a.count(1, 1 + kMaxLogEntriesPerPacket, synopsis)) {
    m.block_id = a.u8(0);
    for (std::size_t i = 1; i < a.size() && a.ok(); ++i) {
      const std::string& w = a.word(i);
      const auto colon = w.find(':');
      if (colon == std::string::npos) {
        a.fail("argument " + std::to_string(i + 1) + " '" + w + "' is not TYPE:VAR_ID");
        break;
      }
      const std::string type = w.substr(0, colon);
      LogBlockEntry e;
      std::uint8_t nibble = 0;
      if (ParseLogType(type, &nibble)) {
        e.type = static_cast<std::uint8_t>(nibble | (nibble << 4));  // fetch as stored, like cflib
      } else {
        std::uint64_t raw = 0;
        if (!ParseUintWord(type, 0xFF, &raw)) {
          a.fail("argument " + std::to_string(i + 1) + " '" + w +
                 "': type is not uint8..int32, float, fp16 or a byte like 0x77");
          break;
        }
        e.type = static_cast<std::uint8_t>(raw);
      }
      std::uint64_t id = 0;
      if (!ParseUintWord(std::string_view(w).substr(colon + 1), 0xFFFF, &id)) {
        a.fail("argument " + std::to_string(i + 1) + " '" + w + "': VAR_ID is not 0..65535");
        break;
      }
      e.var_id = static_cast<std::uint16_t>(id);
      (void)m.entries.push_back(e);
    }
  }
  return Done(a, m);
}

template <typename TakeoffOrLand>
Parsed<Message> ParseTakeoffLand(Args& a, const char* synopsis) {
  TakeoffOrLand m;
  if (a.count(2, 4, synopsis)) {
    m.height_m = a.f(0);
    m.duration_s = a.f(1);
    if (a.has(2)) m.group_mask = a.u8(2);
    if (a.has(3)) {
      if (a.word(3) == "current" || a.word(3) == "None") {
        m.use_current_yaw = true;  // cflib: yaw=None -> target 0, useCurrentYaw True
      } else {
        m.yaw_rad = a.f(3);
      }
    }
  }
  return Done(a, m);
}

using Parser = std::function<Parsed<Message>(Args&)>;

struct Entry {
  CommandSpec spec;
  Parser parse;
};

using Add = std::function<void(const char* kind, const char* synopsis, const char* help, Parser)>;

// The generic and legacy commanders' setpoints.
void AddCommanderEntries(const Add& add) {
  add("stop", "", "generic commander stop: motors off", [](Args& a) {
    a.count(0, 0, "none");
    return Done(a, Stop{});
  });
  add("velocity_world", "VX_M_S VY_M_S VZ_M_S YAWRATE_DPS",
      "world-frame velocity and yaw rate (send_velocity_world_setpoint)", [](Args& a) {
        VelocityWorld m;
        if (a.count(4, 4, "VX_M_S VY_M_S VZ_M_S YAWRATE_DPS")) {
          m = VelocityWorld{a.f(0), a.f(1), a.f(2), a.f(3)};
        }
        return Done(a, m);
      });
  add("zdistance", "ROLL_DEG PITCH_DEG YAWRATE_DPS ZDISTANCE_M",
      "attitude, yaw rate and absolute height (send_zdistance_setpoint)", [](Args& a) {
        ZDistance m;
        if (a.count(4, 4, "ROLL_DEG PITCH_DEG YAWRATE_DPS ZDISTANCE_M")) {
          m = ZDistance{a.f(0), a.f(1), a.f(2), a.f(3)};
        }
        return Done(a, m);
      });
  add("hover", "VX_M_S VY_M_S YAWRATE_DPS ZDISTANCE_M",
      "body-frame velocity, yaw rate, height (send_hover_setpoint)", [](Args& a) {
        Hover m;
        if (a.count(4, 4, "VX_M_S VY_M_S YAWRATE_DPS ZDISTANCE_M")) {
          m = Hover{a.f(0), a.f(1), a.f(2), a.f(3)};
        }
        return Done(a, m);
      });
  add("position", "X_M Y_M Z_M YAW_DEG", "absolute position and yaw (send_position_setpoint)",
      [](Args& a) {
        Position m;
        if (a.count(4, 4, "X_M Y_M Z_M YAW_DEG")) m = Position{a.f(0), a.f(1), a.f(2), a.f(3)};
        return Done(a, m);
      });
  add("full_state",
      "X_M Y_M Z_M VX VY VZ AX AY AZ QX QY QZ QW ROLLRATE PITCHRATE YAWRATE (m, m/s, m/s^2, "
      "rad/s)",
      "full state, quantized as cflib does (send_full_state_setpoint)", [](Args& a) {
        FullState m;
        if (a.count(16, 16, "X Y Z VX VY VZ AX AY AZ QX QY QZ QW ROLLRATE PITCHRATE YAWRATE")) {
          FullStateSi si;
          for (std::size_t k = 0; k < 3; ++k) {
            si.p_m[k] = a.d(k);
            si.v_m_s[k] = a.d(3 + k);
            si.a_m_s2[k] = a.d(6 + k);
            si.omega_rad_s[k] = a.d(13 + k);
          }
          for (std::size_t k = 0; k < 4; ++k) si.q_xyzw[k] = a.d(9 + k);
          if (a.ok()) {
            const auto fs = MakeFullState(si);
            if (fs) {
              m = *fs;
            } else {
              a.codec(fs.error());
            }
          }
        }
        return Done(a, m);
      });
  add("manual", "ROLL_DEG PITCH_DEG YAWRATE_DPS THRUST [RATE_MODE]",
      "manual setpoint, raw 16-bit thrust (type 11)", [](Args& a) {
        Manual m;
        if (a.count(4, 5, "ROLL_DEG PITCH_DEG YAWRATE_DPS THRUST [RATE_MODE]")) {
          m.roll_deg = a.f(0);
          m.pitch_deg = a.f(1);
          m.yawrate_dps = a.f(2);
          m.thrust = a.u16(3);
          if (a.has(4)) m.rate_mode = a.boolean(4);
        }
        return Done(a, m);
      });
  add("notify_stop", "[REMAIN_VALID_MS]",
      "hand control back to the high-level commander (send_notify_setpoint_stop)", [](Args& a) {
        NotifySetpointStop m;
        if (a.count(0, 1, "[REMAIN_VALID_MS]") && a.has(0)) m.remain_valid_ms = a.u32(0);
        return Done(a, m);
      });
  add("rpyt", "ROLL_DEG PITCH_DEG YAWRATE_DPS THRUST",
      "legacy roll/pitch/yaw-rate/thrust, port 3 (send_setpoint)", [](Args& a) {
        Rpyt m;
        if (a.count(4, 4, "ROLL_DEG PITCH_DEG YAWRATE_DPS THRUST")) {
          m.roll_deg = a.f(0);
          m.pitch_deg = a.f(1);
          m.yawrate_dps = a.f(2);
          m.thrust = a.u16(3);
        }
        return Done(a, m);
      });
}

// Localization: external position and pose, single and packed.
void AddLocalizationEntries(const Add& add) {
  add("extpos", "X_M Y_M Z_M", "external position (send_extpos)", [](Args& a) {
    ExtPos m;
    if (a.count(3, 3, "X_M Y_M Z_M")) m = ExtPos{a.f(0), a.f(1), a.f(2)};
    return Done(a, m);
  });
  add("extpose", "X_M Y_M Z_M QX QY QZ QW", "external pose (send_extpose)", [](Args& a) {
    ExtPose m;
    if (a.count(7, 7, "X_M Y_M Z_M QX QY QZ QW")) {
      m = ExtPose{a.f(0), a.f(1), a.f(2), a.f(3), a.f(4), a.f(5), a.f(6)};
    }
    return Done(a, m);
  });
  add("packed_extpos", "ID X_M Y_M Z_M [ID X_M Y_M Z_M]... (1-4 vehicles)",
      "packed positions for a broadcast, mm", [](Args& a) {
        PackedExtPos m;
        if (a.size() == 0 || a.size() % 4 != 0 || a.size() > 16) {
          a.fail("expected 4, 8, 12 or 16 arguments (ID X_M Y_M Z_M per vehicle), got " +
                 std::to_string(a.size()));
        }
        for (std::size_t k = 0; a.ok() && k + 3 < a.size(); k += 4) {
          const std::uint8_t id = a.u8(k);
          const double x = a.d(k + 1), y = a.d(k + 2), z = a.d(k + 3);
          if (!a.ok()) break;
          const auto item = MakePackedPositionItem(id, x, y, z);
          if (!item) {
            a.codec(item.error());
            break;
          }
          (void)m.items.push_back(*item);
        }
        return Done(a, m);
      });
  add("packed_extpose", "ID X_M Y_M Z_M QX QY QZ QW [...] (1-2 vehicles)",
      "packed poses for a broadcast, mm and compressed quaternion", [](Args& a) {
        PackedExtPose m;
        if (a.size() != 8 && a.size() != 16) {
          a.fail("expected 8 or 16 arguments (ID X_M Y_M Z_M QX QY QZ QW per vehicle), got " +
                 std::to_string(a.size()));
        }
        for (std::size_t k = 0; a.ok() && k + 7 < a.size(); k += 8) {
          const std::uint8_t id = a.u8(k);
          double v[7];
          for (std::size_t j = 0; j < 7; ++j) v[j] = a.d(k + 1 + j);
          if (!a.ok()) break;
          const auto item = MakePackedPoseItem(id, v[0], v[1], v[2], v[3], v[4], v[5], v[6]);
          if (!item) {
            a.codec(item.error());
            break;
          }
          (void)m.items.push_back(*item);
        }
        return Done(a, m);
      });
}

// Emergency stop, its watchdog, arming and the supervisor.
void AddSupervisorEntries(const Add& add) {
  add("emergency_stop", "", "motors off and locked (supervisor at protocol >= 12)", [](Args& a) {
    a.count(0, 0, "none");
    return Done(a, EmergencyStop{});
  });
  add("emergency_stop_watchdog", "", "feed the emergency-stop watchdog (every < 1000 ms)",
      [](Args& a) {
        a.count(0, 0, "none");
        return Done(a, EmergencyStopWatchdog{});
      });
  add("arming_request", "ARM", "arm (1) or disarm (0) (send_arming_request)", [](Args& a) {
    ArmingRequest m;
    if (a.count(1, 1, "ARM")) m.arm = a.boolean(0);
    return Done(a, m);
  });
  add("crash_recovery_request", "", "recover after a crash (send_crash_recovery_request)",
      [](Args& a) {
        a.count(0, 0, "none");
        return Done(a, CrashRecoveryRequest{});
      });
  add("read_bitfield", "", "ask for the supervisor state bitfield", [](Args& a) {
    a.count(0, 0, "none");
    return Done(a, SupervisorStateRequest{});
  });
}

// The high-level commander.
void AddHighLevelEntries(const Add& add) {
  add("takeoff", "HEIGHT_M DURATION_S [GROUP_MASK] [YAW_RAD|current]",
      "high-level take-off (takeoff)", [](Args& a) {
        return ParseTakeoffLand<Takeoff>(a, "HEIGHT_M DURATION_S [GROUP_MASK] [YAW_RAD|current]");
      });
  add("land", "HEIGHT_M DURATION_S [GROUP_MASK] [YAW_RAD|current]", "high-level landing (land)",
      [](Args& a) {
        return ParseTakeoffLand<Land>(a, "HEIGHT_M DURATION_S [GROUP_MASK] [YAW_RAD|current]");
      });
  add("hl_stop", "[GROUP_MASK]", "high-level stop: motors off (stop)", [](Args& a) {
    HlStop m;
    if (a.count(0, 1, "[GROUP_MASK]") && a.has(0)) m.group_mask = a.u8(0);
    return Done(a, m);
  });
  add("go_to", "X_M Y_M Z_M YAW_RAD DURATION_S [RELATIVE] [LINEAR] [GROUP_MASK]",
      "high-level go-to (go_to)", [](Args& a) {
        GoTo m;
        if (a.count(5, 8, "X_M Y_M Z_M YAW_RAD DURATION_S [RELATIVE] [LINEAR] [GROUP_MASK]")) {
          m.x_m = a.f(0);
          m.y_m = a.f(1);
          m.z_m = a.f(2);
          m.yaw_rad = a.f(3);
          m.duration_s = a.f(4);
          if (a.has(5)) m.relative = a.boolean(5);
          if (a.has(6)) m.linear = a.boolean(6);
          if (a.has(7)) m.group_mask = a.u8(7);
        }
        return Done(a, m);
      });
  add("start_trajectory",
      "TRAJECTORY_ID [TIME_SCALE] [RELATIVE_POSITION] [RELATIVE_YAW] [REVERSED] [GROUP_MASK]",
      "run a defined trajectory (start_trajectory)", [](Args& a) {
        StartTrajectory m;
        if (a.count(1, 6,
                    "TRAJECTORY_ID [TIME_SCALE] [RELATIVE_POSITION] [RELATIVE_YAW] "
                    "[REVERSED] [GROUP_MASK]")) {
          m.trajectory_id = a.u8(0);
          if (a.has(1)) m.time_scale = a.f(1);
          if (a.has(2)) m.relative_position = a.boolean(2);
          if (a.has(3)) m.relative_yaw = a.boolean(3);
          if (a.has(4)) m.reversed = a.boolean(4);
          if (a.has(5)) m.group_mask = a.u8(5);
        }
        return Done(a, m);
      });
  add("define_trajectory", "TRAJECTORY_ID OFFSET_BYTES N_PIECES [TYPE]",
      "define an uploaded trajectory (define_trajectory)", [](Args& a) {
        DefineTrajectory m;
        if (a.count(3, 4, "TRAJECTORY_ID OFFSET_BYTES N_PIECES [TYPE]")) {
          m.trajectory_id = a.u8(0);
          m.offset_bytes = a.u32(1);
          m.n_pieces = a.u8(2);
          if (a.has(3)) m.trajectory_type = a.u8(3);
        }
        return Done(a, m);
      });
}

// The log port: TOC and blocks.
void AddLogEntries(const Add& add) {
  add("log_toc_info", "", "log TOC info request", [](Args& a) {
    a.count(0, 0, "none");
    return Done(a, LogTocInfoRequest{});
  });
  add("log_toc_item", "INDEX", "log TOC item request", [](Args& a) {
    LogTocItemRequest m;
    if (a.count(1, 1, "INDEX")) m.index = a.u16(0);
    return Done(a, m);
  });
  add("log_reset", "", "delete every log block", [](Args& a) {
    a.count(0, 0, "none");
    return Done(a, LogReset{});
  });
  add("log_create_block", "BLOCK_ID TYPE:VAR_ID... (TYPE uint8..int32, float, fp16 or 0x77)",
      "create a log block (LogConfig.create)",
      [](Args& a) { return ParseBlock<LogCreateBlock>(a, "BLOCK_ID TYPE:VAR_ID..."); });
  add("log_append_block", "BLOCK_ID TYPE:VAR_ID...", "append variables to a log block",
      [](Args& a) { return ParseBlock<LogAppendBlock>(a, "BLOCK_ID TYPE:VAR_ID..."); });
  add("log_start_block", "BLOCK_ID PERIOD_MS", "start a log block (sent as int(ms / 10))",
      [](Args& a) {
        LogStartBlock m;
        if (a.count(2, 2, "BLOCK_ID PERIOD_MS")) {
          m.block_id = a.u8(0);
          const double ms = a.d(1);
          const double period = std::trunc(ms / 10.0);  // cflib: int(period_in_ms / 10)
          if (a.ok() && !(period > 0 && period < 255)) {
            a.fail("PERIOD_MS must give 1..254 tens of ms (10..2549 ms), got '" + a.word(1) +
                   "'");
          }
          if (a.ok()) m.period_10ms = static_cast<std::uint8_t>(period);
        }
        return Done(a, m);
      });
  add("log_stop_block", "BLOCK_ID", "stop a log block", [](Args& a) {
    LogStopBlock m;
    if (a.count(1, 1, "BLOCK_ID")) m.block_id = a.u8(0);
    return Done(a, m);
  });
  add("log_delete_block", "BLOCK_ID", "delete a log block", [](Args& a) {
    LogDeleteBlock m;
    if (a.count(1, 1, "BLOCK_ID")) m.block_id = a.u8(0);
    return Done(a, m);
  });
}

// The param port: TOC, read, write, set by name.
void AddParamEntries(const Add& add) {
  add("param_toc_info", "", "param TOC info request", [](Args& a) {
    a.count(0, 0, "none");
    return Done(a, ParamTocInfoRequest{});
  });
  add("param_toc_item", "INDEX", "param TOC item request", [](Args& a) {
    ParamTocItemRequest m;
    if (a.count(1, 1, "INDEX")) m.index = a.u16(0);
    return Done(a, m);
  });
  add("param_read", "ID", "read a param by TOC id", [](Args& a) {
    ParamReadRequest m;
    if (a.count(1, 1, "ID")) m.id = a.u16(0);
    return Done(a, m);
  });
  add("param_write", "ID TYPE VALUE", "write a param by TOC id (set_value)", [](Args& a) {
    ParamWriteRequest m;
    if (a.count(3, 3, "ID TYPE VALUE")) {
      m.id = a.u16(0);
      ParamType type{};
      if (!ParseParamType(a.word(1), &type)) {
        a.fail("TYPE '" + a.word(1) + "' is not int8..int64, uint8..uint64, float or double");
      } else if (a.ok()) {
        m.value = ParseParamValue(a, type, 2);
      }
    }
    return Done(a, m);
  });
  add("param_set_by_name", "GROUP.NAME TYPE VALUE",
      "set a param without the TOC (e.g. stabilizer.controller uint8 5)", [](Args& a) {
        ParamSetByName m;
        if (a.count(3, 3, "GROUP.NAME TYPE VALUE")) {
          const std::string& full = a.word(0);
          const auto dot = full.find('.');
          if (dot == std::string::npos ||
              !Name::Make(std::string_view(full).substr(0, dot), &m.group) ||
              !Name::Make(std::string_view(full).substr(dot + 1), &m.name)) {
            a.fail("'" + full + "' is not GROUP.NAME (printable, 1..26 characters each)");
          }
          if (a.ok() && !ParseParamType(a.word(1), &m.type)) {
            a.fail("TYPE '" + a.word(1) + "' is not int8..int64, uint8..uint64, float or double");
          }
          if (a.ok()) m.value = ParseParamValue(a, m.type, 2);
        }
        return Done(a, m);
      });
}

// Platform and link: version probe, null packet, safelink.
void AddLinkEntries(const Add& add) {
  add("protocol_version", "", "ask for the CRTP protocol version (platform port 13)",
      [](Args& a) {
        a.count(0, 0, "none");
        return Done(a, ProtocolVersionRequest{});
      });
  add("null", "", "null packet (idle poll)", [](Args& a) {
    a.count(0, 0, "none");
    return Done(a, NullPacket{});
  });
  add("safelink", "[ENABLE]", "radio side channel FF 05 01 turning safelink on", [](Args& a) {
    SafelinkEnable m;
    if (a.count(0, 1, "[ENABLE]") && a.has(0)) m.enable = a.boolean(0);
    return Done(a, m);
  });
}

// Every command, in the order help lists them.
const std::vector<Entry>& Table() {
  static const std::vector<Entry> table = [] {
    std::vector<Entry> t;
    const Add add = [&t](const char* kind, const char* synopsis, const char* help, Parser p) {
      t.push_back(Entry{CommandSpec{kind, synopsis, help}, std::move(p)});
    };
    AddCommanderEntries(add);
    AddLocalizationEntries(add);
    AddSupervisorEntries(add);
    AddHighLevelEntries(add);
    AddLogEntries(add);
    AddParamEntries(add);
    AddLinkEntries(add);
    return t;
  }();
  return table;
}

}  // namespace

std::string FormatPacket(const Packet& packet) {
  std::string s;
  AppendHex(s, packet.header(), kHexUpper);
  s += " |";
  if (!packet.empty()) s += " ";
  for (std::size_t i = 0; i < packet.size(); ++i) AppendHex(s, packet[i], kHexLower);
  return s;
}

Parsed<Packet> ParsePacket(std::string_view header_hex, std::string_view payload_hex) {
  Parsed<Packet> out;
  std::vector<std::uint8_t> header;
  std::string why;
  if (!ParseHexBytes(header_hex, &header, &why) || header.size() != 1) {
    out.error = "header '" + std::string(header_hex) + "' is not one hex byte" +
                (why.empty() ? "" : " (" + why + ")");
    return out;
  }
  std::vector<std::uint8_t> payload;
  if (!ParseHexBytes(payload_hex, &payload, &why)) {
    out.error = "payload '" + std::string(payload_hex) + "' is not hex (" + why + ")";
    return out;
  }
  const auto p = Packet::FromParts(header[0], payload.data(), payload.size());
  if (!p) {
    out.error = "payload has " + std::to_string(payload.size()) + " bytes, at most 30 fit a packet";
    return out;
  }
  out.value = *p;
  return out;
}

std::string Describe(const Message& message) {
  Line line(KindName(message));
  std::visit([&line](const auto& m) { Fields(line, m); }, message);
  return line.done();
}

const std::vector<CommandSpec>& Commands() {
  static const std::vector<CommandSpec> specs = [] {
    std::vector<CommandSpec> s;
    for (const auto& e : Table()) s.push_back(e.spec);
    return s;
  }();
  return specs;
}

Parsed<Message> ParseCommand(std::string_view kind, const std::vector<std::string>& args) {
  for (const auto& e : Table()) {
    if (kind == e.spec.kind) {
      Args a(kind, args);
      return e.parse(a);
    }
  }
  Parsed<Message> out;
  out.error = "unknown kind '" + std::string(kind) + "' (sblimp-crtp kinds lists them)";
  return out;
}

std::string FormatError(const Error& error) {
  return std::string(ToString(error.code)) + ": " + error.reason;
}

}  // namespace sblimp::crtp
