#include "sblimp/connection/connection.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <type_traits>
#include <variant>

#include "sblimp/crtp/codec.h"
#include "sblimp/crtp/quantize.h"

namespace sblimp::connection {

namespace {

constexpr std::int64_t kNsPerMs = 1000000;
/// Echo probe period on a link without acks (UDP), ms: two per 1 s quality window.
constexpr std::int64_t kEchoProbePeriod_ms = 500;
constexpr std::uint8_t kEexist = 17;
constexpr std::uint8_t kMinProtocol = 4;  // log and param V2 commands

// Log control commands (cflib log.py), as echoed in LogControlReply.command.
constexpr std::uint8_t kCmdStartLogging = 3;
constexpr std::uint8_t kCmdResetLogging = 5;
constexpr std::uint8_t kCmdCreateBlockV2 = 6;

// The log blocks, by variable name; ids come from the TOC.
enum BlockIndex : std::size_t { kImu = 0, kPosition, kQuaternion, kBattery, kBlockCount };
struct BlockSpec {
  const char* name;
  std::uint8_t block_id;  // 1-based like cflib's LogConfig ids
  std::vector<const char*> vars;
};
const std::array<BlockSpec, kBlockCount>& BlockSpecs() {
  static const std::array<BlockSpec, kBlockCount> specs{{
      {"imu", 1, {"acc.x", "acc.y", "acc.z", "gyro.x", "gyro.y", "gyro.z"}},
      {"position",
       2,
       {"stateEstimate.x", "stateEstimate.y", "stateEstimate.z", "stateEstimate.vx",
        "stateEstimate.vy", "stateEstimate.vz"}},
      {"quaternion",
       3,
       {"stateEstimate.qx", "stateEstimate.qy", "stateEstimate.qz", "stateEstimate.qw"}},
      {"battery", 4, {"pm.vbat"}},
  }};
  return specs;
}

float HalfToFloat(std::uint16_t h) {
  const int sign = (h >> 15) & 1;
  const int exp = (h >> 10) & 0x1F;
  const int mant = h & 0x3FF;
  float v;
  if (exp == 0) {
    v = std::ldexp(static_cast<float>(mant), -24);
  } else if (exp == 31) {
    v = mant == 0 ? INFINITY : NAN;
  } else {
    v = std::ldexp(static_cast<float>(mant | 0x400), exp - 25);
  }
  return sign != 0 ? -v : v;
}

// Reads one little-endian log value of type nibble t at bytes[0..].
float ReadLogValue(std::uint8_t t, const std::uint8_t* b) {
  auto u16 = [b] { return static_cast<std::uint16_t>(b[0] | (b[1] << 8)); };
  auto u32 = [b] {
    return static_cast<std::uint32_t>(b[0]) | (static_cast<std::uint32_t>(b[1]) << 8) |
           (static_cast<std::uint32_t>(b[2]) << 16) | (static_cast<std::uint32_t>(b[3]) << 24);
  };
  switch (static_cast<crtp::LogType>(t)) {
    case crtp::LogType::kUint8: return static_cast<float>(b[0]);
    case crtp::LogType::kUint16: return static_cast<float>(u16());
    case crtp::LogType::kUint32: return static_cast<float>(u32());
    case crtp::LogType::kInt8: return static_cast<float>(static_cast<std::int8_t>(b[0]));
    case crtp::LogType::kInt16: return static_cast<float>(static_cast<std::int16_t>(u16()));
    case crtp::LogType::kInt32: return static_cast<float>(static_cast<std::int32_t>(u32()));
    case crtp::LogType::kFloat: {
      const std::uint32_t bits = u32();
      float f;
      std::memcpy(&f, &bits, sizeof f);
      return f;
    }
    case crtp::LogType::kFp16: return HalfToFloat(u16());
  }
  return 0;
}

std::string Ms(std::int64_t ns) { return std::to_string(ns / kNsPerMs) + " ms"; }

std::string RangeError(const char* field, long long lo, long long hi, long long v) {
  return std::string(field) + ": " + std::to_string(v) + " is outside " + std::to_string(lo) +
         ".." + std::to_string(hi);
}

}  // namespace

const char* ToString(State state) {
  switch (state) {
    case State::kConnecting: return "connecting";
    case State::kConnected: return "connected";
    case State::kLost: return "lost";
  }
  return "?";
}

std::string ConnectionOptions::Validate() const {
  struct Check {
    const char* name;
    long long value, lo, hi;
  };
  const Check checks[] = {
      {"controller", controller, -1, 5},
      {"imu_period_ms", imu_period_ms, 10, 2550},
      {"estimate_period_ms", estimate_period_ms, 10, 2550},
      {"battery_period_ms", battery_period_ms, 10, 2550},
      {"setpoint_resend_ms", setpoint_resend_ms, 10, 450},
      {"keepalive_ms", keepalive_ms, 10, 60000},
      {"link_timeout_ms", link_timeout_ms, 50, 600000},
      {"log_stall_ms", log_stall_ms, 0, 600000},
      {"reconnect_backoff_ms", reconnect_backoff_ms, 0, 600000},
      {"reconnect_backoff_max_ms", reconnect_backoff_max_ms, reconnect_backoff_ms, 600000},
      {"request_timeout_ms", request_timeout_ms, 5, 10000},
      {"request_retries", request_retries, 0, 1000},
      {"receive_wait_ms", receive_wait_ms, 0, 5},
      {"max_packets_per_poll", max_packets_per_poll, 1, 10000},
      {"poll_budget_ms", poll_budget_ms, 1, 100},
  };
  for (const Check& c : checks) {
    if (c.value < c.lo || c.value > c.hi) return RangeError(c.name, c.lo, c.hi, c.value);
  }
  const int slowest_block_ms =
      std::max({log_imu ? imu_period_ms : 0, log_estimate ? estimate_period_ms : 0,
                log_battery ? battery_period_ms : 0});
  if (log_stall_ms > 0 && log_stall_ms < 2 * slowest_block_ms)
    return "log_stall_ms: " + std::to_string(log_stall_ms) +
           " is under twice the slowest enabled log block's period (" +
           std::to_string(slowest_block_ms) + " ms); use 0 to turn the check off";
  for (std::size_t i = 0; i < param_writes.size(); ++i) {
    const auto& [name, value] = param_writes[i];
    const std::string field = "param_writes[" + std::to_string(i) + "]";
    const auto dot = name.find('.');
    crtp::Name g, n;
    if (dot == std::string::npos || !crtp::Name::Make(name.substr(0, dot), &g) ||
        !crtp::Name::Make(name.substr(dot + 1), &n)) {
      return field + ": \"" + name + "\" is not group.name";
    }
    if (!std::isfinite(value)) return field + ": value of " + name + " is not finite";
  }
  return "";
}

// ---------------------------------------------------------------------------

struct Connection::Impl {
  enum class Step : std::uint8_t {
    kProbe,
    kLogTocInfo,
    kLogTocItems,
    kParamTocInfo,
    kParamTocItems,
    kParamWrites,
    kLogReset,
    kBlockCreate,
    kBlockStart,
    kDone,
  };

