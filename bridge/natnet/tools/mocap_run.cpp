#include "mocap_run.h"

#include <algorithm>
#include <array>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <exception>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "mocap_topics.h"
#include "sblimp/config/strict_yaml.h"
#include "sblimp/config/swarm_config.h"
#include "sblimp/natnet/decoder.h"
#include "sblimp/natnet/frame_convert.h"
#include "sblimp/natnet/receiver.h"
#include "sblimp/natnet/replay.h"
#include "sblimp/natnet/router.h"
#include "sblimp/natnet/version.h"

namespace sblimp::mocap {
namespace {

namespace natnet = sblimp::natnet;
using Clock = std::chrono::steady_clock;

constexpr int kExitOk = 0;
constexpr int kExitFailure = 1;
constexpr int kExitUsage = 2;
// How often a live run re-sends NAT_CONNECT (until SERVERINFO) and
// NAT_KEEPALIVE (unicast): OB's 2 s, a little faster.
constexpr std::chrono::milliseconds kCommandEvery{1000};
// Longest wait in one call, so the stop flag is seen promptly.
constexpr std::chrono::milliseconds kPollSlice{50};

int Usage(const std::string& message) {
  std::fprintf(stderr, "sblimp-mocap run: error: %s\n", message.c_str());
  return kExitUsage;
}

std::int64_t RealtimeNs() {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

// Counts of what a live run received besides good frames.
struct LiveCounters {
  std::uint64_t datagrams = 0;
  std::uint64_t truncated = 0;
  std::uint64_t bad_header = 0;
  std::uint64_t decode_failures = 0;
  std::array<std::uint64_t, 16> by_error{};  // DecodeError index
  std::uint64_t no_version_yet = 0;          // frames before SERVERINFO
  std::uint64_t server_infos = 0;
  std::uint64_t other_messages = 0;
};

struct Summary {
  natnet::LatencyStats latency;  // measured latencies only
};

void PrintSummary(const natnet::MocapRouter& router, const MocapTopics& topics,
                  const Summary& summary, const LiveCounters* live, double elapsed_s) {
  const natnet::RouterCounters& c = router.counters();
  std::printf("sblimp-mocap run: %llu frames in %.3f s\n",
              static_cast<unsigned long long>(c.frames), elapsed_s);
  for (const natnet::VehicleCounters& v : router.vehicle_counters())
    std::printf(
        "  vehicle %u (rigid body %d): %llu poses (%llu untracked), %llu missing, "
        "%llu rejected\n",
        v.vehicle_id, v.rigid_body_id, static_cast<unsigned long long>(v.poses),
        static_cast<unsigned long long>(v.untracked), static_cast<unsigned long long>(v.missing),
        static_cast<unsigned long long>(v.rejected));
  std::printf("  unknown bodies: %llu\n", static_cast<unsigned long long>(c.unknown_bodies));
  std::printf("  rejects: %llu (non-finite %llu, quaternion not unit %llu, duplicate id %llu)\n",
              static_cast<unsigned long long>(c.rejected()),
              static_cast<unsigned long long>(c.rejected_non_finite),
              static_cast<unsigned long long>(c.rejected_not_unit),
              static_cast<unsigned long long>(c.rejected_duplicate));
  if (summary.latency.count() > 0) {
    std::printf("  latency p50 %.3f ms, p99 %.3f ms (%llu measured: system %llu, software %llu)\n",
                static_cast<double>(summary.latency.Quantile(0.50)) * 1e-6,
                static_cast<double>(summary.latency.Quantile(0.99)) * 1e-6,
                static_cast<unsigned long long>(summary.latency.count()),
                static_cast<unsigned long long>(c.latency_system),
                static_cast<unsigned long long>(c.latency_software));
  } else {
    std::printf("  latency p50 n/a, p99 n/a (none measured; %.3f ms assumed)\n",
                static_cast<double>(router.options().default_latency_ns) * 1e-6);
  }
  std::printf(
      "  latency defaulted: %llu frames (%llu implausible); stamps raised to keep increasing: "
      "%llu\n",
      static_cast<unsigned long long>(c.latency_default),
      static_cast<unsigned long long>(c.latency_implausible),
      static_cast<unsigned long long>(c.clock_steps_back));
  const PublishCounters& p = topics.counters();
  std::printf("  written: %llu MocapPose, %llu Tick, %llu write failures\n",
              static_cast<unsigned long long>(p.poses), static_cast<unsigned long long>(p.ticks),
              static_cast<unsigned long long>(p.write_failures));
  if (live != nullptr) {
    std::printf(
        "  datagrams: %llu (server info %llu, other %llu, truncated %llu, bad header %llu, "
        "undecodable frames %llu, frames before the version was known %llu)\n",
        static_cast<unsigned long long>(live->datagrams),
        static_cast<unsigned long long>(live->server_infos),
        static_cast<unsigned long long>(live->other_messages),
        static_cast<unsigned long long>(live->truncated),
        static_cast<unsigned long long>(live->bad_header),
        static_cast<unsigned long long>(live->decode_failures),
        static_cast<unsigned long long>(live->no_version_yet));
    for (std::size_t e = 1; e < live->by_error.size(); ++e)
      if (live->by_error[e] > 0)
        std::printf("    %s: %llu\n", natnet::ToString(static_cast<natnet::DecodeError>(e)),
                    static_cast<unsigned long long>(live->by_error[e]));
  }
  std::fflush(stdout);
}

// Sleeps until `until` or the stop flag, in slices; false when stopped.
bool SleepUntil(Clock::time_point until, const std::atomic<bool>& stop) {
  for (;;) {
    if (stop.load()) return false;
    const auto now = Clock::now();
    if (now >= until) return true;
    std::this_thread::sleep_for(std::min<Clock::duration>(until - now, kPollSlice));
  }
}

// The options the swarm file does not give, checked; an exit code when one
// is wrong (after its usage line).
std::optional<int> CheckOptions(const RunOptions& o, natnet::RouterOptions* router_options,
                                std::optional<natnet::Version>* version) {
  const bool replay = !o.replay_path.empty();
  if (!natnet::ParseUpAxis(o.up_axis, &router_options->up))
    return Usage("--up-axis must be y or z, not \"" + o.up_axis + "\"");
  if (!(std::isfinite(o.latency_ms) && o.latency_ms >= 0 && o.latency_ms <= 1000))
    return Usage("--latency-ms must be in [0, 1000] ms");
  router_options->default_latency_ns = static_cast<std::int64_t>(std::llround(o.latency_ms * 1e6));
  if (!(std::isfinite(o.rate_hz) && o.rate_hz >= 0 && o.rate_hz <= 1000))
    return Usage("--rate-hz must be in (0, 1000] Hz, or 0 for the recorded timing");
  if (o.rate_hz > 0 && !replay)
    return Usage("--rate-hz needs --replay (a live stream sets its rate)");
  if (o.rate_hz > 0) router_options->default_period_ns = std::llround(1e9 / o.rate_hz);
  if (!(std::isfinite(o.duration_s) && o.duration_s >= 0 && o.duration_s <= 1e6))
    return Usage("--duration must be in [0, 1e6] s (0: until stopped)");
  if (!(std::isfinite(o.wait_readers_s) && o.wait_readers_s >= 0 && o.wait_readers_s <= 60))
    return Usage("--wait-readers must be in [0, 60] s");
  if (o.domain < 0 || o.domain > 232) return Usage("--domain must be in [0, 232]");
  if (o.data_port < 1 || o.data_port > 65535) return Usage("--data-port must be in [1, 65535]");
  if (o.command_port < 1 || o.command_port > 65535)
    return Usage("--command-port must be in [1, 65535]");

  if (!o.natnet_version.empty()) {
    natnet::Version v;
    if (!natnet::ParseVersion(o.natnet_version, &v))
      return Usage("--natnet-version \"" + o.natnet_version +
                   "\" is not MAJOR.MINOR[.BUILD[.REVISION]]");
    if (natnet::LayoutFor(v) == natnet::FrameLayout::kUnsupported)
      return Usage("--natnet-version " + o.natnet_version +
                   " is not supported (3.0, 3.1, 4.0 and 4.1+ are; see docs/natnet.md)");
    *version = v;
  }
  if (!replay && !*version && o.server_ip.empty())
    return Usage("a live run needs --natnet-version, or --server to ask Motive (NAT_SERVERINFO)");
  if (!o.clock_hz.empty()) {
    std::uint64_t hz = 0;
    const char* end = o.clock_hz.data() + o.clock_hz.size();
    const auto r = std::from_chars(o.clock_hz.data(), end, hz);
    if (r.ec != std::errc() || r.ptr != end || hz == 0)
      return Usage("--clock-hz must be a positive integer [ticks/s], not \"" + o.clock_hz + "\"");
    router_options->clock_frequency_hz = hz;
  }
  return std::nullopt;
}

// The replay file loaded, or the live receiver opened; an exit code when
// that fails.
std::optional<int> OpenSource(const RunOptions& o, natnet::ReplaySource* source,
                              std::unique_ptr<natnet::UdpReceiver>* receiver) {
  if (!o.replay_path.empty()) {
    natnet::ReplayError error;
    if (!natnet::ReplaySource::Load(o.replay_path, source, &error))
      return Usage(o.replay_path + ": " + natnet::Describe(error));
    return std::nullopt;
  }
  natnet::ReceiverOptions r;
  r.local_ip = o.local_ip;
  r.multicast_group = o.unicast ? "" : o.multicast_group;
  r.data_port = static_cast<std::uint16_t>(o.data_port);
  r.server_ip = o.server_ip;
  r.command_port = static_cast<std::uint16_t>(o.command_port);
  try {
    r.Validate();
  } catch (const std::invalid_argument& e) {
    return Usage(e.what());
  }
  try {
    *receiver = std::make_unique<natnet::UdpReceiver>(r);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "sblimp-mocap run: %s\n", e.what());
    return kExitFailure;
  }
  return std::nullopt;
}

// What the replay and the live loop share: frames in, routed, published.
struct Pipeline {
  Pipeline(natnet::MocapRouter& r, MocapTopics& t, Clock::time_point start_at,
           Clock::time_point end_at)
      : router(r), topics(t), start(start_at), deadline(end_at) {}

