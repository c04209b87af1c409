// sblimp-mocap: OptiTrack NatNet tools for people setting up Motive.
//
//   sblimp-mocap decode --natnet VERSION [--up-axis y|z] [--clock-hz HZ] HEX...
//
// decode: one captured datagram, header included (Wireshark: the UDP
// payload, "Copy as Hex Stream" or a spaced dump; "-" reads it from stdin),
// printed as one line of JSON (see sblimp/natnet/json.h). A NAT_FRAMEOFDATA
// is decoded with the layout of --natnet (the version NAT_SERVERINFO
// announces; decode that reply to learn it). --up-axis adds each body's pose
// in sblimp's world frame; --clock-hz (NAT_SERVERINFO's clock) adds latency.
//
//   sblimp-mocap run --swarm FILE [--natnet-version V] [--multicast GROUP | --unicast]
//                    [--data-port P] [--local-ip IP] [--server IP] [--command-port P]
//                    [--replay FILE.csv] [--rate-hz R] [--up-axis y|z] [--latency-ms MS]
//                    [--clock-hz HZ] [--mode realtime|lockstep] [--domain D]
//                    [--duration S] [--wait-readers S]
//
// run: NatNet frames (live, or a replay CSV) to DDS MocapPose and Tick for
// every real vehicle of the swarm file (mocap_run.h, mocap_topics.h). Only
// `run` needs DDS; without SBLIMP_WITH_DDS the tool has `decode` only.
//
// Exit codes: 0 decoded / stopped normally; 1 run: socket or DDS failure;
// 2 malformed packet, bad arguments or a bad swarm file.
#include <CLI/CLI.hpp>
#include <charconv>
#include <cstdint>
#include <cstdio>
#include <iostream>
#include <iterator>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "sblimp/natnet/decoder.h"
#include "sblimp/natnet/frame_convert.h"
#include "sblimp/natnet/hex.h"
#include "sblimp/natnet/json.h"
#include "sblimp/natnet/version.h"

#ifdef SBLIMP_MOCAP_WITH_RUN
#include <atomic>
#include <csignal>

#include "mocap_run.h"
#include "mocap_topics.h"
#endif

namespace natnet = sblimp::natnet;

