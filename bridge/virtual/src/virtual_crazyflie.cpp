#include "sblimp/virtual_cf/virtual_crazyflie.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <utility>

#include "sblimp/crtp/quantize.h"

namespace sblimp::virtual_cf {
namespace {

constexpr std::int64_t kNsPerMs = 1'000'000;
constexpr double kNsToS = 1e-9;
constexpr double kRadToDeg = 180.0 / core::kPi;
// Firmware limits (log.c).
constexpr std::size_t kMaxLogBlocks = 16;
constexpr std::size_t kMaxLogOps = 128;
constexpr std::size_t kMaxLogBytes = crtp::kMaxLogBlockBytes;  // 26
// A Step interval longer than this is not integrated into the yaw setpoint
// (a stalled caller must not make the heading jump).
constexpr double kMaxStepDt_s = 0.1;

// CONTROL_START_BLOCK_V2 `08 id period_ms:u16`, which the codec does not decode.
constexpr std::uint8_t kLogCmdStartV2 = 8;

std::int64_t SecondsToNs(double s) { return static_cast<std::int64_t>(std::llround(s * 1e9)); }

double WrapPi(double a) {
  a = std::fmod(a + core::kPi, 2.0 * core::kPi);
  if (a < 0) a += 2.0 * core::kPi;
  return a - core::kPi;
}

bool InRange(double v, double lo, double hi) { return std::isfinite(v) && v >= lo && v <= hi; }

// float -> IEEE half (round to nearest even), as the firmware's single2half
// for the fp16 log type.
std::uint16_t FloatToHalf(float f) {
  std::uint32_t x;
  std::memcpy(&x, &f, 4);
  const std::uint32_t sign = (x >> 16) & 0x8000u;
  const std::int32_t exp = static_cast<std::int32_t>((x >> 23) & 0xFFu) - 127 + 15;
  std::uint32_t mant = x & 0x7FFFFFu;
  if (((x >> 23) & 0xFFu) == 0xFFu) return static_cast<std::uint16_t>(sign | 0x7C00u | (mant ? 0x200u : 0u));
  if (exp >= 31) return static_cast<std::uint16_t>(sign | 0x7C00u);
  if (exp <= 0) {
    if (exp < -10) return static_cast<std::uint16_t>(sign);
    mant |= 0x800000u;
    const std::uint32_t shift = static_cast<std::uint32_t>(14 - exp);
    std::uint32_t h = mant >> shift;
    const std::uint32_t rem = mant & ((1u << shift) - 1u);
    const std::uint32_t half = 1u << (shift - 1u);
    if (rem > half || (rem == half && (h & 1u))) ++h;
    return static_cast<std::uint16_t>(sign | h);
  }
  std::uint32_t h = (static_cast<std::uint32_t>(exp) << 10) | (mant >> 13);
  const std::uint32_t rem = mant & 0x1FFFu;
  if (rem > 0x1000u || (rem == 0x1000u && (h & 1u))) ++h;  // may carry into inf: correct
  return static_cast<std::uint16_t>(sign | h);
}

template <typename T>
T ClampTo(double v) {
  if (!std::isfinite(v)) return T{0};
  const double lo = static_cast<double>(std::numeric_limits<T>::min());
  const double hi = static_cast<double>(std::numeric_limits<T>::max());
  return static_cast<T>(std::clamp(std::trunc(v), lo, hi));
}

// Appends `v` as log type `type` (little-endian), as logRunBlock converts.
template <std::size_t N>
void PutLogValue(crtp::Bytes<N>* out, std::uint8_t type, double v) {
  std::uint32_t bits = 0;
  std::size_t n = 0;
  switch (static_cast<crtp::LogType>(type)) {
    case crtp::LogType::kUint8: bits = ClampTo<std::uint8_t>(v); n = 1; break;
    case crtp::LogType::kInt8: bits = static_cast<std::uint8_t>(ClampTo<std::int8_t>(v)); n = 1; break;
    case crtp::LogType::kUint16: bits = ClampTo<std::uint16_t>(v); n = 2; break;
    case crtp::LogType::kInt16: bits = static_cast<std::uint16_t>(ClampTo<std::int16_t>(v)); n = 2; break;
    case crtp::LogType::kUint32: bits = ClampTo<std::uint32_t>(v); n = 4; break;
    case crtp::LogType::kInt32: bits = static_cast<std::uint32_t>(ClampTo<std::int32_t>(v)); n = 4; break;
    case crtp::LogType::kFloat: {
      const float f = static_cast<float>(v);
      std::memcpy(&bits, &f, 4);
      n = 4;
      break;
    }
    case crtp::LogType::kFp16: bits = FloatToHalf(static_cast<float>(v)); n = 2; break;
  }
  for (std::size_t i = 0; i < n; ++i) (void)out->push_back(static_cast<std::uint8_t>(bits >> (8 * i)));
}

crtp::Name MakeName(const char* s) {
  crtp::Name n;
  (void)crtp::Name::Make(s, &n);  // the tables hold valid names (tested)
  return n;
}

// Roll, pitch, yaw (rad, ZYX) of q_WB.
Eigen::Vector3d Euler(const Eigen::Quaterniond& q) {
  const double w = q.w(), x = q.x(), y = q.y(), z = q.z();
  const double roll = std::atan2(2.0 * (w * x + y * z), 1.0 - 2.0 * (x * x + y * y));
  const double pitch = std::asin(std::clamp(2.0 * (w * y - z * x), -1.0, 1.0));
  const double yaw = std::atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z));
  return {roll, pitch, yaw};
}

std::size_t ParamIndex(ParamVar v) {
  std::size_t n = 0;
  const ParamTocEntry* t = ParamToc(&n);
  for (std::size_t i = 0; i < n; ++i)
    if (t[i].var == v) return i;
  return n;
}

const VirtualCrazyflieParams& Checked(const VirtualCrazyflieParams& p) {
  const std::string why = p.Validate();
  if (!why.empty()) throw std::invalid_argument("VirtualCrazyflieParams: " + why);
  return p;
}

