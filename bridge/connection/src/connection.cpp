#include "sblimp/connection/connection.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <variant>

#include "sblimp/crtp/codec.h"

#include "link_quality.h"
#include "log_blocks.h"
#include "param_writer.h"
#include "toc_fetcher.h"

namespace sblimp::connection {

namespace {

constexpr std::int64_t kNsPerMs = 1000000;
constexpr std::uint8_t kEexist = 17;
constexpr std::uint8_t kMinProtocol = 4;  // log and param V2 commands

// Log control commands (cflib log.py), as echoed in LogControlReply.command.
constexpr std::uint8_t kCmdStartLogging = 3;
constexpr std::uint8_t kCmdResetLogging = 5;
constexpr std::uint8_t kCmdCreateBlockV2 = 6;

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
// Connection::Impl keeps the lifecycle: open, probe, the connect sequence
// (which drives the rooms: TocFetcher, ParamWriter, LogBlocks), loss and
// reopen, setpoints and stops, keepalive and ping. The rooms own their state;
// status() puts their parts together.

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

  ConnectionOptions opt;
  LinkFactory factory;
  TocCache cache;
  std::unique_ptr<link::CrtpLink> link;
  std::unique_ptr<link::CrtpLink> initial_link;  // adopted by the first Poll, which knows the time

  detail::TocFetcher log_tocs{TocKind::kLog, cache};
  detail::TocFetcher param_tocs{TocKind::kParam, cache};
  detail::ParamWriter params;
  detail::LogBlocks blocks{opt};
  detail::LinkQualityMeter quality;

  ConsoleCallback on_console;
  StateCallback on_state;
  Clock clock;

  // The lifecycle's part of the status; Snapshot() adds the rooms' parts.
  Status st;

  // Connect sequence.
  Step step = Step::kProbe;
  Pending pending;

  // Timing.
  std::int64_t now_ns = 0;
  bool opened_once = false;
  bool had_loss = false;
  bool reopen_pending = false;  // the next successful connect is a reconnect
  std::int64_t reconnect_at_ns = 0;
  std::int64_t backoff_ns = 0;
  std::int64_t last_uplink_ns = 0;
  std::int64_t last_downlink_ns = 0;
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

  Impl(ConnectionOptions o, LinkFactory f)
      : opt(std::move(o)),
        factory(std::move(f)),
        cache(opt.toc_cache ? (opt.toc_cache_dir.empty() ? DefaultTocCacheDir() : opt.toc_cache_dir)
                            : std::string()) {
    backoff_ns = static_cast<std::int64_t>(opt.reconnect_backoff_ms) * kNsPerMs;
    st.blocks = blocks.status();
  }

  Status Snapshot() const {
    Status s = st;
    s.log_toc = log_tocs.status();
    s.param_toc = param_tocs.status();
    s.blocks = blocks.status();
    s.blocks_active = blocks.active_count();
    s.counters.log_packets = blocks.records_decoded();
    s.link = quality.quality();
    return s;
  }

