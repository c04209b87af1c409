// The bridge against the real Crazyflie firmware, built natively as software
// in the loop (cmake/SblimpCrazyflieSitl.cmake), behind SitlPlugin, a stand-in
// for CrazySim's Gazebo plugin. Each test starts its own firmware process.
// Skipped, saying why, when the firmware was not built.

#include <gtest/gtest.h>

#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <thread>

#include "sblimp/connection/connection.h"
#include "sblimp/crtp/codec.h"
#include "sblimp/crtp/quantize.h"
#include "sblimp/link/udp_transport.h"
#include "sitl_plugin.h"

namespace sblimp::sitl {
namespace {

using namespace std::chrono_literals;
using connection::Connection;
using connection::ConnectionOptions;
using connection::State;

constexpr std::int64_t kMs = 1'000'000;

#define SBLIMP_NEED_FIRMWARE()                                                             \
  do {                                                                                     \
    if (std::string(SBLIMP_CF_SITL_BINARY).empty() || ::access(SBLIMP_CF_SITL_BINARY, X_OK) != 0) \
      GTEST_SKIP() << "the Crazyflie SITL firmware was not built: " << SBLIMP_CF_SITL_MISSING; \
  } while (0)

std::int64_t SteadyNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

std::string WorkDir(const std::string& name) {
  const std::string dir = std::string(SBLIMP_SITL_WORK) + "/" + name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

// A plugin and one firmware process behind it.
struct Rig {
  explicit Rig(const std::string& name) : dir(WorkDir(name)) { Start(); }
  void Start() {
    firmware = std::make_unique<FirmwareProcess>(SBLIMP_CF_SITL_BINARY, plugin.firmware_port(),
                                                 dir + "/cf2.log");
  }
  void Restart() {
    firmware.reset();
    Start();
  }
  link::LinkUri uri() const { return link::UdpUri{"127.0.0.1", plugin.client_port()}; }
  ConnectionOptions Options() const {
    ConnectionOptions o;
    o.toc_cache_dir = dir + "/toc";
    return o;
  }
  std::string dir;
  SitlPlugin plugin;
  std::unique_ptr<FirmwareProcess> firmware;
};

// Polls the connection every ms until done() or the limit (wall time).
bool PollUntil(Connection& c, const std::function<bool()>& done, std::chrono::milliseconds limit,
               const std::function<void(std::int64_t)>& each = nullptr) {
  const auto end = std::chrono::steady_clock::now() + limit;
  while (std::chrono::steady_clock::now() < end) {
    const std::int64_t now = SteadyNs();
    c.Poll(now);
    if (each) each(now);
    if (done()) return true;
    std::this_thread::sleep_for(1ms);
  }
  return done();
}

// Startup (handshake, sensor calibration) plus a full TOC download take a
// few seconds on an idle machine; a busy one gets ten times that.
constexpr auto kConnectLimit = 60s;

TEST(SitlFirmware, ConnectsAndProbesTheProtocolVersion) {
  SBLIMP_NEED_FIRMWARE();
  Rig rig("connect");
  ASSERT_TRUE(rig.plugin.ok()) << rig.plugin.error();
  ASSERT_TRUE(rig.firmware->running()) << rig.firmware->error();
  Connection c(rig.Options(), Connection::FactoryFor(rig.uri()));
  const std::int64_t t0 = SteadyNs();
  ASSERT_TRUE(PollUntil(c, [&] { return c.state() == State::kConnected; }, kConnectLimit))
      << c.status().reason;
  const connection::Status s = c.status();
  std::printf("connect (firmware start, probe, TOCs, blocks): %.2f s; protocol %d\n",
              static_cast<double>(SteadyNs() - t0) * 1e-9, s.protocol_version);
  EXPECT_EQ(s.protocol_version, 7);  // this fork: legacy generic setpoint types
  EXPECT_EQ(s.counters.decode_errors, 0u) << s.last_decode_error;
  EXPECT_EQ(rig.plugin.handshakes(), 1u);
  // The firmware's own version reply, byte for byte: `00` then an int, size 5.
  bool seen = false;
  for (const TracedPacket& p : rig.plugin.trace()) {
    if (p.leg == Leg::kToClient && p.bytes.size() == 6 && (p.bytes[0] & 0xF3) == 0xD1 &&
        p.bytes[1] == 0) {
      seen = true;
      EXPECT_EQ(p.bytes[2], 7);
      EXPECT_EQ(p.bytes[3] | p.bytes[4] | p.bytes[5], 0);
    }
  }
  EXPECT_TRUE(seen) << "no 5-byte protocol version reply in the trace";
}

TEST(SitlFirmware, BothTocsAreDownloadedCachedAndReused) {
  SBLIMP_NEED_FIRMWARE();
  Rig rig("toc");
  ASSERT_TRUE(rig.plugin.ok()) << rig.plugin.error();
  connection::TocStatus log_first, param_first;
  {
    Connection c(rig.Options(), Connection::FactoryFor(rig.uri()));
    const std::int64_t t0 = SteadyNs();
    ASSERT_TRUE(PollUntil(c, [&] { return c.state() == State::kConnected; }, kConnectLimit))
        << c.status().reason;
    const connection::Status s = c.status();
    log_first = s.log_toc;
    param_first = s.param_toc;
    std::printf("first connect: %.2f s; log TOC %u items crc %08x, param TOC %u items crc %08x\n",
                static_cast<double>(SteadyNs() - t0) * 1e-9, log_first.count, log_first.crc,
                param_first.count, param_first.crc);
    EXPECT_FALSE(log_first.from_cache);
    EXPECT_FALSE(param_first.from_cache);
    EXPECT_GT(log_first.count, 100u);
    EXPECT_GT(param_first.count, 100u);
    EXPECT_GE(log_first.items_requested, log_first.count);
    EXPECT_EQ(s.counters.decode_errors, 0u) << s.last_decode_error;
  }
  Connection again(rig.Options(), Connection::FactoryFor(rig.uri()));
  const std::int64_t t1 = SteadyNs();
  ASSERT_TRUE(PollUntil(again, [&] { return again.state() == State::kConnected; }, kConnectLimit))
      << again.status().reason;
  const connection::Status s = again.status();
  std::printf("second connect, TOCs from the cache: %.2f s\n",
              static_cast<double>(SteadyNs() - t1) * 1e-9);
  EXPECT_TRUE(s.log_toc.from_cache);
  EXPECT_TRUE(s.param_toc.from_cache);
  EXPECT_EQ(s.log_toc.items_requested, 0u);
  EXPECT_EQ(s.param_toc.items_requested, 0u);
  EXPECT_EQ(s.log_toc.crc, log_first.crc);
  EXPECT_EQ(s.param_toc.crc, param_first.crc);
}

}  // namespace
}  // namespace sblimp::sitl