template <std::size_t... I>
const char* KindNameAt(std::size_t i, std::index_sequence<I...>) {
  static const char* const names[] = {crtp::KindName(crtp::Message(std::in_place_index<I>))...};
  return i < sizeof...(I) ? names[i] : "unknown";
}

}  // namespace

const char* MessageKindName(std::size_t index) {
  return KindNameAt(index, std::make_index_sequence<kMessageKinds>{});
}

const char* ToString(Stage s) {
  switch (s) {
    case Stage::kIdle: return "idle";
    case Stage::kFlying: return "flying";
    case Stage::kLevel: return "level";
    case Stage::kLocked: return "locked";
    case Stage::kStopped: return "stopped";
    case Stage::kEmergencyStop: return "emergency_stop";
  }
  return "unknown";
}

std::string VirtualCrazyflieParams::Validate() const {
  if (protocol_version < 4 || protocol_version > crtp::kLatestProtocolVersion)
    return "protocol_version: must be 4..12 (log/param V2 need >= 4)";
  if (radio_address_low_byte < 0 || radio_address_low_byte > 255)
    return "radio_address_low_byte: must be 0..255";
  if (!InRange(hold_after_s, 1e-3, 60.0) || !(hold_after_s < motors_off_after_s))
    return "hold_after_s: must be finite, > 0 and < motors_off_after_s";
  if (!InRange(motors_off_after_s, 1e-3, 60.0)) return "motors_off_after_s: must be in (0, 60] s";
  if (!InRange(estop_watchdog_s, 1e-3, 60.0)) return "estop_watchdog_s: must be in (0, 60] s";
  if (!InRange(battery.empty_V, 1e-3, 5.0) || !(battery.empty_V < battery.full_V))
    return "battery.empty_V: must be in (0, full_V)";
  if (!InRange(battery.full_V, 1e-3, 5.0)) return "battery.full_V: must be in (empty_V, 5] V";
  if (!InRange(battery.idle_drain_V_per_s, 0.0, 1.0))
    return "battery.idle_drain_V_per_s: must be in [0, 1] V/s";
  if (!InRange(battery.flying_drain_V_per_s, 0.0, 1.0))
    return "battery.flying_drain_V_per_s: must be in [0, 1] V/s";
  const auto errors = core::Validate(believed);
  if (!errors.empty()) return "believed." + errors.front().field + ": " + errors.front().message;
  const core::Status s = estimator.Validate();
  if (!s) return std::string(s.field()) + ": " + s.reason();
  return "";
}

VirtualCrazyflie::VirtualCrazyflie(const VirtualCrazyflieParams& params)
    : params_(Checked(params)),
      believed_(params.believed),
      estimator_(params.estimator, params.believed),
      velocity_(params.believed),
      tracking_(params.believed) {
  watchdog_timing_.level_after_ns = SecondsToNs(params_.hold_after_s);
  watchdog_timing_.stop_after_ns = SecondsToNs(params_.motors_off_after_s);
  std::size_t n = 0;
  const ParamTocEntry* t = ParamToc(&n);
  for (std::size_t i = 0; i < n && i < param_values_.size(); ++i) {
    double v = 0;
    switch (t[i].var) {
      case ParamVar::kRevision0: v = 0x5B1B; break;  // a fixed "build" id
      case ParamVar::kModified: v = 0; break;
      case ParamVar::kEstimator: v = 2; break;  // kalman
      case ParamVar::kController: v = 0; break;  // auto
      case ParamVar::kStop: v = 0; break;
      case ParamVar::kEnHighLevel: v = 0; break;
      case ParamVar::kExtPosStdDev: v = 0.01; break;  // [m] the firmware's default
      case ParamVar::kKv: v = believed_.gains.k_vxy_Nspm; break;
      case ParamVar::kKvz: v = believed_.gains.k_vz_Nspm; break;
      case ParamVar::kKp: v = believed_.gains.k_p_per_s; break;
    }
    // Stored as the wire type holds it (a float param reads back as float).
    if ((t[i].metadata & 0x0F) == static_cast<std::uint8_t>(crtp::ParamType::kFloat))
      v = static_cast<double>(static_cast<float>(v));
    param_values_[i] = v;
  }
}

void VirtualCrazyflie::Boot(std::int64_t now_ns) {
  if (booted_) return;
  booted_ = true;
  boot_ns_ = now_ns;
}

void VirtualCrazyflie::PushReply(const crtp::Packet& p, Replies* out) {
  if (!out->push_back(p)) ++counters_.replies_dropped;
}

void VirtualCrazyflie::Reply(const crtp::Message& m, Replies* out) {
  const auto r = crtp::Encode(m, static_cast<std::uint8_t>(params_.protocol_version));
  if (!r) {
    ++counters_.replies_dropped;  // an answer the codec refuses: a bug here, counted
    return;
  }
  PushReply(r.value(), out);
}

void VirtualCrazyflie::Reject(const crtp::Error& e) {
  ++counters_.rejected;
  if (e.code == crtp::ErrorCode::kUnknownPort) ++counters_.unknown_port;
}

void VirtualCrazyflie::HandleBroadcast(const crtp::Packet& packet, std::int64_t now_ns) {
  Boot(now_ns);
  ++counters_.packets;
  Replies sink;  // a broadcast is never answered
  Execute(packet, now_ns, &sink);
}