  std::int64_t Stamp() const { return clock ? clock() : now_ns; }
  static std::int64_t MsToNs(int ms) { return static_cast<std::int64_t>(ms) * kNsPerMs; }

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
      quality.set_rtt_s(static_cast<double>(Stamp() - pending.rtt_start) * 1e-9);
    }
    pending.active = false;
  }

  void CheckRequestTimeout() {
    if (!pending.active) return;
    if (now_ns - pending.sent_ns < MsToNs(opt.request_timeout_ms)) return;
    if (pending.resends >= opt.request_retries) {
      Lose(std::string("no reply to ") + pending.what + " after " +
           std::to_string(pending.resends + 1) + " tries");
      return;
    }
    ++pending.resends;
    ++st.counters.request_resends;
    if (step == Step::kLogTocItems) log_tocs.CountItemResend();
    if (step == Step::kParamTocItems) param_tocs.CountItemResend();
    pending.sent_ns = now_ns;
    SendPacket(pending.packet);
  }

  // --- lifecycle ---------------------------------------------------------------

  void ResetPerConnection() {
    st.protocol_version = -1;
    st.warnings.clear();
    log_tocs.Reset();
    param_tocs.Reset();
    pending = Pending{};
    params.Reset();
    blocks.Reset();
    ping_outstanding = false;
    quality.Reset(link->counters().has_acks);
  }

  void Adopt(std::unique_ptr<link::CrtpLink> l) {
    link = std::move(l);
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
    backoff_ns = std::min(backoff_ns * 2, MsToNs(opt.reconnect_backoff_max_ms));
    reopen_pending = true;
    SetState(State::kLost, std::move(reason));
  }

  void Lose(std::string reason) {
    if (link) quality.Freeze(link->counters());
    link.reset();
    pending = Pending{};
    blocks.OnLinkLost();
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

  void EnterStep(Step s) {
    step = s;
    st.reason = StepName();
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
    AskTocInfo(TocKind::kLog);
  }

  detail::TocFetcher& Fetcher(TocKind kind) {
    return kind == TocKind::kLog ? log_tocs : param_tocs;
  }

  void AskTocInfo(TocKind kind) {
    EnterStep(kind == TocKind::kLog ? Step::kLogTocInfo : Step::kParamTocInfo);
    Request(Fetcher(kind).InfoRequest(), Fetcher(kind).InfoRequestName());
  }

  void OnTocInfo(TocKind kind, std::uint16_t count, std::uint32_t crc) {
    Answered();
    crtp::Message next;
    if (Fetcher(kind).OnInfo(count, crc, &st.warnings, &next)) {
      TocDone(kind);
      return;
    }
    EnterStep(kind == TocKind::kLog ? Step::kLogTocItems : Step::kParamTocItems);
    Request(next, Fetcher(kind).ItemRequestName());
  }

  void OnTocItem(TocKind kind, std::uint16_t id, std::uint8_t type, const crtp::Name& group,
                 const crtp::Name& name) {
    crtp::Message next;
    switch (Fetcher(kind).OnItem(id, type, group, name, &st.warnings, &next)) {
      case detail::TocFetcher::ItemOutcome::kIgnored: ++st.counters.ignored_packets; return;
      case detail::TocFetcher::ItemOutcome::kNext:
        Answered();
        Request(next, Fetcher(kind).ItemRequestName());
        return;
      case detail::TocFetcher::ItemOutcome::kDone:
        Answered();
        TocDone(kind);
        return;
    }
  }

  void TocDone(TocKind kind) {
    if (kind == TocKind::kLog) {
      AskTocInfo(TocKind::kParam);
      return;
    }
    params.Plan(param_tocs.toc(), opt, &st.warnings);
    EnterStep(Step::kParamWrites);
    NextParamWrite();
  }

  void NextParamWrite() {
    if (const auto write = params.Current()) {
      Request(*write, "a param write");
      return;
    }
    EnterStep(Step::kLogReset);
    Request(crtp::LogReset{}, "the log reset");
  }

  void OnParamWriteReply(const crtp::ParamWriteReply& r) {
    if (!params.OnReply(r, &st.warnings)) return;
    Answered();
    NextParamWrite();
  }

  void NextBlock() {
    if (const auto create = blocks.NextCreate(log_tocs.toc(), &st.warnings)) {
      EnterStep(Step::kBlockCreate);
      Request(*create, "a log block create");
      return;
    }
    Connected();
  }

  void BlockFailed(const std::string& why) {
    blocks.CurrentFailed(why, &st.warnings);
    NextBlock();
  }

  void OnLogControl(const crtp::LogControlReply& r) {
    if (step == Step::kLogReset) {
      if (r.command != kCmdResetLogging) return;
      Answered();
      if (r.error_code != 0) {
        st.warnings.push_back("log reset answered errno " + std::to_string(r.error_code));
      }
      blocks.Rewind();
      NextBlock();
      return;
    }
    if (!blocks.IsCurrent(r.block_id)) return;
    if (step == Step::kBlockCreate && r.command == kCmdCreateBlockV2) {
      Answered();
      if (r.error_code != 0 && r.error_code != kEexist) {
        BlockFailed("create refused, errno " + std::to_string(r.error_code));
        return;
      }
      EnterStep(Step::kBlockStart);
      Request(blocks.StartRequest(), "a log block start");
      return;
    }
    if (step == Step::kBlockStart && r.command == kCmdStartLogging) {
      Answered();
      if (r.error_code != 0) {
        BlockFailed("start refused, errno " + std::to_string(r.error_code));
        return;
      }
      blocks.CurrentStarted();
      NextBlock();
    }
  }

  void Connected() {
    step = Step::kDone;
    pending = Pending{};
    ++st.counters.connects;
    if (had_loss) ++st.counters.reconnects;
    reopen_pending = false;
    backoff_ns = MsToNs(opt.reconnect_backoff_ms);
    std::string reason = "connected, protocol " + std::to_string(st.protocol_version) + ", " +
                         std::to_string(blocks.active_count()) + " log blocks";
    if (!st.warnings.empty()) reason += " (" + std::to_string(st.warnings.size()) + " warnings)";
    blocks.StartStallWindow(now_ns);
    SetState(State::kConnected, reason);
  }

  // --- downlink ----------------------------------------------------------------

  void OnDecodeError(const crtp::Error& e) {
    const crtp::ErrorCode c = e.code;
    if (c == crtp::ErrorCode::kUnknownPort || c == crtp::ErrorCode::kUnsupportedPort ||
        c == crtp::ErrorCode::kUnknownChannel || c == crtp::ErrorCode::kUnknownType) {
      ++st.counters.ignored_packets;  // traffic we have no use for (mem, ...)
    } else {
      ++st.counters.decode_errors;
      st.last_decode_error = e.reason;
    }
  }

  void OnLogData(const crtp::LogData& d) {
    switch (blocks.OnLogData(d, now_ns)) {
      case detail::LogBlocks::RecordOutcome::kDecoded: break;
      case detail::LogBlocks::RecordOutcome::kNotOurs: ++st.counters.ignored_packets; break;
      case detail::LogBlocks::RecordOutcome::kBadLength: ++st.counters.decode_errors; break;
    }
  }

  void OnVersionReply(const crtp::ProtocolVersionReply& v) {
    if (step == Step::kProbe && pending.active) {
      OnVersion(v.version);
    } else if (ping_outstanding) {
      ping_outstanding = false;
      quality.set_rtt_s(static_cast<double>(Stamp() - ping_rtt_start) * 1e-9);
    }
  }

  // A reply of the connect sequence: used when it is what the current step waits for.
  bool OnSequenceReply(const crtp::Message& m) {
    switch (step) {
      case Step::kLogTocInfo:
        if (const auto* i = std::get_if<crtp::LogTocInfo>(&m)) {
          OnTocInfo(TocKind::kLog, i->count, i->crc);
          return true;
        }
        return false;
      case Step::kLogTocItems:
        if (const auto* i = std::get_if<crtp::LogTocItem>(&m)) {
          OnTocItem(TocKind::kLog, i->id, i->type, i->group, i->name);
          return true;
        }
        return false;
      case Step::kParamTocInfo:
        if (const auto* i = std::get_if<crtp::ParamTocInfo>(&m)) {
          OnTocInfo(TocKind::kParam, i->count, i->crc);
          return true;
        }
        return false;
      case Step::kParamTocItems:
        if (const auto* i = std::get_if<crtp::ParamTocItem>(&m)) {
          OnTocItem(TocKind::kParam, i->id, i->metadata, i->group, i->name);
          return true;
        }
        return false;
      case Step::kParamWrites:
        if (const auto* r = std::get_if<crtp::ParamWriteReply>(&m)) {
          OnParamWriteReply(*r);
          return true;
        }
        return false;
      case Step::kLogReset:
      case Step::kBlockCreate:
      case Step::kBlockStart:
        if (const auto* r = std::get_if<crtp::LogControlReply>(&m)) {
          OnLogControl(*r);
          return true;
        }
        return false;
      default: return false;
    }
  }

  void Handle(const crtp::Packet& p) {
    const auto dec = crtp::Decode(p, crtp::Direction::kFromCrazyflie);
    if (!dec.ok()) {
      OnDecodeError(dec.error());
      return;
    }
    const crtp::Message& m = dec.value();
    if (const auto* d = std::get_if<crtp::LogData>(&m)) {
      OnLogData(*d);
    } else if (const auto* v = std::get_if<crtp::ProtocolVersionReply>(&m)) {
      OnVersionReply(*v);
    } else if (const auto* c = std::get_if<crtp::ConsoleText>(&m)) {
      if (on_console) {
        on_console(std::string_view(reinterpret_cast<const char*>(c->text.data()), c->text.size()));
      }
    } else if (!OnSequenceReply(m)) {
      ++st.counters.ignored_packets;
    }
  }

  // --- per-Poll housekeeping -------------------------------------------------

  // Opens (or reopens, after the backoff) when there is no link; false when
  // there still is none.
  bool EnsureLink() {
    if (!link && initial_link) {
      opened_once = true;
      Adopt(std::move(initial_link));
    }
    if (!link && (!opened_once || now_ns >= reconnect_at_ns)) {
      opened_once = true;
      Open();
    }
    return link != nullptr;
  }

  void Drain() {
    const std::int64_t budget_end = clock ? clock() + MsToNs(opt.poll_budget_ms) : 0;
    for (int i = 0; link && i < opt.max_packets_per_poll; ++i) {
      if (clock && i > 0 && clock() >= budget_end) break;
      crtp::Packet p;
      const link::LinkOutcome r = link->Receive(&p, i == 0 ? opt.receive_wait_ms : 0);
      if (r != link::LinkOutcome::kOk) break;
      last_downlink_ns = now_ns;
      Handle(p);
    }
  }

  // Declares the link lost when the downlink or the log records stopped;
  // true when it did.
  bool CheckSilence() {
    const std::int64_t timeout_ns = MsToNs(opt.link_timeout_ms);
    if (now_ns - last_downlink_ns >= timeout_ns) {
      Lose(std::string("no downlink packet for ") + Ms(now_ns - last_downlink_ns) + " (" +
           (st.state == State::kConnected ? "connected" : StepName()) + ")");
      return true;
    }
    if (st.state == State::kConnected && blocks.active_count() > 0 && opt.log_stall_ms > 0 &&
        now_ns - blocks.last_record_ns() >= MsToNs(opt.log_stall_ms)) {
      ++st.counters.log_stalls;
      Lose("no log record for " + Ms(now_ns - blocks.last_record_ns()) + " with " +
           std::to_string(blocks.active_count()) + " log blocks active (rebooted?)");
      return true;
    }
    return false;
  }

  void ResendSetpoint() {
    // Re-send only once this link's protocol is known (it picks the encoding).
    if (!setpoint_valid || st.protocol_version < 0) return;
    if (now_ns >= setpoint_until_ns) {
      setpoint_valid = false;  // expired: let the firmware's watchdog act
    } else if (now_ns - setpoint_last_ns >= MsToNs(opt.setpoint_resend_ms)) {
      setpoint_last_ns = now_ns;
      if (SendPacket(setpoint)) ++st.counters.setpoint_resends;
    }
  }

  void RepeatEstop() {
    if (estop_packets.empty() || quality.link_has_acks() || now_ns >= estop_repeat_until_ns ||
        now_ns - estop_last_ns < Connection::kEstopRepeat_ms * kNsPerMs) {
      return;
    }
    estop_last_ns = now_ns;
    for (const crtp::Packet& p : estop_packets)
      if (SendPacket(p)) ++st.counters.estop_resends;
  }

  void PingIfQuiet() {
    if (st.state != State::kConnected ||
        now_ns - last_downlink_ns < MsToNs(opt.link_timeout_ms) / 2 ||
        (ping_outstanding && now_ns - ping_sent_ns < MsToNs(opt.request_timeout_ms))) {
      return;
    }
    // Quiet downlink (no log block running?): ask something that is always answered.
    ping_outstanding = true;
    ping_sent_ns = now_ns;
    ping_rtt_start = Stamp();
    ++st.counters.pings;
    SendMessage(crtp::ProtocolVersionRequest{});
  }

  void KeepAlive() {
    if (!link) return;
    if (now_ns - last_uplink_ns >= MsToNs(opt.keepalive_ms)) {
      ++st.counters.keepalives;
    } else if (quality.EchoProbeDue(now_ns)) {
      // No acks on this medium: a null packet twice a second, whose echo
      // is the link quality measure (even while setpoints keep it busy).
      ++st.counters.echo_probes;
    } else {
      return;
    }
    quality.NullSent(now_ns);
    SendMessage(crtp::NullPacket{});
  }

  void Poll(std::int64_t now) {
    now_ns = std::max(now_ns, now);
    if (!EnsureLink()) return;
    if (link->lost()) {
      Lose("the link reports the Crazyflie lost");
      return;
    }
    CheckRequestTimeout();
    Drain();
    if (!link || CheckSilence()) return;
    ResendSetpoint();
    RepeatEstop();
    PingIfQuiet();
    KeepAlive();
    if (link) quality.Update(link->counters(), now_ns);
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

void Connection::set_imu_callback(ImuCallback cb) { impl_->blocks.set_imu_callback(std::move(cb)); }
void Connection::set_estimate_callback(EstimateCallback cb) {
  impl_->blocks.set_estimate_callback(std::move(cb));
}
void Connection::set_battery_callback(BatteryCallback cb) {
  impl_->blocks.set_battery_callback(std::move(cb));
}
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
Status Connection::status() const { return impl_->Snapshot(); }
const Toc& Connection::log_toc() const { return impl_->log_tocs.toc(); }
const Toc& Connection::param_toc() const { return impl_->param_tocs.toc(); }
const ConnectionOptions& Connection::options() const { return impl_->opt; }

}  // namespace sblimp::connection