  natnet::MocapRouter& router;
  MocapTopics& topics;
  Clock::time_point start;
  Clock::time_point deadline;  // max(): until stopped
  Summary summary;
  std::unique_ptr<natnet::Frame> frame = std::make_unique<natnet::Frame>();  // ~10 KiB: not on the stack

  void Route(std::int64_t receipt_ns) {
    const natnet::RoutedFrame& routed = router.Route(*frame, receipt_ns);
    if (routed.latency_source != natnet::LatencySource::kDefault)
      summary.latency.Add(routed.latency_ns);
    topics.Publish(routed);
  }
  double elapsed_s() const { return std::chrono::duration<double>(Clock::now() - start).count(); }
};

void WaitForReaders(const RunOptions& o, const Pipeline& p, const std::atomic<bool>& stop) {
  if (o.wait_readers_s <= 0) return;
  const auto give_up = p.start + std::chrono::duration_cast<Clock::duration>(
                                     std::chrono::duration<double>(o.wait_readers_s));
  while (!p.topics.AllMatched() && Clock::now() < give_up && !stop.load())
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  if (!p.topics.AllMatched() && !stop.load())
    std::fprintf(stderr,
                 "sblimp-mocap run: warning: not every vehicle has a reader after --wait-readers "
                 "%g s; starting anyway\n",
                 o.wait_readers_s);
}

int PlayReplay(const RunOptions& o, natnet::ReplaySource& source, Pipeline& p,
               const std::atomic<bool>& stop) {
  const auto play_start = Clock::now();
  double t0_s = 0;
  for (std::size_t i = 0; source.GetFrame(i, p.frame.get()); ++i) {
    if (i == 0) t0_s = p.frame->timestamp_s;
    // At --rate-hz the frames are re-timed, so the period the router
    // derives from timestamps is the played one.
    const double offset_s =
        o.rate_hz > 0 ? static_cast<double>(i) / o.rate_hz : p.frame->timestamp_s - t0_s;
    if (o.rate_hz > 0) p.frame->timestamp_s = t0_s + offset_s;
    const auto due = play_start + std::chrono::duration_cast<Clock::duration>(
                                      std::chrono::duration<double>(offset_s));
    if (due > p.deadline) {
      SleepUntil(p.deadline, stop);
      break;
    }
    if (!SleepUntil(due, stop)) break;
    p.Route(RealtimeNs());
  }
  PrintSummary(p.router, p.topics, p.summary, nullptr, p.elapsed_s());
  return kExitOk;
}

// The live stream's state: what the server said, what came besides frames.
struct LiveStream {
  LiveCounters counters;
  bool have_server_info = false;
  std::optional<natnet::Version> version;  // --natnet-version, then the server's word
};

// The first NAT_SERVERINFO: the server's version and clock win; a stream
// that goes elsewhere than this run listens is said.
void TakeServerInfo(const RunOptions& o, const natnet::ServerInfo& server, LiveStream* live,
                    natnet::MocapRouter& router) {
  std::optional<natnet::Version>& version = live->version;
  // The server's word wins: in multicast it cannot be changed.
  if (version && *version != server.natnet_version)
    std::fprintf(stderr, "sblimp-mocap run: warning: server streams NatNet %s, not %s\n",
                 natnet::FormatVersion(server.natnet_version).c_str(),
                 natnet::FormatVersion(*version).c_str());
  if (natnet::LayoutFor(server.natnet_version) != natnet::FrameLayout::kUnsupported)
    version = server.natnet_version;
  else
    std::fprintf(stderr,
                 "sblimp-mocap run: warning: server streams NatNet %s, which docs/natnet.md "
                 "does not describe; its frames are %s\n",
                 natnet::FormatVersion(server.natnet_version).c_str(),
                 version ? "decoded with --natnet-version" : "not decoded");
  if (server.clock_frequency_hz > 0) router.set_clock_frequency_hz(server.clock_frequency_hz);
  // Motive says where it streams: a mismatch is why no frame arrives.
  if (server.has_connection_info) {
    char group[16];
    std::snprintf(group, sizeof group, "%u.%u.%u.%u", server.multicast_group[0],
                  server.multicast_group[1], server.multicast_group[2], server.multicast_group[3]);
    if (server.multicast == o.unicast || (server.multicast && o.multicast_group != group) ||
        server.data_port != o.data_port)
      std::fprintf(stderr,
                   "sblimp-mocap run: warning: Motive streams %s%s to port %u; this run "
                   "listens %s%s on port %d\n",
                   server.multicast ? "multicast " : "unicast", server.multicast ? group : "",
                   server.data_port, o.unicast ? "unicast" : "multicast ",
                   o.unicast ? "" : o.multicast_group.c_str(), o.data_port);
  }
  live->have_server_info = true;
}

// One datagram of the live stream: a frame is routed, the rest counted.
void OnDatagram(const RunOptions& o, const std::uint8_t* data, const natnet::DatagramInfo& info,
                LiveStream* live, Pipeline& p) {
  // The kernel's receive time when it gives one: the loop may have been
  // busy (or holding for --wait-readers) while the datagram waited.
  const std::int64_t receipt_ns =
      info.receipt_realtime_ns > 0 ? info.receipt_realtime_ns : RealtimeNs();
  LiveCounters& c = live->counters;
  ++c.datagrams;
  if (info.truncated) {
    ++c.truncated;
    return;
  }
  natnet::MessageHeader header;
  if (!natnet::DecodeHeader(data, info.size, &header)) {
    ++c.bad_header;
    return;
  }
  if (header.message_id == static_cast<std::uint16_t>(natnet::MessageId::kServerInfo)) {
    natnet::ServerInfo server;
    if (!natnet::DecodeServerInfo(data, info.size, &server)) {
      ++c.other_messages;
      return;
    }
    ++c.server_infos;
    if (!live->have_server_info) TakeServerInfo(o, server, live, p.router);
    return;
  }
  if (header.message_id != static_cast<std::uint16_t>(natnet::MessageId::kFrameOfData)) {
    ++c.other_messages;
    return;
  }
  if (!live->version) {
    ++c.no_version_yet;
    return;
  }
  const natnet::DecodeStatus s = natnet::DecodeFrame(data, info.size, *live->version, p.frame.get());
  if (!s) {
    ++c.decode_failures;
    const auto e = static_cast<std::size_t>(s.error());
    if (e < c.by_error.size()) ++c.by_error[e];
    return;
  }
  p.Route(receipt_ns);
}

int RunLive(const RunOptions& o, natnet::UdpReceiver& receiver,
            std::optional<natnet::Version> version, Pipeline& p, const std::atomic<bool>& stop) {
  LiveStream live;
  live.version = version;
  std::vector<std::uint8_t> buffer(natnet::kMaxDatagramBytes + 1);
  auto last_command = Clock::now();
  if (receiver.has_command_socket()) {
    receiver.SendConnect();
    last_command = Clock::now();
  }
  while (!stop.load() && Clock::now() < p.deadline) {
    if (receiver.has_command_socket() && Clock::now() - last_command >= kCommandEvery) {
      if (!live.have_server_info)
        receiver.SendConnect();
      else if (!receiver.multicast())
        receiver.SendKeepAlive();
      last_command = Clock::now();
    }
    natnet::DatagramInfo info;
    const int got = receiver.Receive(static_cast<int>(kPollSlice.count()), buffer.data(),
                                     buffer.size(), &info);
    if (got < 0) {
      std::perror("sblimp-mocap run: receive");
      PrintSummary(p.router, p.topics, p.summary, &live.counters, p.elapsed_s());
      return kExitFailure;
    }
    if (got > 0) OnDatagram(o, buffer.data(), info, &live, p);
  }
  PrintSummary(p.router, p.topics, p.summary, &live.counters, p.elapsed_s());
  return kExitOk;
}

}  // namespace

int Run(const RunOptions& o, const std::atomic<bool>& stop) {
  const bool replay = !o.replay_path.empty();
  natnet::RouterOptions router_options;
  std::optional<natnet::Version> version;
  if (const auto bad = CheckOptions(o, &router_options, &version)) return *bad;

  // --- the swarm file's real vehicles --------------------------------------
  std::vector<natnet::RouteEntry> routes;
  std::vector<std::uint16_t> vehicle_ids;
  try {
    const config::SwarmConfig swarm = config::LoadSwarmConfig(o.swarm_path);
    for (const config::VehicleEntry& v : swarm.vehicles) {
      // Simulated, or a virtual Crazyflie flown in sblimp-sim's world: the
      // world writes its mocap (one writer per topic and vehicle).
      if (!v.IsRealCrazyflie()) continue;
      routes.push_back(natnet::RouteEntry{v.hardware.rigid_body, v.id});
      vehicle_ids.push_back(v.id);
    }
  } catch (const std::exception& e) {
    return Usage(e.what());
  }
  if (routes.empty())
    return Usage(o.swarm_path +
                 ": no real vehicle (hardware.uri, not virtual) to publish mocap for");
  std::unique_ptr<natnet::MocapRouter> router;
  try {
    router = std::make_unique<natnet::MocapRouter>(routes, router_options);
  } catch (const std::invalid_argument& e) {
    return Usage(o.swarm_path + ": " + e.what());
  }

  natnet::ReplaySource source;
  std::unique_ptr<natnet::UdpReceiver> receiver;
  if (const auto failed = OpenSource(o, &source, &receiver)) return *failed;

  std::unique_ptr<MocapTopics> topics;
  try {
    topics = std::make_unique<MocapTopics>(o.domain, vehicle_ids, o.reliable);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "sblimp-mocap run: DDS: %s\n", e.what());
    return kExitFailure;
  }
  std::fprintf(stderr, "sblimp-mocap run: %zu vehicle(s), domain %d, %s\n", vehicle_ids.size(),
               o.domain,
               replay ? ("replay " + o.replay_path).c_str()
                      : (o.unicast ? "unicast" : ("multicast " + o.multicast_group).c_str()));
  const auto start = Clock::now();
  const auto deadline = o.duration_s > 0 ? start + std::chrono::duration_cast<Clock::duration>(
                                                       std::chrono::duration<double>(o.duration_s))
                                         : Clock::time_point::max();
  Pipeline pipeline{*router, *topics, start, deadline};
  WaitForReaders(o, pipeline, stop);
  if (replay) return PlayReplay(o, source, pipeline, stop);
  return RunLive(o, *receiver, version, pipeline, stop);
}

}  // namespace sblimp::mocap