void VirtualCrazyflie::HandlePacket(const crtp::Packet& uplink, std::int64_t now_ns,
                                    Replies* out) {
  Boot(now_ns);
  ++counters_.packets;
  // Safelink enable `FF 05 e`: answered at once, before the sequence bits,
  // and both bits restart at 1 (esb.c).
  if (uplink.is_null() && uplink.size() == 2 && uplink[0] == 0x05) {
    const auto m = crtp::Decode(uplink, crtp::Direction::kToCrazyflie);
    if (!m) {
      Reject(m.error());
      return;
    }
    ++counters_.by_kind[m->index()];
    safelink_ = std::get<crtp::SafelinkEnable>(m.value()).enable;
    curr_up_ = 1;
    curr_down_ = 1;
    last_replies_.clear();
    PushReply(uplink, out);  // echoed verbatim, as the nrf copies it
    return;
  }
  if (!safelink_) {
    Execute(uplink, now_ns, out);
    return;
  }
  const std::uint8_t up = static_cast<std::uint8_t>((uplink.header() >> 3) & 1u);
  const std::uint8_t down = static_cast<std::uint8_t>((uplink.header() >> 2) & 1u);
  Replies fresh;
  if (up != curr_up_) {
    curr_up_ = up;
    Execute(uplink, now_ns, &fresh);
  } else {
    ++counters_.resends;  // the radio resent a packet we already executed
  }
  Replies all;
  if (down != curr_down_) {
    curr_down_ = down;
  } else {
    // The client did not get our last answer: send it again.
    for (const auto& p : last_replies_) {
      (void)all.push_back(p);
      ++counters_.resent_replies;
    }
  }
  for (crtp::Packet p : fresh) {
    p.set_link_bits(static_cast<std::uint8_t>(curr_down_ << 2));
    if (!all.push_back(p)) ++counters_.replies_dropped;
  }
  last_replies_ = all;
  for (const auto& p : all) PushReply(p, out);
}

// ------------------------------------------------------------- commands ---
//
// The uplink commands, dispatched by a table as the firmware's
// crtp_commander_generic.c dispatches setpoint types through
// packetDecoders[]: here the key is the decoded message's kind (the codec
// has already mapped port/channel/type to it), the value the handler. A
// kind with no handler is valid but has nothing behind it here (hover,
// zdistance, manual, RPYT, the high-level commander): counted as ignored.

struct VirtualCrazyflie::Commands {
  struct Call {
    const crtp::Packet& packet;
    const crtp::Message& message;
    std::int64_t now_ns;
    Replies* out;
  };
  using Handler = void (*)(VirtualCrazyflie& cf, const Call& c);
  using Table = std::array<Handler, std::variant_size_v<crtp::Message>>;

  template <typename T>
  static constexpr std::size_t Kind() {
    return VariantIndex<T, crtp::Message>::value;
  }

  static const Table& Handlers();

  static void Nothing(VirtualCrazyflie&, const Call&) {}

  static void Version(VirtualCrazyflie& cf, const Call& c) {
    cf.Reply(crtp::ProtocolVersionReply{static_cast<std::uint8_t>(cf.params_.protocol_version)},
             c.out);
  }

  // --- log TOC
  static void LogTocInfo(VirtualCrazyflie& cf, const Call& c) {
    std::size_t n = 0;
    (void)LogToc(&n);
    cf.Reply(crtp::LogTocInfo{static_cast<std::uint16_t>(n), LogTocCrc(),
                              static_cast<std::uint8_t>(kMaxLogBlocks),
                              static_cast<std::uint8_t>(kMaxLogOps)},
             c.out);
  }
  static void LogTocItem(VirtualCrazyflie& cf, const Call& c) {
    const auto& q = std::get<crtp::LogTocItemRequest>(c.message);
    std::size_t n = 0;
    const LogTocEntry* t = LogToc(&n);
    if (q.index >= n) {
      // log.c's "index out of range": the command byte alone (the codec
      // has no struct for it).
      crtp::Packet reply(crtp::MakeHeader(crtp::Port::kLog, 0, 0));
      (void)reply.push_back(2);
      cf.PushReply(reply, c.out);
      return;
    }
    const LogTocEntry& e = t[q.index];
    cf.Reply(crtp::LogTocItem{q.index, e.type, MakeName(e.group), MakeName(e.name)}, c.out);
  }
  static void LogControl(VirtualCrazyflie& cf, const Call& c) {
    cf.OnLogControl(c.packet, c.message, c.now_ns, c.out);
  }

  // --- param
  static void Param(VirtualCrazyflie& cf, const Call& c) { cf.OnParam(c.message, c.out); }

  // --- commander
  static void Stop(VirtualCrazyflie& cf, const Call& c) {
    cf.stop_ = true;
    cf.has_setpoint_ = true;
    cf.setpoint_valid_from_ns_ = c.now_ns;
    cf.setpoint_kind_ = SetpointKind::kNone;
  }
  static void Setpoint(VirtualCrazyflie& cf, const Call& c) { cf.OnSetpoint(c.message, c.now_ns); }
  static void NotifySetpointStop(VirtualCrazyflie& cf, const Call& c) {
    const auto& s = std::get<crtp::NotifySetpointStop>(c.message);
    // Valid remain_valid_ms longer, then the watchdog ages it (no
    // high-level commander here to take over); never extends it.
    const std::int64_t stale_from = c.now_ns +
                                    static_cast<std::int64_t>(s.remain_valid_ms) * kNsPerMs -
                                    SecondsToNs(cf.params_.hold_after_s);
    cf.setpoint_valid_from_ns_ = std::min(cf.setpoint_valid_from_ns_, stale_from);
  }

  // --- localization
  static void ExtPos(VirtualCrazyflie& cf, const Call& c) {
    const auto& e = std::get<crtp::ExtPos>(c.message);
    cf.OnPosition(Eigen::Vector3d(e.x_m, e.y_m, e.z_m), c.now_ns);
  }
  static void ExtPose(VirtualCrazyflie& cf, const Call& c) {
    const auto& e = std::get<crtp::ExtPose>(c.message);
    cf.OnPose(Eigen::Vector3d(e.x_m, e.y_m, e.z_m),
              Eigen::Quaterniond(static_cast<double>(e.qw), static_cast<double>(e.qx),
                                 static_cast<double>(e.qy), static_cast<double>(e.qz)),
              c.now_ns);
  }
  static void PackedExtPos(VirtualCrazyflie& cf, const Call& c) {
    for (const auto& it : std::get<crtp::PackedExtPos>(c.message).items) {
      if (it.id != cf.params_.radio_address_low_byte) {
        ++cf.counters_.packed_items_for_others;
        continue;
      }
      cf.OnPosition(Eigen::Vector3d(it.x_mm, it.y_mm, it.z_mm) / 1000.0, c.now_ns);
    }
  }
  static void PackedExtPose(VirtualCrazyflie& cf, const Call& c) {
    for (const auto& it : std::get<crtp::PackedExtPose>(c.message).items) {
      if (it.id != cf.params_.radio_address_low_byte) {
        ++cf.counters_.packed_items_for_others;
        continue;
      }
      const auto q = crtp::DecompressQuaternion(it.quat_compressed);  // x, y, z, w
      cf.OnPose(Eigen::Vector3d(it.x_mm, it.y_mm, it.z_mm) / 1000.0,
                Eigen::Quaterniond(q[3], q[0], q[1], q[2]), c.now_ns);
    }
  }