  struct Pending {
    bool active = false;
    crtp::Packet packet;
    std::int64_t sent_ns = 0;     // Poll time of the last (re)send, for timeouts
    std::int64_t rtt_start = 0;   // clock (or Poll) time of the first send
    int resends = 0;
    const char* what = "";
  };

  struct Block {
    bool wanted = false;
    bool active = false;
    std::vector<crtp::LogBlockEntry> entries;
    std::vector<std::uint8_t> types;  // low nibbles, for decoding
    std::size_t bytes = 0;
  };

  struct ParamWrite {
    std::string name;
    std::uint16_t id = 0;
    crtp::ParamValue value;
  };

  ConnectionOptions opt;
  LinkFactory factory;
  TocCache cache;
  std::unique_ptr<link::CrtpLink> link;
  std::unique_ptr<link::CrtpLink> initial_link;  // adopted by the first Poll, which knows the time

  ImuCallback on_imu;
  EstimateCallback on_estimate;
  BatteryCallback on_battery;
  ConsoleCallback on_console;
  StateCallback on_state;
  Clock clock;

  Status st;
  Toc log_toc, param_toc;

  // Connect sequence.
  Step step = Step::kProbe;
  Pending pending;
  std::uint16_t toc_index = 0;  // item being requested
  std::vector<ParamWrite> writes;
  std::size_t write_index = 0;
  std::size_t block_cursor = 0;  // block being created/started
  std::array<Block, kBlockCount> blocks;

  // Timing.
  std::int64_t now_ns = 0;
  bool opened_once = false;
  bool had_loss = false;
  bool reopen_pending = false;  // the next successful connect is a reconnect
  std::int64_t reconnect_at_ns = 0;
  std::int64_t backoff_ns = 0;
  std::int64_t last_uplink_ns = 0;
  std::int64_t last_echo_probe_ns = 0;
  bool link_has_acks = true;  // the current link's medium acks (radio), per its counters
  std::int64_t last_downlink_ns = 0;
  std::int64_t last_log_ns = 0;  // the last log record, or kConnected's start
  // The last e-stop's packets, repeated by Poll on a link without acks:
  // a starved SITL firmware's 5-deep receive queue has dropped one.
  std::vector<crtp::Packet> estop_packets;
  std::int64_t estop_repeat_until_ns = 0;
  std::int64_t estop_last_ns = 0;
  bool ping_outstanding = false;
  std::int64_t ping_sent_ns = 0;
  std::int64_t ping_rtt_start = 0;

  // Setpoint re-send.
  bool setpoint_valid = false;
  crtp::Packet setpoint;
  std::int64_t setpoint_until_ns = 0;
  std::int64_t setpoint_last_ns = 0;

  // Telemetry.
  bool ts_have = false;
  std::uint32_t ts_last_raw = 0;
  std::int64_t ts_last = 0;
  bool have_position = false;
  EstimateSample latest;

  // Link quality snapshots.
  bool snap_have = false;
  std::int64_t snap_ns = 0;
  link::LinkCounters snap;

  Impl(ConnectionOptions o, LinkFactory f)
      : opt(std::move(o)),
        factory(std::move(f)),
        cache(opt.toc_cache ? (opt.toc_cache_dir.empty() ? DefaultTocCacheDir() : opt.toc_cache_dir)
                            : std::string()) {
    backoff_ns = static_cast<std::int64_t>(opt.reconnect_backoff_ms) * kNsPerMs;
    const int periods[kBlockCount] = {opt.imu_period_ms, opt.estimate_period_ms,
                                      opt.estimate_period_ms, opt.battery_period_ms};
    const bool wanted[kBlockCount] = {opt.log_imu, opt.log_estimate, opt.log_estimate,
                                      opt.log_battery};
    for (std::size_t i = 0; i < kBlockCount; ++i) {
      BlockStatus b;
      b.name = BlockSpecs()[i].name;
      b.block_id = BlockSpecs()[i].block_id;
      b.period_ms = periods[i] / 10 * 10;
      b.reason = wanted[i] ? "not created yet" : "disabled by options";
      blocks[i].wanted = wanted[i];
      st.blocks.push_back(b);
    }
  }