namespace {

constexpr int kExitOk = 0;
constexpr int kExitMalformed = 2;  // also bad arguments

struct DecodeOptions {
  std::string natnet_version;
  std::string up_axis;
  std::string clock_hz;  // parsed here: CLI11 2.1 wraps "-5" into a uint64
  std::vector<std::string> hex;
};

int Error(const std::string& message) {
  std::fprintf(stderr, "sblimp-mocap: error: %s\n", message.c_str());
  return kExitMalformed;
}

int Decode(const DecodeOptions& o) {
  natnet::Version version;
  if (!natnet::ParseVersion(o.natnet_version, &version))
    return Error("--natnet \"" + o.natnet_version + "\" is not MAJOR.MINOR[.BUILD[.REVISION]]");
  if (natnet::LayoutFor(version) == natnet::FrameLayout::kUnsupported)
    return Error("--natnet " + o.natnet_version +
                 " is not supported (3.0, 3.1, 4.0 and 4.1+ are; see docs/natnet.md)");
  std::optional<std::uint64_t> clock_hz;
  if (!o.clock_hz.empty()) {
    std::uint64_t hz = 0;
    const char* end = o.clock_hz.data() + o.clock_hz.size();
    const auto r = std::from_chars(o.clock_hz.data(), end, hz);
    if (r.ec != std::errc() || r.ptr != end || hz == 0)
      return Error("--clock-hz must be a positive integer [ticks/s], not \"" + o.clock_hz + "\"");
    clock_hz = hz;
  }
  std::optional<natnet::UpAxis> up;
  if (!o.up_axis.empty()) {
    natnet::UpAxis axis;
    if (!natnet::ParseUpAxis(o.up_axis, &axis))
      return Error("--up-axis must be y or z, not \"" + o.up_axis + "\"");
    up = axis;
  }

  std::string text;
  if (o.hex.size() == 1 && o.hex[0] == "-") {
    text.assign(std::istreambuf_iterator<char>(std::cin), std::istreambuf_iterator<char>());
  } else {
    for (const std::string& part : o.hex) text += part + " ";
  }
  std::vector<std::uint8_t> bytes;
  natnet::HexError hex_error;
  if (!natnet::ParseHex(text, natnet::kMaxDatagramBytes, &bytes, &hex_error))
    return Error("HEX, character " + std::to_string(hex_error.position) + ": " + hex_error.message);

  natnet::MessageHeader header;
  if (const auto s = natnet::DecodeHeader(bytes.data(), bytes.size(), &header); !s)
    return Error(natnet::Describe(s));
  const std::size_t extra = bytes.size() - natnet::kHeaderBytes - header.payload_bytes;
  if (extra > 0)
    std::fprintf(stderr, "sblimp-mocap: warning: %zu bytes after the payload ignored\n", extra);

  if (header.message_id == static_cast<std::uint16_t>(natnet::MessageId::kServerInfo)) {
    natnet::ServerInfo info;
    if (const auto s = natnet::DecodeServerInfo(bytes.data(), bytes.size(), &info); !s)
      return Error(natnet::Describe(s));
    std::printf("%s\n", natnet::FormatServerInfoJson(info).c_str());
    return kExitOk;
  }
  if (header.message_id != static_cast<std::uint16_t>(natnet::MessageId::kFrameOfData))
    return Error("message id " + std::to_string(header.message_id) +
                 " is neither NAT_FRAMEOFDATA (7) nor NAT_SERVERINFO (1)");

  auto frame = std::make_unique<natnet::Frame>();  // ~10 KiB: not on the stack
  if (const auto s = natnet::DecodeFrame(bytes.data(), bytes.size(), version, frame.get()); !s)
    return Error(natnet::Describe(s));
  natnet::FrameJsonOptions json;
  json.version = version;
  json.world_up = up;
  json.clock_frequency_hz = clock_hz;
  std::printf("%s\n", natnet::FormatFrameJson(*frame, json).c_str());
  return kExitOk;
}

#ifdef SBLIMP_MOCAP_WITH_RUN
std::atomic<bool> g_stop{false};
extern "C" void OnSignal(int) { g_stop.store(true); }

void AddRunOptions(CLI::App* run, sblimp::mocap::RunOptions* o) {
  run->add_option("--swarm", o->swarm_path,
                  "swarm file: its vehicles with a hardware.uri, not virtual, are real")
      ->required();
  run->add_option("--natnet-version", o->natnet_version,
                  "NatNet version the server streams (live; NAT_SERVERINFO's when --server)");
  run->add_option("--multicast", o->multicast_group, "multicast group (live)")
      ->capture_default_str();
  run->add_flag("--unicast", o->unicast, "receive unicast on --local-ip, join no group (live)");
  run->add_option("--data-port", o->data_port, "NatNet data port [1, 65535]")
      ->capture_default_str();
  run->add_option("--local-ip", o->local_ip, "interface address: multicast join, unicast bind")
      ->capture_default_str();
  run->add_option("--server", o->server_ip,
                  "Motive host: send NAT_CONNECT to learn the version and clock (live)");
  run->add_option("--command-port", o->command_port, "Motive's command port [1, 65535]")
      ->capture_default_str();
  run->add_option("--replay", o->replay_path,
                  "play a CSV (t_s,rigid_body_id,x,y,z,qw,qx,qy,qz,"
                  "tracking_valid) instead of the network");
  run->add_option("--rate-hz", o->rate_hz,
                  "replay at this frame rate [Hz] (0 < R <= 1000) instead of the recorded timing");
  run->add_option("--up-axis", o->up_axis, "Motive's streaming Up Axis (y or z)")
      ->capture_default_str();
  run->add_option("--latency-ms", o->latency_ms,
                  "latency assumed when the server measures none [ms], [0, 1000]")
      ->capture_default_str();
  run->add_option("--clock-hz", o->clock_hz,
                  "server clock [ticks/s] when no NAT_SERVERINFO is asked for (measures latency)");
  run->add_option("--mode", o->mode,
                  "QoS of the agents: realtime (best effort) or lockstep "
                  "(reliable)")
      ->capture_default_str();
  run->add_option("--domain", o->domain, "DDS domain id [0, 232] (default $SBLIMP_DOMAIN or 0)");
  run->add_option("--duration", o->duration_s, "stop after S seconds (0: until SIGINT/SIGTERM)");
  run->add_option("--wait-readers", o->wait_readers_s,
                  "wait up to S s [0, 60] for readers of every vehicle's MocapPose and Tick "
                  "before the first frame (live: datagrams wait in the socket)");
}
#endif

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"OptiTrack NatNet tools for sblimp: decode a datagram; run, NatNet to DDS"};
  app.require_subcommand(1);

  DecodeOptions decode;
  CLI::App* decode_cmd =
      app.add_subcommand("decode", "Decode one NatNet datagram given as hex and print it as JSON");
  decode_cmd
      ->add_option("--natnet", decode.natnet_version,
                   "NatNet version the server streams (NAT_SERVERINFO), e.g. 4.1")
      ->required();
  decode_cmd->add_option("--up-axis", decode.up_axis,
                         "Motive's streaming Up Axis (y or z): adds p_W_m and q_WB_wxyz");
  decode_cmd->add_option("--clock-hz", decode.clock_hz,
                         "NAT_SERVERINFO's high-resolution clock [ticks/s]: adds latency");
  decode_cmd->add_option("hex", decode.hex, "the datagram as hex, header included; - for stdin")
      ->required();

#ifdef SBLIMP_MOCAP_WITH_RUN
  sblimp::mocap::RunOptions run;
  run.domain = sblimp::mocap::DefaultDomain();
  CLI::App* run_cmd = app.add_subcommand(
      "run", "Stream NatNet (or a replay) to DDS MocapPose and Tick for the swarm's real vehicles");
  AddRunOptions(run_cmd, &run);
#endif

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? kExitOk : kExitMalformed;
  }
  if (*decode_cmd) return Decode(decode);
#ifdef SBLIMP_MOCAP_WITH_RUN
  if (*run_cmd) {
    if (run.mode != "realtime" && run.mode != "lockstep")
      return Error("--mode must be realtime or lockstep, not \"" + run.mode + "\"");
    run.reliable = run.mode == "lockstep";
    std::signal(SIGINT, OnSignal);
    std::signal(SIGTERM, OnSignal);
    return sblimp::mocap::Run(run, g_stop);
  }
#endif
  return kExitMalformed;  // unreachable: require_subcommand(1)
}