  // --- emergency stop, supervisor
  static void EmergencyStop(VirtualCrazyflie& cf, const Call&) { cf.LatchEmergencyStop(); }
  static void EmergencyStopWatchdog(VirtualCrazyflie& cf, const Call& c) {
    cf.estop_watchdog_armed_ = true;
    cf.estop_watchdog_fed_ns_ = c.now_ns;
  }
  static void Arming(VirtualCrazyflie& cf, const Call& c) {
    // The CF 2.1 auto-arms: an arm request succeeds, a disarm is refused.
    cf.Reply(crtp::ArmingReply{std::get<crtp::ArmingRequest>(c.message).arm, true}, c.out);
  }
  static void CrashRecovery(VirtualCrazyflie& cf, const Call& c) {
    cf.Reply(crtp::CrashRecoveryReply{true, !(cf.locked_ || cf.estop_)}, c.out);
  }
  static void SupervisorState(VirtualCrazyflie& cf, const Call& c) {
    cf.Reply(crtp::SupervisorState{static_cast<std::uint16_t>(
                 cf.LogValue(LogVar::kSupervisorInfo, c.now_ns, nullptr))},
             c.out);
  }
};

const VirtualCrazyflie::Commands::Table& VirtualCrazyflie::Commands::Handlers() {
  using namespace crtp;  // NOLINT: the message types read better unqualified here
  static const Table table = [] {
    Table t{};  // null: valid, nothing behind it here
    t[Kind<NullPacket>()] = Nothing;
    t[Kind<SafelinkEnable>()] = Nothing;
    t[Kind<ProtocolVersionRequest>()] = Version;
    t[Kind<LogTocInfoRequest>()] = LogTocInfo;
    t[Kind<LogTocItemRequest>()] = LogTocItem;
    for (std::size_t k : {Kind<LogReset>(), Kind<LogCreateBlock>(), Kind<LogAppendBlock>(),
                          Kind<LogStartBlock>(), Kind<LogStopBlock>(), Kind<LogDeleteBlock>()})
      t[k] = LogControl;
    for (std::size_t k : {Kind<ParamTocInfoRequest>(), Kind<ParamTocItemRequest>(),
                          Kind<ParamReadRequest>(), Kind<ParamWriteRequest>(),
                          Kind<ParamSetByName>()})
      t[k] = Param;
    t[Kind<crtp::Stop>()] = Stop;
    for (std::size_t k : {Kind<VelocityWorld>(), Kind<FullState>(), Kind<Position>()})
      t[k] = Setpoint;
    t[Kind<crtp::NotifySetpointStop>()] = NotifySetpointStop;
    t[Kind<crtp::ExtPos>()] = ExtPos;
    t[Kind<crtp::ExtPose>()] = ExtPose;
    t[Kind<crtp::PackedExtPos>()] = PackedExtPos;
    t[Kind<crtp::PackedExtPose>()] = PackedExtPose;
    t[Kind<crtp::EmergencyStop>()] = EmergencyStop;
    t[Kind<crtp::EmergencyStopWatchdog>()] = EmergencyStopWatchdog;
    t[Kind<ArmingRequest>()] = Arming;
    t[Kind<CrashRecoveryRequest>()] = CrashRecovery;
    t[Kind<SupervisorStateRequest>()] = SupervisorState;
    return t;
  }();
  return table;
}

void VirtualCrazyflie::Execute(const crtp::Packet& p, std::int64_t now_ns, Replies* out) {
  const auto decoded = crtp::Decode(p, crtp::Direction::kToCrazyflie);
  const std::uint8_t port = p.port_number();
  if (!decoded) {
    // Log control commands the codec does not decode: START_BLOCK_V2 and
    // unknown ones, which log.c answers with ENOEXEC.
    if (port == static_cast<std::uint8_t>(crtp::Port::kLog) && p.channel() == 1 && p.size() >= 2 &&
        decoded.error().code == crtp::ErrorCode::kUnknownType) {
      OnLogControl(p, crtp::Message{crtp::NullPacket{}}, now_ns, out);
      return;
    }
    // The Crazyflie ignores every null packet, whatever rides on it (e.g.
    // radio side channels the codec does not know).
    if (p.is_null()) {
      ++counters_.by_kind[VariantIndex<crtp::NullPacket, crtp::Message>::value];
      return;
    }
    Reject(decoded.error());
    return;
  }
  const crtp::Message& m = decoded.value();
  // What the firmware at the reported protocol version does not know.
  const int version = params_.protocol_version;
  if (port == static_cast<std::uint8_t>(crtp::Port::kGenericCommander) && p.channel() == 0 &&
      version <= 8 && !p.empty() && p[0] >= 8 && p[0] <= 10) {
    Reject(crtp::Error{crtp::ErrorCode::kUnsupportedProtocol, "generic commander type >= 8"});
    return;
  }
  if (port == static_cast<std::uint8_t>(crtp::Port::kSupervisor) && version < 12) {
    Reject(crtp::Error{crtp::ErrorCode::kUnsupportedProtocol, "supervisor port needs 12"});
    return;
  }
  ++counters_.by_kind[m.index()];
  const Commands::Handler handler = Commands::Handlers()[m.index()];
  if (handler == nullptr) {
    ++counters_.ignored;
    return;
  }
  handler(*this, Commands::Call{p, m, now_ns, out});
}