  std::int64_t Stamp() const { return clock ? clock() : now_ns; }

  void SetState(State s, std::string reason) {
    const bool changed = s != st.state;
    st.state = s;
    st.reason = std::move(reason);
    if (changed && on_state) on_state(s, st.reason);
  }

  // --- sending ---------------------------------------------------------------

  bool SendPacket(const crtp::Packet& p) {
    if (!link) return false;
    const link::LinkOutcome r = link->Send(p);
    last_uplink_ns = now_ns;
    if (r == link::LinkOutcome::kError) {
      ++st.counters.send_errors;
      return false;
    }
    return true;
  }

  // Before the probe answers, encode for the newest protocol: the probe and
  // the null packet do not depend on it.
  std::uint8_t Version() const {
    return st.protocol_version < 0 ? crtp::kLatestProtocolVersion
                                   : static_cast<std::uint8_t>(st.protocol_version);
  }

  bool SendMessage(const crtp::Message& m) {
    const auto enc = crtp::Encode(m, Version());
    if (!enc.ok()) return false;
    return SendPacket(enc.value());
  }

  void Request(const crtp::Message& m, const char* what) {
    const auto enc = crtp::Encode(m, Version());
    pending = Pending{};
    pending.what = what;
    if (!enc.ok()) {
      // Cannot happen for the requests we build; fail the attempt loudly.
      Lose(std::string("cannot encode ") + what + ": " + enc.error().reason);
      return;
    }
    pending.active = true;
    pending.packet = enc.value();
    pending.sent_ns = now_ns;
    pending.rtt_start = Stamp();
    SendPacket(pending.packet);
  }

  // The reply to the pending request arrived.
  void Answered() {
    if (pending.active && pending.resends == 0) {
      st.link.rtt_s = static_cast<double>(Stamp() - pending.rtt_start) * 1e-9;
    }
    pending.active = false;
  }

  void CheckRequestTimeout() {
    if (!pending.active) return;
    if (now_ns - pending.sent_ns < static_cast<std::int64_t>(opt.request_timeout_ms) * kNsPerMs) {
      return;
    }
    if (pending.resends >= opt.request_retries) {
      Lose(std::string("no reply to ") + pending.what + " after " +
           std::to_string(pending.resends + 1) + " tries");
      return;
    }
    ++pending.resends;
    ++st.counters.request_resends;
    if (step == Step::kLogTocItems) ++st.log_toc.items_requested;
    if (step == Step::kParamTocItems) ++st.param_toc.items_requested;
    pending.sent_ns = now_ns;
    SendPacket(pending.packet);
  }

  // --- lifecycle ---------------------------------------------------------------

  void ResetPerConnection() {
    st.protocol_version = -1;
    st.log_toc = TocStatus{};
    st.param_toc = TocStatus{};
    st.warnings.clear();
    st.blocks_active = 0;
    log_toc = Toc{};
    param_toc = Toc{};
    pending = Pending{};
    writes.clear();
    write_index = 0;
    block_cursor = 0;
    for (std::size_t i = 0; i < kBlockCount; ++i) {
      blocks[i].active = false;
      blocks[i].entries.clear();
      blocks[i].types.clear();
      blocks[i].bytes = 0;
      st.blocks[i].active = false;
      st.blocks[i].reason = blocks[i].wanted ? "not created yet" : "disabled by options";
    }
    ts_have = false;
    have_position = false;
    latest = EstimateSample{};
    ping_outstanding = false;
    snap_have = false;
    st.link.ack_rate = -1;
    st.link.ack_source = AckSource::kNone;
    st.link.echo_rtt_s = -1;
    st.link.tx_packets_per_s = st.link.rx_packets_per_s = 0;
    st.link.retries_last_s = 0;
  }

  void Adopt(std::unique_ptr<link::CrtpLink> l) {
    link = std::move(l);
    link_has_acks = link->counters().has_acks;
    ResetPerConnection();
    st.uri = link->uri();
    last_downlink_ns = now_ns;
    last_uplink_ns = now_ns;
    SetState(State::kConnecting, "probing the protocol version");
    step = Step::kProbe;
    Request(crtp::ProtocolVersionRequest{}, "the protocol version probe");
  }

  void Open() {
    if (reopen_pending) ++st.counters.reconnect_attempts;
    link::OpenedLink opened = factory ? factory() : link::OpenedLink{nullptr, "no link factory"};
    if (!opened.link) {
      ScheduleReopen("cannot open the link: " + opened.error);
      return;
    }
    Adopt(std::move(opened.link));
  }

  void ScheduleReopen(std::string reason) {
    reconnect_at_ns = now_ns + backoff_ns;
    reason += "; reopening in " + Ms(backoff_ns);
    backoff_ns = std::min(backoff_ns * 2,
                          static_cast<std::int64_t>(opt.reconnect_backoff_max_ms) * kNsPerMs);
    reopen_pending = true;
    SetState(State::kLost, std::move(reason));
  }

  void Lose(std::string reason) {
    if (link) {
      const link::LinkCounters c = link->counters();
      st.link.counters = c;
    }
    link.reset();
    pending = Pending{};
    for (std::size_t i = 0; i < kBlockCount; ++i) {
      if (blocks[i].active) st.blocks[i].reason = "link lost";
      blocks[i].active = false;
      st.blocks[i].active = false;
    }
    st.blocks_active = 0;
    had_loss = true;
    ScheduleReopen(std::move(reason));
  }

