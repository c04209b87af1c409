// libFuzzer target over every entry point that reads untrusted bytes: the
// frame decoder (both layouts), the server-info decoder, the hex parser that
// feeds them in sblimp-mocap, the replay CSV parser and the JSON writers.
// ASan/UBSan catch any out-of-bounds read; the checks below catch results
// that contradict the decoder's contract.
//
// Every decoded frame also goes through a MocapRouter (rigid bodies 1-4),
// whose published poses must be finite and unit, and its stamps increasing.
//
// The first byte picks the mode (byte % 6), the rest is the input:
//   0: datagram decoded as NatNet 3.0     1: datagram decoded as NatNet 4.1
//   2: NAT_SERVERINFO datagram            3: hex text, then modes 0-2 on its bytes
//   4: replay CSV                         5: version / up-axis text
// Seeds (tests/bridge/natnet/CMakeLists.txt): the hand-written frames as
// mode-3 hex text, a mode-4 CSV.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string_view>
#include <vector>

#include "sblimp/natnet/decoder.h"
#include "sblimp/natnet/frame_convert.h"
#include "sblimp/natnet/hex.h"
#include "sblimp/natnet/json.h"
#include "sblimp/natnet/replay.h"
#include "sblimp/natnet/router.h"

namespace natnet = sblimp::natnet;

namespace {

void Check(bool ok) {
  if (!ok) std::abort();
}

natnet::Frame g_frame;  // ~10 KiB, reused: the fuzzer is single-threaded

natnet::MocapRouter& Router() {
  static natnet::MocapRouter router({{1, 1}, {2, 2}, {3, 3}, {4, 4}}, [] {
    natnet::RouterOptions o;
    o.clock_frequency_hz = 1000;  // so the frames' ticks are measured
    return o;
  }());
  return router;
}

void RouteFrame() {
  static std::int64_t receipt_ns = 0;
  const natnet::RoutedFrame& r = Router().Route(g_frame, receipt_ns += 1000);
  Check(r.stamp_ns >= receipt_ns);
  Check(r.latency_ns >= 0 && r.latency_ns <= Router().options().max_latency_ns);
  Check(r.capture_ns == r.stamp_ns - r.latency_ns);
  Check(r.period_ns > 0);
  for (const natnet::VehicleSlot& slot : r.slots) {
    if (!slot.present) continue;
    Check(slot.p_W_m.allFinite() && slot.q_WB.coeffs().allFinite());
    Check(std::abs(slot.q_WB.squaredNorm() - 1.0) <= 2e-3);
  }
}

void DecodeAsFrame(const std::uint8_t* data, std::size_t size, natnet::Version v) {
  const natnet::DecodeStatus s = natnet::DecodeFrame(data, size, v, &g_frame);
  if (!s) {
    Check(g_frame.rigid_body_count == 0);
    Check(s.offset() <= size);
    (void)natnet::Describe(s);
    return;
  }
  Check(g_frame.rigid_body_count <= natnet::kMaxRigidBodies);
  Check(g_frame.has_precision_timestamp == (natnet::LayoutFor(v) == natnet::FrameLayout::kV41));
  for (std::size_t i = 0; i < g_frame.rigid_body_count; ++i) {
    const natnet::RigidBody& b = g_frame.rigid_bodies[i];
    Check(b.tracking_valid == ((b.params & 1u) != 0));
    (void)natnet::ToWorld(natnet::UpAxis::kY, b);
  }
  RouteFrame();
  natnet::FrameJsonOptions o;
  o.version = v;
  o.world_up = natnet::UpAxis::kY;
  o.clock_frequency_hz = 1000;
  (void)natnet::FormatFrameJson(g_frame, o);
}

void DecodeAsServerInfo(const std::uint8_t* data, std::size_t size) {
  natnet::ServerInfo info;
  if (natnet::DecodeServerInfo(data, size, &info)) (void)natnet::FormatServerInfoJson(info);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const int mode = data[0] % 6;
  const std::uint8_t* in = data + 1;
  const std::size_t n = size - 1;
  const std::string_view text(reinterpret_cast<const char*>(in), n);
  switch (mode) {
    case 0:
      DecodeAsFrame(in, n, {3, 0, 0, 0});
      break;
    case 1:
      DecodeAsFrame(in, n, {4, 1, 0, 0});
      break;
    case 2:
      DecodeAsServerInfo(in, n);
      break;
    case 3: {
      std::vector<std::uint8_t> bytes;
      natnet::HexError error;
      if (natnet::ParseHex(text, natnet::kMaxDatagramBytes, &bytes, &error)) {
        Check(!bytes.empty() && bytes.size() <= natnet::kMaxDatagramBytes);
        DecodeAsFrame(bytes.data(), bytes.size(), {3, 1, 0, 0});
        DecodeAsFrame(bytes.data(), bytes.size(), {4, 3, 0, 0});
        DecodeAsServerInfo(bytes.data(), bytes.size());
      } else {
        Check(error.position >= 1 && error.position <= n + 1);
      }
      break;
    }
    case 4: {
      natnet::ReplaySource replay;
      natnet::ReplayError error;
      if (natnet::ReplaySource::Parse(text, &replay, &error)) {
        while (replay.Next(&g_frame)) {
          Check(g_frame.rigid_body_count <= natnet::kMaxRigidBodies);
          (void)natnet::FormatFrameJson(g_frame, natnet::FrameJsonOptions());
          RouteFrame();
        }
      } else {
        (void)natnet::Describe(error);
      }
      break;
    }
    default: {
      natnet::Version v;
      if (natnet::ParseVersion(text, &v)) (void)natnet::FormatVersion(v);
      natnet::UpAxis up;
      (void)natnet::ParseUpAxis(text, &up);
      break;
    }
  }
  return 0;
}
