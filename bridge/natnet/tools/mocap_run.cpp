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

}  // namespace

int Run(const RunOptions& o, const std::atomic<bool>& stop) {
  // --- options -------------------------------------------------------------
  const bool replay = !o.replay_path.empty();
  natnet::RouterOptions router_options;
  if (!natnet::ParseUpAxis(o.up_axis, &router_options.up))
    return Usage("--up-axis must be y or z, not \"" + o.up_axis + "\"");
  if (!(std::isfinite(o.latency_ms) && o.latency_ms >= 0 && o.latency_ms <= 1000))
    return Usage("--latency-ms must be in [0, 1000] ms");
  router_options.default_latency_ns = static_cast<std::int64_t>(std::llround(o.latency_ms * 1e6));
  if (!(std::isfinite(o.rate_hz) && o.rate_hz >= 0 && o.rate_hz <= 1000))
    return Usage("--rate-hz must be in (0, 1000] Hz, or 0 for the recorded timing");
  if (o.rate_hz > 0 && !replay)
    return Usage("--rate-hz needs --replay (a live stream sets its rate)");
  if (o.rate_hz > 0) router_options.default_period_ns = std::llround(1e9 / o.rate_hz);
  if (!(std::isfinite(o.duration_s) && o.duration_s >= 0 && o.duration_s <= 1e6))
    return Usage("--duration must be in [0, 1e6] s (0: until stopped)");
  if (!(std::isfinite(o.wait_readers_s) && o.wait_readers_s >= 0 && o.wait_readers_s <= 60))
    return Usage("--wait-readers must be in [0, 60] s");
  if (o.domain < 0 || o.domain > 232) return Usage("--domain must be in [0, 232]");
  if (o.data_port < 1 || o.data_port > 65535) return Usage("--data-port must be in [1, 65535]");
  if (o.command_port < 1 || o.command_port > 65535)
    return Usage("--command-port must be in [1, 65535]");

  std::optional<natnet::Version> version;
  if (!o.natnet_version.empty()) {
    natnet::Version v;
    if (!natnet::ParseVersion(o.natnet_version, &v))
      return Usage("--natnet-version \"" + o.natnet_version +
                   "\" is not MAJOR.MINOR[.BUILD[.REVISION]]");
    if (natnet::LayoutFor(v) == natnet::FrameLayout::kUnsupported)
      return Usage("--natnet-version " + o.natnet_version +
                   " is not supported (3.0, 3.1, 4.0 and 4.1+ are; see docs/natnet.md)");
    version = v;
  }
  if (!replay && !version && o.server_ip.empty())
    return Usage("a live run needs --natnet-version, or --server to ask Motive (NAT_SERVERINFO)");
  if (!o.clock_hz.empty()) {
    std::uint64_t hz = 0;
    const char* end = o.clock_hz.data() + o.clock_hz.size();
    const auto r = std::from_chars(o.clock_hz.data(), end, hz);
    if (r.ec != std::errc() || r.ptr != end || hz == 0)
      return Usage("--clock-hz must be a positive integer [ticks/s], not \"" + o.clock_hz + "\"");
    router_options.clock_frequency_hz = hz;
  }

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

  // --- the source ------------------------------------------------------------
  natnet::ReplaySource source;
  std::unique_ptr<natnet::UdpReceiver> receiver;
  if (replay) {
    natnet::ReplayError error;
    if (!natnet::ReplaySource::Load(o.replay_path, &source, &error))
      return Usage(o.replay_path + ": " + natnet::Describe(error));
  } else {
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
      receiver = std::make_unique<natnet::UdpReceiver>(r);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "sblimp-mocap run: %s\n", e.what());
      return kExitFailure;
    }
  }

  // --- DDS -----------------------------------------------------------------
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
  if (o.wait_readers_s > 0) {
    const auto give_up = start + std::chrono::duration_cast<Clock::duration>(
                                     std::chrono::duration<double>(o.wait_readers_s));
    while (!topics->AllMatched() && Clock::now() < give_up && !stop.load())
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    if (!topics->AllMatched() && !stop.load())
      std::fprintf(stderr,
                   "sblimp-mocap run: warning: not every vehicle has a reader after --wait-readers "
                   "%g s; starting anyway\n",
                   o.wait_readers_s);
  }

  Summary summary;
  auto frame = std::make_unique<natnet::Frame>();  // ~10 KiB: not on the stack
  auto route = [&](std::int64_t receipt_ns) {
    const natnet::RoutedFrame& routed = router->Route(*frame, receipt_ns);
    if (routed.latency_source != natnet::LatencySource::kDefault)
      summary.latency.Add(routed.latency_ns);
    topics->Publish(routed);
  };
  auto elapsed_s = [&] { return std::chrono::duration<double>(Clock::now() - start).count(); };

  if (replay) {
    const auto play_start = Clock::now();
    double t0_s = 0;
    for (std::size_t i = 0; source.GetFrame(i, frame.get()); ++i) {
      if (i == 0) t0_s = frame->timestamp_s;
      // At --rate-hz the frames are re-timed, so the period the router
      // derives from timestamps is the played one.
      const double offset_s =
          o.rate_hz > 0 ? static_cast<double>(i) / o.rate_hz : frame->timestamp_s - t0_s;
      if (o.rate_hz > 0) frame->timestamp_s = t0_s + offset_s;
      const auto due = play_start + std::chrono::duration_cast<Clock::duration>(
                                        std::chrono::duration<double>(offset_s));
      if (due > deadline) {
        SleepUntil(deadline, stop);
        break;
      }
      if (!SleepUntil(due, stop)) break;
      route(RealtimeNs());
    }
    PrintSummary(*router, *topics, summary, nullptr, elapsed_s());
    return kExitOk;
  }

  // Live.
  LiveCounters live;
  std::vector<std::uint8_t> buffer(natnet::kMaxDatagramBytes + 1);
  bool have_server_info = false;
  auto last_command = Clock::now();
  if (receiver->has_command_socket()) {
    receiver->SendConnect();
    last_command = Clock::now();
  }
  while (!stop.load() && Clock::now() < deadline) {
    if (receiver->has_command_socket() && Clock::now() - last_command >= kCommandEvery) {
      if (!have_server_info)
        receiver->SendConnect();
      else if (!receiver->multicast())
        receiver->SendKeepAlive();
      last_command = Clock::now();
    }
    natnet::DatagramInfo info;
    const int got = receiver->Receive(static_cast<int>(kPollSlice.count()), buffer.data(),
                                      buffer.size(), &info);
    if (got < 0) {
      std::perror("sblimp-mocap run: receive");
      PrintSummary(*router, *topics, summary, &live, elapsed_s());
      return kExitFailure;
    }
    if (got == 0) continue;
    // The kernel's receive time when it gives one: the loop may have been
    // busy (or holding for --wait-readers) while the datagram waited.
    const std::int64_t receipt_ns =
        info.receipt_realtime_ns > 0 ? info.receipt_realtime_ns : RealtimeNs();
    ++live.datagrams;
    if (info.truncated) {
      ++live.truncated;
      continue;
    }
    natnet::MessageHeader header;
    if (!natnet::DecodeHeader(buffer.data(), info.size, &header)) {
      ++live.bad_header;
      continue;
    }
    if (header.message_id == static_cast<std::uint16_t>(natnet::MessageId::kServerInfo)) {
      natnet::ServerInfo server;
      if (!natnet::DecodeServerInfo(buffer.data(), info.size, &server)) {
        ++live.other_messages;
        continue;
      }
      ++live.server_infos;
      if (!have_server_info) {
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
        if (server.clock_frequency_hz > 0)
          router->set_clock_frequency_hz(server.clock_frequency_hz);
        // Motive says where it streams: a mismatch is why no frame arrives.
        if (server.has_connection_info) {
          char group[16];
          std::snprintf(group, sizeof group, "%u.%u.%u.%u", server.multicast_group[0],
                        server.multicast_group[1], server.multicast_group[2],
                        server.multicast_group[3]);
          if (server.multicast == o.unicast ||
              (server.multicast && o.multicast_group != group) ||
              server.data_port != o.data_port)
            std::fprintf(stderr,
                         "sblimp-mocap run: warning: Motive streams %s%s to port %u; this run "
                         "listens %s%s on port %d\n",
                         server.multicast ? "multicast " : "unicast",
                         server.multicast ? group : "", server.data_port,
                         o.unicast ? "unicast" : "multicast ",
                         o.unicast ? "" : o.multicast_group.c_str(), o.data_port);
        }
        have_server_info = true;
      }
      continue;
    }
    if (header.message_id != static_cast<std::uint16_t>(natnet::MessageId::kFrameOfData)) {
      ++live.other_messages;
      continue;
    }
    if (!version) {
      ++live.no_version_yet;
      continue;
    }
    const natnet::DecodeStatus s =
        natnet::DecodeFrame(buffer.data(), info.size, *version, frame.get());
    if (!s) {
      ++live.decode_failures;
      const auto e = static_cast<std::size_t>(s.error());
      if (e < live.by_error.size()) ++live.by_error[e];
      continue;
    }
    route(receipt_ns);
  }
  PrintSummary(*router, *topics, summary, &live, elapsed_s());
  return kExitOk;
}

}  // namespace sblimp::mocap