  const char* StepName() const {
    switch (step) {
      case Step::kProbe: return "probing the protocol version";
      case Step::kLogTocInfo: return "asking for the log TOC info";
      case Step::kLogTocItems: return "downloading the log TOC";
      case Step::kParamTocInfo: return "asking for the param TOC info";
      case Step::kParamTocItems: return "downloading the param TOC";
      case Step::kParamWrites: return "writing params";
      case Step::kLogReset: return "resetting log blocks";
      case Step::kBlockCreate: return "creating log blocks";
      case Step::kBlockStart: return "starting log blocks";
      case Step::kDone: return "connected";
    }
    return "?";
  }

  // --- connect sequence ----------------------------------------------------------

  void OnVersion(std::uint8_t v) {
    Answered();
    st.protocol_version = v;
    if (v < kMinProtocol) {
      Lose("protocol version " + std::to_string(v) + " is older than " +
           std::to_string(kMinProtocol) + " (no log/param V2)");
      return;
    }
    step = Step::kLogTocInfo;
    st.reason = StepName();
    Request(crtp::LogTocInfoRequest{}, "the log TOC info request");
  }

  // Shared by the log and param TOCs.
  void OnTocInfo(TocKind kind, std::uint16_t count, std::uint32_t crc) {
    Answered();
    TocStatus& ts = kind == TocKind::kLog ? st.log_toc : st.param_toc;
    Toc& toc = kind == TocKind::kLog ? log_toc : param_toc;
    ts.count = count;
    ts.crc = crc;
    toc = Toc{};
    toc.crc = crc;
    bool corrupt = false;
    std::optional<Toc> cached = cache.Load(kind, crc, &corrupt);
    if (cached && cached->items.size() != count) {
      cached.reset();
      corrupt = true;
    }
    if (corrupt) {
      st.warnings.push_back(std::string(ToString(kind)) + " TOC cache file " +
                            cache.PathFor(kind, crc) + " was corrupt; downloading again");
    }
    if (cached) {
      toc = std::move(*cached);
      ts.from_cache = true;
      TocDone(kind);
      return;
    }
    if (count == 0) {
      StoreToc(kind);
      TocDone(kind);
      return;
    }
    step = kind == TocKind::kLog ? Step::kLogTocItems : Step::kParamTocItems;
    st.reason = StepName();
    toc_index = 0;
    RequestTocItem(kind);
  }

  void RequestTocItem(TocKind kind) {
    if (kind == TocKind::kLog) {
      ++st.log_toc.items_requested;
      Request(crtp::LogTocItemRequest{toc_index}, "a log TOC item request");
    } else {
      ++st.param_toc.items_requested;
      Request(crtp::ParamTocItemRequest{toc_index}, "a param TOC item request");
    }
  }

  void OnTocItem(TocKind kind, std::uint16_t id, std::uint8_t type, const crtp::Name& group,
                 const crtp::Name& name) {
    if (id != toc_index) {  // a late duplicate of an earlier item (cflib ignores it too)
      ++st.counters.ignored_packets;
      return;
    }
    Answered();
    Toc& toc = kind == TocKind::kLog ? log_toc : param_toc;
    const TocStatus& ts = kind == TocKind::kLog ? st.log_toc : st.param_toc;
    toc.items.push_back(TocItem{id, type, std::string(group.view()), std::string(name.view())});
    if (toc.items.size() < ts.count) {
      ++toc_index;
      RequestTocItem(kind);
      return;
    }
    StoreToc(kind);
    TocDone(kind);
  }

  void StoreToc(TocKind kind) {
    std::string err;
    if (!cache.Store(kind, kind == TocKind::kLog ? log_toc : param_toc, &err)) {
      st.warnings.push_back(std::string("TOC cache: ") + err);
    }
  }

  void TocDone(TocKind kind) {
    (kind == TocKind::kLog ? st.log_toc : st.param_toc).known = true;
    if (kind == TocKind::kLog) {
      step = Step::kParamTocInfo;
      st.reason = StepName();
      Request(crtp::ParamTocInfoRequest{}, "the param TOC info request");
    } else {
      StartParamWrites();
    }
  }

  void PlanWrite(const std::string& full, double value) {
    const TocItem* item = param_toc.Find(full);
    if (item == nullptr) {
      st.warnings.push_back("param " + full + " is not in the param TOC; not written");
      return;
    }
    if ((item->type & crtp::kParamReadOnly) != 0) {
      st.warnings.push_back("param " + full + " is read-only; not written");
      return;
    }
    const auto type = static_cast<crtp::ParamType>(item->type & 0x0F);
    crtp::Result<crtp::ParamValue> v = crtp::Error{crtp::ErrorCode::kBadValue, "param type"};
    switch (type) {
      case crtp::ParamType::kFloat:
      case crtp::ParamType::kDouble: v = crtp::MakeParamFloat(type, value); break;
      case crtp::ParamType::kFp16: break;  // no writer for half floats
      default:
        if (value != std::floor(value)) {
          v = crtp::Error{crtp::ErrorCode::kBadValue, "integer param given a fraction"};
        } else if ((item->type & 0x08) != 0) {
          v = value < 0 ? crtp::Result<crtp::ParamValue>(
                              crtp::Error{crtp::ErrorCode::kOutOfRange, "negative"})
                        : crtp::MakeParamUint(type, static_cast<std::uint64_t>(value));
        } else {
          v = crtp::MakeParamInt(type, static_cast<std::int64_t>(value));
        }
    }
    if (!v.ok()) {
      st.warnings.push_back("param " + full + ": value " + std::to_string(value) +
                            " does not fit its type (" + v.error().reason + "); not written");
      return;
    }
    writes.push_back(ParamWrite{full, item->id, v.value()});
  }