// ------------------------------------------------------------------ log ---

std::uint8_t VirtualCrazyflie::AppendToBlock(LogBlock* b, const crtp::LogBlockEntry* entries,
                                             std::size_t n) {
  std::size_t toc_n = 0;
  (void)LogToc(&toc_n);
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint8_t fetch = entries[i].type & 0x0F;
    const std::size_t size = crtp::LogTypeSize(fetch);
    if (size == 0) return EINVAL;  // the codec already refuses these
    if (b->bytes + size > kMaxLogBytes) return E2BIG;
    if (ops_used_ >= kMaxLogOps) return ENOMEM;
    // 0xFFFF is a raw memory address in log.c: there is no memory here.
    if (entries[i].var_id >= toc_n) return ENOENT;
    b->var_toc[b->n_vars] = static_cast<std::uint8_t>(entries[i].var_id);
    b->fetch_type[b->n_vars] = fetch;
    ++b->n_vars;
    b->bytes = static_cast<std::uint8_t>(b->bytes + size);
    ++ops_used_;
  }
  return 0;
}

void VirtualCrazyflie::OnLogControl(const crtp::Packet& p, const crtp::Message& m,
                                    std::int64_t now_ns, Replies* out) {
  auto find = [this](std::uint8_t id) -> LogBlock* {
    for (auto& b : blocks_)
      if (b.used && b.id == id) return &b;
    return nullptr;
  };
  auto free_block = [this](LogBlock* b) {
    ops_used_ -= b->n_vars;
    *b = LogBlock{};
  };
  const std::uint8_t cmd = p.empty() ? 0 : p[0];
  const std::uint8_t id = p.size() >= 2 ? p[1] : 0;
  std::uint8_t err = ENOEXEC;
  using namespace crtp;  // NOLINT
  if (std::holds_alternative<LogReset>(m)) {
    for (auto& b : blocks_) b = LogBlock{};
    ops_used_ = 0;
    err = 0;
  } else if (const auto* c = std::get_if<LogCreateBlock>(&m)) {
    if (find(c->block_id) != nullptr) {
      err = EEXIST;
    } else {
      LogBlock* b = nullptr;
      for (auto& s : blocks_)
        if (!s.used) {
          b = &s;
          break;
        }
      if (b == nullptr) {
        err = ENOMEM;
      } else {
        *b = LogBlock{};
        b->used = true;
        b->id = c->block_id;
        // As log.c: the block stays created even when an entry is refused.
        err = AppendToBlock(b, c->entries.data(), c->entries.size());
      }
    }
  } else if (const auto* a = std::get_if<LogAppendBlock>(&m)) {
    LogBlock* b = find(a->block_id);
    err = b == nullptr ? static_cast<std::uint8_t>(ENOENT)
                       : AppendToBlock(b, a->entries.data(), a->entries.size());
  } else if (std::holds_alternative<LogStartBlock>(m) ||
             (std::holds_alternative<NullPacket>(m) && cmd == kLogCmdStartV2 && p.size() == 4)) {
    std::int64_t period_ms = 0;
    if (const auto* s = std::get_if<LogStartBlock>(&m)) {
      period_ms = static_cast<std::int64_t>(s->period_10ms) * 10;
    } else {
      period_ms = static_cast<std::int64_t>(p[2] | (p[3] << 8));
    }
    LogBlock* b = find(id);
    if (b == nullptr) {
      err = ENOENT;
    } else {
      b->started = true;
      b->single_shot = period_ms == 0;
      b->period_ns = period_ms * kNsPerMs;
      // The FreeRTOS timer fires one period after the start; a single shot
      // runs at the next collection.
      b->next_due_ns = now_ns + b->period_ns;
      err = 0;
    }
  } else if (std::holds_alternative<LogStopBlock>(m)) {
    LogBlock* b = find(id);
    err = b == nullptr ? static_cast<std::uint8_t>(ENOENT) : 0;
    if (b != nullptr) b->started = false;
  } else if (std::holds_alternative<LogDeleteBlock>(m)) {
    LogBlock* b = find(id);
    err = b == nullptr ? static_cast<std::uint8_t>(ENOENT) : 0;
    if (b != nullptr) free_block(b);
  }
  if (std::holds_alternative<NullPacket>(m)) {
    if (cmd == kLogCmdStartV2 && p.size() == 4) {
      ++counters_.by_kind[VariantIndex<LogStartBlock, Message>::value];
    } else {
      ++counters_.rejected;  // unknown command: answered ENOEXEC like log.c
    }
  }
  const std::uint8_t reply_id = std::holds_alternative<LogReset>(m) ? 0 : id;
  const auto r = Encode(LogControlReply{cmd, reply_id, err});
  if (r) PushReply(r.value(), out);
}

void VirtualCrazyflie::CollectDue(std::int64_t now_ns, Replies* out) {
  Boot(now_ns);
  // Most ticks nothing is due: skip the estimate then.
  bool any_due = false;
  for (const auto& b : blocks_) any_due = any_due || (b.used && b.started && b.next_due_ns <= now_ns);
  if (!any_due) return;
  core::EstimatorOutput est;
  const bool est_ok = static_cast<bool>(estimator_.Estimate(now_ns, &est));
  std::size_t toc_n = 0;
  const LogTocEntry* toc = LogToc(&toc_n);
  const auto ts_ms = static_cast<std::uint32_t>(((now_ns - boot_ns_) / kNsPerMs) & 0xFFFFFF);
  for (auto& b : blocks_) {
    if (!b.used || !b.started || b.next_due_ns > now_ns) continue;
    crtp::LogData data;
    data.block_id = b.id;
    data.timestamp_ms = ts_ms;
    for (std::size_t i = 0; i < b.n_vars; ++i) {
      const double v = LogValue(toc[b.var_toc[i]].var, now_ns, est_ok ? &est : nullptr);
      PutLogValue(&data.values, b.fetch_type[i], v);
    }
    Reply(data, out);
    ++counters_.log_packets;
    if (b.single_shot) {
      b.started = false;
    } else {
      // Skip missed periods rather than bunching them.
      const std::int64_t behind = (now_ns - b.next_due_ns) / b.period_ns + 1;
      b.next_due_ns += behind * b.period_ns;
    }
  }
}