  void StartParamWrites() {
    writes.clear();
    write_index = 0;
    if (opt.controller >= 0) PlanWrite("stabilizer.controller", opt.controller);
    for (const auto& [name, value] : opt.param_writes) PlanWrite(name, value);
    step = Step::kParamWrites;
    st.reason = StepName();
    NextParamWrite();
  }

  void NextParamWrite() {
    if (write_index >= writes.size()) {
      step = Step::kLogReset;
      st.reason = StepName();
      Request(crtp::LogReset{}, "the log reset");
      return;
    }
    const ParamWrite& w = writes[write_index];
    Request(crtp::ParamWriteRequest{w.id, w.value}, "a param write");
  }

  void OnParamWriteReply(const crtp::ParamWriteReply& r) {
    if (write_index >= writes.size() || r.id != writes[write_index].id) return;
    Answered();
    if (r.value != writes[write_index].value) {
      st.warnings.push_back("param " + writes[write_index].name +
                            ": the firmware did not echo the value written");
    }
    ++write_index;
    NextParamWrite();
  }

  // Looks the block's variables up by name and builds its entries.
  bool PlanBlock(std::size_t i) {
    Block& b = blocks[i];
    BlockStatus& bs = st.blocks[i];
    std::string missing;
    for (const char* var : BlockSpecs()[i].vars) {
      const TocItem* item = log_toc.Find(var);
      if (item == nullptr) {
        missing += missing.empty() ? var : std::string(", ") + var;
        continue;
      }
      const std::uint8_t t = item->type & 0x0F;
      const std::size_t size = crtp::LogTypeSize(t);
      if (size == 0) {
        missing += std::string(missing.empty() ? "" : ", ") + var + " (unknown type)";
        continue;
      }
      b.entries.push_back(crtp::LogBlockEntry{static_cast<std::uint8_t>(t | (t << 4)), item->id});
      b.types.push_back(t);
      b.bytes += size;
    }
    if (!missing.empty()) {
      bs.reason = "not in the log TOC: " + missing;
    } else if (b.bytes > crtp::kMaxLogBlockBytes) {
      bs.reason = "more than 26 data bytes";
    } else {
      return true;
    }
    st.warnings.push_back(bs.name + " block skipped: " + bs.reason);
    b.entries.clear();
    b.types.clear();
    b.bytes = 0;
    return false;
  }

  void NextBlock() {
    while (block_cursor < kBlockCount) {
      if (blocks[block_cursor].wanted && PlanBlock(block_cursor)) {
        crtp::LogCreateBlock m;
        m.block_id = st.blocks[block_cursor].block_id;
        for (const auto& e : blocks[block_cursor].entries) m.entries.push_back(e);
        step = Step::kBlockCreate;
        st.reason = StepName();
        Request(m, "a log block create");
        return;
      }
      ++block_cursor;
    }
    Connected();
  }

  void BlockFailed(const std::string& why) {
    st.blocks[block_cursor].reason = why;
    st.warnings.push_back(st.blocks[block_cursor].name + " block skipped: " + why);
    ++block_cursor;
    NextBlock();
  }

  void OnLogControl(const crtp::LogControlReply& r) {
    if (step == Step::kLogReset) {
      if (r.command != kCmdResetLogging) return;
      Answered();
      if (r.error_code != 0) {
        st.warnings.push_back("log reset answered errno " + std::to_string(r.error_code));
      }
      block_cursor = 0;
      NextBlock();
      return;
    }
    if (block_cursor >= kBlockCount || r.block_id != st.blocks[block_cursor].block_id) return;
    if (step == Step::kBlockCreate && r.command == kCmdCreateBlockV2) {
      Answered();
      if (r.error_code != 0 && r.error_code != kEexist) {
        BlockFailed("create refused, errno " + std::to_string(r.error_code));
        return;
      }
      step = Step::kBlockStart;
      st.reason = StepName();
      const int period_10ms = std::clamp(st.blocks[block_cursor].period_ms / 10, 1, 255);
      Request(crtp::LogStartBlock{st.blocks[block_cursor].block_id,
                                  static_cast<std::uint8_t>(period_10ms)},
              "a log block start");
      return;
    }
    if (step == Step::kBlockStart && r.command == kCmdStartLogging) {
      Answered();
      if (r.error_code != 0) {
        BlockFailed("start refused, errno " + std::to_string(r.error_code));
        return;
      }
      blocks[block_cursor].active = true;
      st.blocks[block_cursor].active = true;
      st.blocks[block_cursor].reason.clear();
      ++st.blocks_active;
      ++block_cursor;
      NextBlock();
    }
  }

  void Connected() {
    step = Step::kDone;
    pending = Pending{};
    ++st.counters.connects;
    if (had_loss) ++st.counters.reconnects;
    reopen_pending = false;
    backoff_ns = static_cast<std::int64_t>(opt.reconnect_backoff_ms) * kNsPerMs;
    std::string reason = "connected, protocol " + std::to_string(st.protocol_version) + ", " +
                         std::to_string(st.blocks_active) + " log blocks";
    if (!st.warnings.empty()) reason += " (" + std::to_string(st.warnings.size()) + " warnings)";
    last_log_ns = now_ns;
    SetState(State::kConnected, reason);
  }

  // --- downlink ----------------------------------------------------------------

  std::int64_t Unwrap(std::uint32_t raw) {
    raw &= 0xFFFFFFu;
    if (!ts_have) {
      ts_have = true;
      ts_last_raw = raw;
      ts_last = raw;
      return ts_last;
    }
    // Signed 24-bit difference: tolerates small reordering across blocks.
    std::int32_t d = static_cast<std::int32_t>((raw - ts_last_raw) & 0xFFFFFFu);
    if (d >= (1 << 23)) d -= (1 << 24);
    ts_last += d;
    ts_last_raw = raw;
    return ts_last;
  }

  void OnLogData(const crtp::LogData& d) {
    std::size_t i = 0;
    while (i < kBlockCount && st.blocks[i].block_id != d.block_id) ++i;
    if (i == kBlockCount || !blocks[i].active) {
      ++st.counters.ignored_packets;  // a block of an earlier session, or not ours
      return;
    }
    const Block& b = blocks[i];
    if (d.values.size() != b.bytes) {
      ++st.counters.decode_errors;
      return;
    }
    float v[6] = {};
    std::size_t off = 0;
    for (std::size_t k = 0; k < b.types.size() && k < 6; ++k) {
      v[k] = ReadLogValue(b.types[k], d.values.data() + off);
      off += crtp::LogTypeSize(b.types[k]);
    }
    const std::int64_t fw_ms = Unwrap(d.timestamp_ms);
    last_log_ns = now_ns;
    ++st.counters.log_packets;
    ++st.blocks[i].packets;
    switch (i) {
      case kImu: {
        ImuSample s{fw_ms, {v[0], v[1], v[2]}, {v[3], v[4], v[5]}, now_ns};
        if (on_imu) on_imu(s);
        break;
      }
      case kPosition: {
        latest.p_m = {v[0], v[1], v[2]};
        latest.v_mps = {v[3], v[4], v[5]};
        latest.position_firmware_ms = fw_ms;
        latest.has_position = true;
        if (!blocks[kQuaternion].active) {
          EstimateSample s = latest;
          s.firmware_ms = fw_ms;
          s.has_quaternion = false;
          s.q_xyzw = {0, 0, 0, 1};
          s.host_ns = now_ns;
          if (on_estimate) on_estimate(s);
        }
        break;
      }
      case kQuaternion: {
        EstimateSample s = latest;
        s.q_xyzw = {v[0], v[1], v[2], v[3]};
        s.has_quaternion = true;
        s.firmware_ms = fw_ms;
        s.host_ns = now_ns;
        if (on_estimate) on_estimate(s);
        break;
      }
      case kBattery: {
        BatterySample s{fw_ms, v[0], now_ns};
        if (on_battery) on_battery(s);
        break;
      }
      default: break;
    }
  }

  void Handle(const crtp::Packet& p) {
    const auto dec = crtp::Decode(p, crtp::Direction::kFromCrazyflie);
    if (!dec.ok()) {
      const crtp::ErrorCode c = dec.error().code;
      if (c == crtp::ErrorCode::kUnknownPort || c == crtp::ErrorCode::kUnsupportedPort ||
          c == crtp::ErrorCode::kUnknownChannel || c == crtp::ErrorCode::kUnknownType) {
        ++st.counters.ignored_packets;  // traffic we have no use for (mem, ...)
      } else {
        ++st.counters.decode_errors;
        st.last_decode_error = dec.error().reason;
      }
      return;
    }
    const crtp::Message& m = dec.value();
    if (const auto* d = std::get_if<crtp::LogData>(&m)) {
      OnLogData(*d);
      return;
    }
    if (const auto* v = std::get_if<crtp::ProtocolVersionReply>(&m)) {
      if (step == Step::kProbe && pending.active) {
        OnVersion(v->version);
      } else if (ping_outstanding) {
        ping_outstanding = false;
        st.link.rtt_s = static_cast<double>(Stamp() - ping_rtt_start) * 1e-9;
      }
      return;
    }
    if (const auto* c = std::get_if<crtp::ConsoleText>(&m)) {
      if (on_console) {
        on_console(std::string_view(reinterpret_cast<const char*>(c->text.data()), c->text.size()));
      }
      return;
    }
    bool used = false;
    switch (step) {
      case Step::kLogTocInfo:
        if (const auto* i = std::get_if<crtp::LogTocInfo>(&m)) {
          used = true;
          OnTocInfo(TocKind::kLog, i->count, i->crc);
        }
        break;
      case Step::kLogTocItems:
        if (const auto* i = std::get_if<crtp::LogTocItem>(&m)) {
          used = true;
          OnTocItem(TocKind::kLog, i->id, i->type, i->group, i->name);
        }
        break;
      case Step::kParamTocInfo:
        if (const auto* i = std::get_if<crtp::ParamTocInfo>(&m)) {
          used = true;
          OnTocInfo(TocKind::kParam, i->count, i->crc);
        }
        break;
      case Step::kParamTocItems:
        if (const auto* i = std::get_if<crtp::ParamTocItem>(&m)) {
          used = true;
          OnTocItem(TocKind::kParam, i->id, i->metadata, i->group, i->name);
        }
        break;
      case Step::kParamWrites:
        if (const auto* r = std::get_if<crtp::ParamWriteReply>(&m)) {
          used = true;
          OnParamWriteReply(*r);
        }
        break;
      case Step::kLogReset:
      case Step::kBlockCreate:
      case Step::kBlockStart:
        if (const auto* r = std::get_if<crtp::LogControlReply>(&m)) {
          used = true;
          OnLogControl(*r);
        }
        break;
      default: break;
    }
    if (!used) ++st.counters.ignored_packets;
  }

  // --- per-Poll housekeeping -------------------------------------------------