double VirtualCrazyflie::BatteryVoltage(std::int64_t now_ns) const {
  const double t_s = booted_ ? static_cast<double>(now_ns - boot_ns_) * kNsToS : 0.0;
  const double idle_s = std::max(0.0, t_s - flying_s_);
  const double v = params_.battery.full_V - params_.battery.idle_drain_V_per_s * idle_s -
                   params_.battery.flying_drain_V_per_s * flying_s_;
  return std::max(params_.battery.empty_V, v);
}

double VirtualCrazyflie::LogValue(LogVar v, std::int64_t now_ns,
                                  const core::EstimatorOutput* est) const {
  const double g = believed_.body.gravity_mps2;
  const double u_max = believed_.rotors.u_max_N;
  const core::RigidBodyState x = est != nullptr ? est->state : core::RigidBodyState{};
  switch (v) {
    case LogVar::kCanFly: return (locked_ || estop_) ? 0 : 1;
    case LogVar::kIsFlying: return last_.armed ? 1 : 0;
    case LogVar::kIsTumbled: {
      // Tumbled: body z more than 60 deg off world z (supervisor.c's idea).
      const Eigen::Vector3d z_B = x.q_WB * Eigen::Vector3d::UnitZ();
      return z_B.z() < 0.5 ? 1 : 0;
    }
    case LogVar::kAccX: return accel_B_mps2_.x() / g;
    case LogVar::kAccY: return accel_B_mps2_.y() / g;
    case LogVar::kAccZ: return accel_B_mps2_.z() / g;
    case LogVar::kGyroX: return gyro_B_radps_.x() * kRadToDeg;
    case LogVar::kGyroY: return gyro_B_radps_.y() * kRadToDeg;
    case LogVar::kGyroZ: return gyro_B_radps_.z() * kRadToDeg;
    case LogVar::kVbat: return BatteryVoltage(now_ns);
    case LogVar::kPmState: return BatteryVoltage(now_ns) <= 3.2 ? 3 : 0;  // 3 = low power
    case LogVar::kRoll: return Euler(x.q_WB).x() * kRadToDeg;
    case LogVar::kPitch: return -Euler(x.q_WB).y() * kRadToDeg;  // legacy sign, as the firmware
    case LogVar::kYaw: return Euler(x.q_WB).z() * kRadToDeg;
    case LogVar::kThrust: return last_.thrust_N.mean() / u_max * 65535.0;
    case LogVar::kX: return x.p_W_m.x();
    case LogVar::kY: return x.p_W_m.y();
    case LogVar::kZ: return x.p_W_m.z();
    case LogVar::kVx: return x.v_W_mps.x();
    case LogVar::kVy: return x.v_W_mps.y();
    case LogVar::kVz: return x.v_W_mps.z();
    case LogVar::kQx: return x.q_WB.x();
    case LogVar::kQy: return x.q_WB.y();
    case LogVar::kQz: return x.q_WB.z();
    case LogVar::kQw: return x.q_WB.w();
    case LogVar::kM1: return last_.thrust_N[0] / u_max * 65535.0;
    case LogVar::kM2: return last_.thrust_N[1] / u_max * 65535.0;
    case LogVar::kM3: return last_.thrust_N[2] / u_max * 65535.0;
    case LogVar::kM4: return last_.thrust_N[3] / u_max * 65535.0;
    case LogVar::kSupervisorInfo: {
      // supervisor.c bits: 0 can be armed, 1 armed, 2 auto-armed, 3 can fly,
      // 4 flying, 6 locked.
      const bool locked = locked_ || estop_;
      unsigned bits = 0x1u | 0x2u | 0x4u;
      if (!locked) bits |= 0x8u;
      if (last_.armed) bits |= 0x10u;
      if (locked) bits |= 0x40u;
      return bits;
    }
    case LogVar::kBuoyancy: return est != nullptr ? est->buoyancy_N : believed_.buoyancy.f_b_N;
    case LogVar::kStage: return static_cast<double>(counters_.stage);
  }
  return 0;
}

// ---------------------------------------------------------------- param ---

double VirtualCrazyflie::ParamValueOf(int id) const {
  std::size_t n = 0;
  (void)ParamToc(&n);
  if (id < 0 || static_cast<std::size_t>(id) >= n) return std::numeric_limits<double>::quiet_NaN();
  return param_values_[static_cast<std::size_t>(id)];
}

std::uint8_t VirtualCrazyflie::WriteParam(std::size_t id, const crtp::ParamValue& value) {
  std::size_t n = 0;
  const ParamTocEntry* t = ParamToc(&n);
  const auto type = static_cast<crtp::ParamType>(t[id].metadata & 0x0F);
  double v = 0;
  if (type == crtp::ParamType::kFloat || type == crtp::ParamType::kDouble ||
      type == crtp::ParamType::kFp16) {
    const auto r = crtp::ParamAsFloat(type, value);
    if (!r) return EINVAL;
    v = r.value();
  } else if (t[id].metadata & 0x08) {
    const auto r = crtp::ParamAsUint(type, value);
    if (!r) return EINVAL;
    v = static_cast<double>(r.value());
  } else {
    const auto r = crtp::ParamAsInt(type, value);
    if (!r) return EINVAL;
    v = static_cast<double>(r.value());
  }
  const ParamVar var = t[id].var;
  if (var == ParamVar::kKv || var == ParamVar::kKvz || var == ParamVar::kKp) {
    core::VehicleParams next = believed_;
    if (var == ParamVar::kKv) next.gains.k_vxy_Nspm = v;
    if (var == ParamVar::kKvz) next.gains.k_vz_Nspm = v;
    if (var == ParamVar::kKp) next.gains.k_p_per_s = v;
    if (!core::Validate(next).empty()) {
      ++counters_.param_rejected;  // out of the gain table's range: not applied
      return 0;
    }
    believed_ = next;
    RebuildControllers();
  }
  param_values_[id] = v;
  return 0;
}