  void UpdateQuality() {
    if (!link) return;
    const link::LinkCounters c = link->counters();
    st.link.counters = c;
    st.link.retries = c.attempts >= c.packets_sent ? c.attempts - c.packets_sent : 0;
    st.link.send_failures = c.send_failures;
    if (!snap_have) {
      snap_have = true;
      snap_ns = now_ns;
      snap = c;
      return;
    }
    if (now_ns - snap_ns < 1000 * kNsPerMs) return;
    const std::uint64_t d_att = c.attempts - snap.attempts;
    const std::uint64_t d_ack = c.acked - snap.acked;
    const std::uint64_t d_sent = c.packets_sent - snap.packets_sent;
    const double window_s = static_cast<double>(now_ns - snap_ns) * 1e-9;
    st.link.tx_packets_per_s = static_cast<double>(d_sent) / window_s;
    st.link.rx_packets_per_s =
        static_cast<double>(c.packets_received - snap.packets_received) / window_s;
    if (c.has_acks) {
      st.link.ack_source = AckSource::kRadioAcks;
      st.link.ack_rate =
          d_att == 0 ? -1.0 : static_cast<double>(d_ack) / static_cast<double>(d_att);
    } else {
      // No acks (UDP): the share of null packets echoed, once the peer has
      // shown it echoes at all (CrazySim's plugin does; a bare firmware or a
      // double may not, and then nothing is known: -1, not a made-up 1).
      const std::uint64_t d_req = c.echo_requests - snap.echo_requests;
      const std::uint64_t d_rep = c.echo_replies - snap.echo_replies;
      const bool echoes = c.echo_replies > 0 && d_req > 0;
      st.link.ack_source = echoes ? AckSource::kNullEchoes : AckSource::kNone;
      st.link.ack_rate =
          echoes ? std::min(1.0, static_cast<double>(d_rep) / static_cast<double>(d_req)) : -1.0;
    }
    st.link.echo_rtt_s = c.echo_rtt_s;
    st.link.retries_last_s = d_att >= d_sent ? d_att - d_sent : 0;
    snap_ns = now_ns;
    snap = c;
  }