void VirtualCrazyflie::RebuildControllers() {
  velocity_ = core::VelocityController(believed_);
  tracking_ = core::TrackingController(believed_);
}

void VirtualCrazyflie::OnParam(const crtp::Message& m, Replies* out) {
  using namespace crtp;  // NOLINT
  std::size_t n = 0;
  const ParamTocEntry* t = ParamToc(&n);
  if (std::holds_alternative<ParamTocInfoRequest>(m)) {
    Reply(ParamTocInfo{static_cast<std::uint16_t>(n), ParamTocCrc()}, out);
    return;
  }
  if (const auto* q = std::get_if<ParamTocItemRequest>(&m)) {
    if (q->index >= n) {
      Packet reply(MakeHeader(Port::kParam, 0, 0));  // out of range: `02` alone
      (void)reply.push_back(2);
      PushReply(reply, out);
      return;
    }
    const ParamTocEntry& e = t[q->index];
    Reply(ParamTocItem{q->index, e.metadata, MakeName(e.group), MakeName(e.name)}, out);
    return;
  }
  auto value_of = [&](std::size_t id) -> ParamValue {
    const auto type = static_cast<ParamType>(t[id].metadata & 0x0F);
    const double v = param_values_[id];
    Result<ParamValue> r = ParamValue{};
    if (type == ParamType::kFloat || type == ParamType::kDouble || type == ParamType::kFp16) {
      r = MakeParamFloat(type, v);
    } else if (t[id].metadata & 0x08) {
      r = MakeParamUint(type, static_cast<std::uint64_t>(v));
    } else {
      r = MakeParamInt(type, static_cast<std::int64_t>(v));
    }
    return r ? r.value() : ParamValue{};
  };
  if (const auto* q = std::get_if<ParamReadRequest>(&m)) {
    if (q->id >= n) {
      Reply(ParamReadReply{q->id, static_cast<std::uint8_t>(ENOENT), {}}, out);
      return;
    }
    Reply(ParamReadReply{q->id, 0, value_of(q->id)}, out);
    return;
  }
  if (const auto* w = std::get_if<ParamWriteRequest>(&m)) {
    if (w->id >= n) {
      ParamValue e;
      (void)e.push_back(static_cast<std::uint8_t>(ENOENT));
      Reply(ParamWriteReply{w->id, e}, out);
      return;
    }
    if (t[w->id].metadata & kParamReadOnly) return;  // param_logic.c: no answer
    if (w->value.size() != ParamTypeSize(t[w->id].metadata & 0x0F)) {
      Reject(Error{ErrorCode::kBadLength, "param write: value size is not the type's"});
      return;
    }
    (void)WriteParam(w->id, w->value);
    Reply(ParamWriteReply{w->id, w->value}, out);  // echoed, as the firmware does
    return;
  }
  if (const auto* s = std::get_if<ParamSetByName>(&m)) {
    std::uint8_t err = ENOENT;
    const int id = FindParam(s->group.view(), s->name.view());
    if (id >= 0) {
      const auto& e = t[id];
      if (static_cast<std::uint8_t>(s->type) != (e.metadata & ~(kParamCore | kParamReadOnly))) {
        err = EINVAL;
      } else if (e.metadata & kParamReadOnly) {
        err = EACCES;
      } else {
        err = WriteParam(static_cast<std::size_t>(id), s->value);
      }
    }
    Reply(ParamSetByNameReply{s->group, s->name, err}, out);
    return;
  }
}

// ------------------------------------------------------------ commander ---

void VirtualCrazyflie::OnSetpoint(const crtp::Message& m, std::int64_t now_ns) {
  const bool was_flying = has_setpoint_ && !stop_ &&
                          (counters_.stage == Stage::kFlying || counters_.stage == Stage::kLevel);
  if (!was_flying) yaw_initialised_ = false;
  stop_ = false;
  has_setpoint_ = true;
  setpoint_valid_from_ns_ = now_ns;
  if (const auto* v = std::get_if<crtp::VelocityWorld>(&m)) {
    if (setpoint_kind_ != SetpointKind::kVelocityWorld) yaw_initialised_ = false;
    setpoint_kind_ = SetpointKind::kVelocityWorld;
    vsp_.v_W_mps = Eigen::Vector3d(v->vx_m_s, v->vy_m_s, v->vz_m_s);
    vsp_.a_ff_W_mps2.setZero();
    vsp_.yaw_rate_radps = static_cast<double>(v->yawrate_dps) * core::kDegToRad;
    return;
  }
  setpoint_kind_ = SetpointKind::kTrack;
  ref_ = core::TrajectorySample{};
  if (const auto* f = std::get_if<crtp::FullState>(&m)) {
    for (int i = 0; i < 3; ++i) {
      const auto k = static_cast<std::size_t>(i);
      ref_.p_W_m[i] = f->p_mm[k] / 1000.0;
      ref_.v_W_mps[i] = f->v_mm_s[k] / 1000.0;
      ref_.a_W_mps2[i] = f->a_mm_s2[k] / 1000.0;
    }
    const auto q = crtp::DecompressQuaternion(f->quat_compressed);
    ref_.yaw_rad = core::YawOf(Eigen::Quaterniond(q[3], q[0], q[1], q[2]));
    ref_.yaw_rate_radps = f->omega_mrad_s[2] / 1000.0;
  } else if (const auto* p = std::get_if<crtp::Position>(&m)) {
    ref_.p_W_m = Eigen::Vector3d(p->x_m, p->y_m, p->z_m);
    ref_.yaw_rad = static_cast<double>(p->yaw_deg) * core::kDegToRad;
  }
}

void VirtualCrazyflie::OnPose(const Eigen::Vector3d& p_W_m, const Eigen::Quaterniond& q_WB,
                              std::int64_t now_ns) {
  core::PoseMeasurement pose;
  // Stamped at receipt; strictly after the last one so two poses between
  // two ticks are both fused.
  pose.capture_ns = has_pose_ ? std::max(now_ns, last_pose_ns_ + 1) : now_ns;
  pose.p_W_m = p_W_m;
  pose.q_WB = q_WB.squaredNorm() > 0 ? q_WB.normalized() : q_WB;
  if (!estimator_.OnPose(pose)) {
    ++counters_.pose_rejected;
    return;
  }
  has_pose_ = true;
  last_pose_ns_ = pose.capture_ns;
}

void VirtualCrazyflie::OnPosition(const Eigen::Vector3d& p_W_m, std::int64_t now_ns) {
  // Position only: the attitude is the filter's own (no attitude innovation).
  core::EstimatorOutput est;
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  if (estimator_.Estimate(now_ns, &est)) q = est.state.q_WB;
  OnPose(p_W_m, q, now_ns);
}

void VirtualCrazyflie::OnImu(const Eigen::Vector3d& gyro_B_radps,
                             const Eigen::Vector3d& accel_B_mps2, std::int64_t t_ns) {
  Boot(t_ns);
  core::ImuMeasurement imu;
  imu.stamp_ns = t_ns;
  imu.gyro_B_radps = gyro_B_radps;
  imu.accel_B_mps2 = accel_B_mps2;
  if (!estimator_.OnImu(imu)) {
    ++counters_.imu_rejected;
    return;
  }
  gyro_B_radps_ = gyro_B_radps;
  accel_B_mps2_ = accel_B_mps2;
  has_imu_ = true;
  last_imu_ns_ = t_ns;
}

Stage VirtualCrazyflie::WatchdogStage(std::int64_t now_ns) {
  if (estop_) return Stage::kEmergencyStop;
  if (locked_) return Stage::kLocked;
  if (!has_setpoint_) return Stage::kIdle;
  if (stop_ || param_values_[ParamIndex(ParamVar::kStop)] != 0) return Stage::kStopped;
  switch (core::StageForAge(now_ns - setpoint_valid_from_ns_, watchdog_timing_)) {
    case core::WatchdogStage::kLocked:
      locked_ = true;  // supervisor.c: locked until a reboot
      return Stage::kLocked;
    case core::WatchdogStage::kLevelHover: return Stage::kLevel;
    default: return Stage::kFlying;
  }
}

Actuation VirtualCrazyflie::Step(std::int64_t now_ns) {
  Boot(now_ns);
  ++counters_.steps;
  const double dt_s =
      stepped_ ? std::clamp(static_cast<double>(now_ns - last_step_ns_) * kNsToS, 0.0, kMaxStepDt_s)
               : 0.0;
  last_step_ns_ = now_ns;
  stepped_ = true;

  if (estop_watchdog_armed_ && now_ns - estop_watchdog_fed_ns_ >= SecondsToNs(params_.estop_watchdog_s))
    LatchEmergencyStop();
  const Stage stage = WatchdogStage(now_ns);

  core::EstimatorOutput est;
  const bool est_ok = static_cast<bool>(estimator_.Estimate(now_ns, &est));
  const double lift_ff_mps2 =
      est_ok ? core::LiftFeedforward_mps2(est.buoyancy_correction_N, believed_.body.mass_kg) : 0.0;

  // Hover thrust from a level state at rest: what holds without an estimate.
  auto hover = [&](double yaw_rad) {
    Eigen::Vector4d h;
    (void)core::HoldLevel(velocity_, yaw_rad, lift_ff_mps2, &h);
    return h;
  };

  Eigen::Vector4d u = Eigen::Vector4d::Zero();
  if (stage == Stage::kFlying) {
    bool ok = false;
    core::ControlOutput c;
    if (est_ok && setpoint_kind_ == SetpointKind::kVelocityWorld) {
      if (!yaw_initialised_) {
        vsp_.yaw_rad = core::YawOf(est.state.q_WB);
        yaw_initialised_ = true;
      } else {
        vsp_.yaw_rad = WrapPi(vsp_.yaw_rad + vsp_.yaw_rate_radps * dt_s);
      }
      core::VelocitySetpoint sp = vsp_;
      sp.a_ff_W_mps2.z() += lift_ff_mps2;
      ok = static_cast<bool>(velocity_.Update(est.state, sp, &c));
      hold_yaw_rad_ = vsp_.yaw_rad;
    } else if (est_ok && setpoint_kind_ == SetpointKind::kTrack) {
      core::VelocitySetpoint sp;
      ok = static_cast<bool>(tracking_.VelocityFor(est.state, ref_, &sp));
      if (ok) {
        sp.a_ff_W_mps2.z() += lift_ff_mps2;
        ok = static_cast<bool>(tracking_.inner().Update(est.state, sp, &c));
      }
      hold_yaw_rad_ = ref_.yaw_rad;
    }
    if (ok) {
      u = c.u_N;
    } else {
      ++counters_.control_rejected;
      u = hover(est_ok ? core::YawOf(est.state.q_WB) : 0.0);
    }
  } else if (stage == Stage::kLevel) {
    if (prev_stage_ != Stage::kLevel && prev_stage_ != Stage::kFlying)
      hold_yaw_rad_ = est_ok ? core::YawOf(est.state.q_WB) : 0.0;
    core::ControlOutput c;
    core::VelocitySetpoint sp;  // zero velocity at the held yaw
    sp.yaw_rad = hold_yaw_rad_;
    sp.a_ff_W_mps2.z() = lift_ff_mps2;
    if (est_ok && velocity_.Update(est.state, sp, &c)) {
      u = c.u_N;
    } else {
      u = hover(hold_yaw_rad_);
    }
  }
  const bool armed = stage == Stage::kFlying || stage == Stage::kLevel;
  (void)estimator_.SetThrustCommand(u, armed);
  if (armed) flying_s_ += dt_s;

  last_.thrust_N = u;
  last_.armed = armed;
  last_.stage = stage;
  counters_.stage = stage;
  prev_stage_ = stage;
  return last_;
}

}  // namespace sblimp::virtual_cf