  void Poll(std::int64_t now) {
    now_ns = std::max(now_ns, now);
    if (!link && initial_link) {
      opened_once = true;
      Adopt(std::move(initial_link));
    }
    if (!link) {
      if (!opened_once || now_ns >= reconnect_at_ns) {
        opened_once = true;
        Open();
      }
      if (!link) return;
    }
    if (link->lost()) {
      Lose("the link reports the Crazyflie lost");
      return;
    }
    CheckRequestTimeout();
    const std::int64_t budget_end =
        clock ? clock() + static_cast<std::int64_t>(opt.poll_budget_ms) * kNsPerMs : 0;
    for (int i = 0; link && i < opt.max_packets_per_poll; ++i) {
      if (clock && i > 0 && clock() >= budget_end) break;
      crtp::Packet p;
      const link::LinkOutcome r = link->Receive(&p, i == 0 ? opt.receive_wait_ms : 0);
      if (r != link::LinkOutcome::kOk) break;
      last_downlink_ns = now_ns;
      Handle(p);
    }
    if (!link) return;
    const std::int64_t timeout_ns = static_cast<std::int64_t>(opt.link_timeout_ms) * kNsPerMs;
    if (now_ns - last_downlink_ns >= timeout_ns) {
      Lose(std::string("no downlink packet for ") + Ms(now_ns - last_downlink_ns) + " (" +
           (st.state == State::kConnected ? "connected" : StepName()) + ")");
      return;
    }
    if (st.state == State::kConnected && st.blocks_active > 0 && opt.log_stall_ms > 0 &&
        now_ns - last_log_ns >= static_cast<std::int64_t>(opt.log_stall_ms) * kNsPerMs) {
      ++st.counters.log_stalls;
      Lose("no log record for " + Ms(now_ns - last_log_ns) + " with " +
           std::to_string(st.blocks_active) + " log blocks active (rebooted?)");
      return;
    }
    // Re-send only once this link's protocol is known (it picks the encoding).
    if (setpoint_valid && st.protocol_version >= 0) {
      if (now_ns >= setpoint_until_ns) {
        setpoint_valid = false;  // expired: let the firmware's watchdog act
      } else if (now_ns - setpoint_last_ns >=
                 static_cast<std::int64_t>(opt.setpoint_resend_ms) * kNsPerMs) {
        setpoint_last_ns = now_ns;
        if (SendPacket(setpoint)) ++st.counters.setpoint_resends;
      }
    }
    if (!estop_packets.empty() && !link_has_acks && now_ns < estop_repeat_until_ns &&
        now_ns - estop_last_ns >= Connection::kEstopRepeat_ms * kNsPerMs) {
      estop_last_ns = now_ns;
      for (const crtp::Packet& p : estop_packets)
        if (SendPacket(p)) ++st.counters.estop_resends;
    }
    if (st.state == State::kConnected && now_ns - last_downlink_ns >= timeout_ns / 2 &&
        (!ping_outstanding ||
         now_ns - ping_sent_ns >= static_cast<std::int64_t>(opt.request_timeout_ms) * kNsPerMs)) {
      // Quiet downlink (no log block running?): ask something that is always answered.
      ping_outstanding = true;
      ping_sent_ns = now_ns;
      ping_rtt_start = Stamp();
      ++st.counters.pings;
      SendMessage(crtp::ProtocolVersionRequest{});
    }
    if (link && now_ns - last_uplink_ns >= static_cast<std::int64_t>(opt.keepalive_ms) * kNsPerMs) {
      ++st.counters.keepalives;
      last_echo_probe_ns = now_ns;
      SendMessage(crtp::NullPacket{});
    } else if (link && !link_has_acks &&
               now_ns - last_echo_probe_ns >= kEchoProbePeriod_ms * kNsPerMs) {
      // No acks on this medium: a null packet twice a second, whose echo
      // is the link quality measure (even while setpoints keep it busy).
      ++st.counters.echo_probes;
      last_echo_probe_ns = now_ns;
      SendMessage(crtp::NullPacket{});
    }
    UpdateQuality();
  }
};

// ---------------------------------------------------------------------------

namespace {
ConnectionOptions Checked(ConnectionOptions o) {
  const std::string err = o.Validate();
  if (!err.empty()) throw std::invalid_argument("ConnectionOptions: " + err);
  return o;
}
}  // namespace

Connection::Connection(ConnectionOptions options, LinkFactory factory)
    : impl_(std::make_unique<Impl>(Checked(std::move(options)), std::move(factory))) {
  impl_->SetState(State::kConnecting, "not opened yet: the first Poll opens the link");
}

Connection::Connection(ConnectionOptions options, std::unique_ptr<link::CrtpLink> link,
                       LinkFactory factory)
    : Connection(std::move(options), std::move(factory)) {
  impl_->initial_link = std::move(link);
}

// cflib's close_link sends a stop setpoint before it closes; a client that
// just goes quiet leaves the motors at their last command until the
// firmware's 500 ms / 2 s watchdog. So no Connection lets go of an open link
// without one, whatever path destroys it (end of run, signal, exception).
Connection::~Connection() {
  if (impl_ && impl_->link) StopMotors();
}

Connection::LinkFactory Connection::FactoryFor(link::LinkUri uri) {
  return [uri = std::move(uri)] { return link::OpenLink(uri); };
}

void Connection::set_imu_callback(ImuCallback cb) { impl_->on_imu = std::move(cb); }
void Connection::set_estimate_callback(EstimateCallback cb) { impl_->on_estimate = std::move(cb); }
void Connection::set_battery_callback(BatteryCallback cb) { impl_->on_battery = std::move(cb); }
void Connection::set_console_callback(ConsoleCallback cb) { impl_->on_console = std::move(cb); }
void Connection::set_state_callback(StateCallback cb) { impl_->on_state = std::move(cb); }
void Connection::set_clock(Clock clock) { impl_->clock = std::move(clock); }

void Connection::Poll(std::int64_t now_ns) { impl_->Poll(now_ns); }

bool Connection::SendSetpoint(const crtp::Message& m, std::int64_t now_ns,
                              std::int64_t valid_for_ns) {
  Impl& d = *impl_;
  d.now_ns = std::max(d.now_ns, now_ns);
  if (!d.link || d.st.protocol_version < 0 ||
      crtp::DirectionOf(m) != crtp::Direction::kToCrazyflie) {
    ++d.st.counters.setpoints_rejected;
    return false;
  }
  const auto enc = crtp::Encode(m, static_cast<std::uint8_t>(d.st.protocol_version));
  if (!enc.ok()) {
    ++d.st.counters.setpoints_rejected;
    return false;
  }
  d.setpoint = enc.value();
  d.setpoint_valid = valid_for_ns > 0;
  d.setpoint_until_ns = now_ns + valid_for_ns;
  d.setpoint_last_ns = d.now_ns;
  const bool ok = d.SendPacket(d.setpoint);
  if (ok) ++d.st.counters.setpoints_sent;
  return ok;
}

void Connection::ClearSetpoint() { impl_->setpoint_valid = false; }

bool Connection::StopMotors() {
  Impl& d = *impl_;
  d.setpoint_valid = false;
  if (!d.link) return false;
  // Generic commander type 0 is the same packet at every protocol version.
  const auto enc = crtp::Encode(crtp::Stop{}, d.Version());
  const bool ok = enc.ok() && d.SendPacket(enc.value());
  if (ok) ++d.st.counters.stops_sent;
  return ok;
}

bool Connection::SendNow(const crtp::Message& m) {
  Impl& d = *impl_;
  if (!d.link || crtp::DirectionOf(m) != crtp::Direction::kToCrazyflie) {
    ++d.st.counters.setpoints_rejected;
    return false;
  }
  const auto enc = crtp::Encode(m, d.Version());
  if (!enc.ok()) {
    ++d.st.counters.setpoints_rejected;
    return false;
  }
  const bool ok = d.SendPacket(enc.value());
  if (ok) ++d.st.counters.sent_now;
  return ok;
}

bool Connection::SendEmergencyStop() {
  Impl& d = *impl_;
  d.setpoint_valid = false;
  if (!d.link) return false;
  // Protocol unknown: both forms; each firmware ignores the one it lacks.
  std::vector<std::uint8_t> versions = {crtp::kLatestProtocolVersion, std::uint8_t{11}};
  if (d.st.protocol_version >= 0) versions = {static_cast<std::uint8_t>(d.st.protocol_version)};
  d.estop_packets.clear();
  bool any = false;
  for (std::uint8_t v : versions) {
    const auto enc = crtp::Encode(crtp::EmergencyStop{}, v);
    if (!enc.ok()) continue;
    d.estop_packets.push_back(enc.value());
    if (d.SendPacket(enc.value())) {
      ++d.st.counters.sent_now;
      any = true;
    }
  }
  const std::int64_t now_ns = d.clock ? std::max(d.now_ns, d.clock()) : d.now_ns;
  d.estop_last_ns = now_ns;
  d.estop_repeat_until_ns = now_ns + static_cast<std::int64_t>(kEstopRepeatFor_ms) * kNsPerMs;
  return any;
}

State Connection::state() const { return impl_->st.state; }
int Connection::protocol_version() const { return impl_->st.protocol_version; }
Status Connection::status() const { return impl_->st; }
const Toc& Connection::log_toc() const { return impl_->log_toc; }
const Toc& Connection::param_toc() const { return impl_->param_toc; }
const ConnectionOptions& Connection::options() const { return impl_->opt; }

}  // namespace sblimp::connection
