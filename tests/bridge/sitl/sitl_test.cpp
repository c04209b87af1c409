// The bridge against the real Crazyflie firmware, built natively as software
// in the loop (cmake/SblimpCrazyflieSitl.cmake), behind SitlPlugin, a stand-in
// for CrazySim's Gazebo plugin. Each test starts its own firmware process.
// Skipped, saying why, when the firmware was not built.

#include <gtest/gtest.h>

#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <atomic>
#include <memory>
#include <mutex>
#include <optional>
#include <variant>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "cpu_share.h"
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

// Why the firmware cannot run here, or "" when it can.
std::string FirmwareMissing() {
  if (std::string(SBLIMP_CF_SITL_MISSING).empty() == false) return SBLIMP_CF_SITL_MISSING;
  if (::access(SBLIMP_CF_SITL_BINARY, X_OK) != 0)
    return std::string(SBLIMP_CF_SITL_BINARY) + " is not an executable (build target crazyflie_sitl)";
  return "";
}

// The firmware is a real-time program: its stabilizer runs once per IMU
// packet, which the plugin sends at 1 kHz of wall time, and starved of CPU it
// has gone silent mid-connect. So like every wall-clock test these skip,
// saying so, on a machine too busy for it (FirmwareMinCpuShare says how busy).
#define SBLIMP_NEED_FIRMWARE()                                                      \
  do {                                                                              \
    const std::string missing = FirmwareMissing();                                  \
    if (!missing.empty())                                                           \
      GTEST_SKIP() << "the Crazyflie SITL firmware is not available: " << missing; \
    SBLIMP_SKIP_WHEN_CPU_SHARE_BELOW(::sblimp::testing::FirmwareMinCpuShare(),       \
                                     "the Crazyflie firmware in real time");          \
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

// A plugin and one firmware process behind it. The POSIX port of FreeRTOS
// the firmware runs on has been seen to hang on this busy machine (no packet
// at all, motors included, after a few seconds; its threads are switched with
// signals, printf's lock held or not): a guard restarts a firmware silent for
// 3 s and counts it (hangs), which the bridge then meets as a reboot.
struct Rig {
  explicit Rig(const std::string& name) : dir(WorkDir(name)) {
    Start();
    guard = std::thread([this] {
      while (!stop_guard.load()) {
        std::this_thread::sleep_for(100ms);
        std::lock_guard<std::mutex> lock(firmware_mutex);
        const std::int64_t last = plugin.last_firmware_ns();
        if (last > 0 && last > started_ns && SteadyNs() - last > 3000 * kMs) {
          ++hangs;
          std::printf("the firmware went silent for 3 s: restarted (a POSIX-port hang)\n");
          firmware.reset();
          StartLocked();
        }
      }
    });
  }
  // Leaves the firmware's console text (CRTP port 0) in console.txt and, when
  // the test failed or SBLIMP_SITL_TRACE is set, every packet in trace.txt.
  ~Rig() {
    stop_guard.store(true);
    guard.join();
    firmware.reset();
    const auto packets = plugin.trace();
    if (std::FILE* f = std::fopen((dir + "/console.txt").c_str(), "w")) {
      for (const TracedPacket& p : packets)
        if (p.leg == Leg::kFromFirmware && p.bytes.size() > 1 && (p.bytes[0] & 0xF3) == 0x00)
          std::fwrite(p.bytes.data() + 1, 1, p.bytes.size() - 1, f);
      std::fclose(f);
    }
    if (!::testing::Test::HasFailure() && std::getenv("SBLIMP_SITL_TRACE") == nullptr) return;
    if (std::FILE* f = std::fopen((dir + "/trace.txt").c_str(), "w")) {
      const std::int64_t t0 = packets.empty() ? 0 : packets.front().t_ns;
      for (const TracedPacket& p : packets) {
        std::fprintf(f, "%10.4f %-14s", static_cast<double>(p.t_ns - t0) * 1e-9, ToString(p.leg));
        for (std::uint8_t b : p.bytes) std::fprintf(f, " %02x", b);
        std::fputc('\n', f);
      }
      std::fclose(f);
    }
  }
  void Start() {
    std::lock_guard<std::mutex> lock(firmware_mutex);
    StartLocked();
  }
  void StartLocked() {
    started_ns = SteadyNs();
    firmware = std::make_unique<FirmwareProcess>(SBLIMP_CF_SITL_BINARY, plugin.firmware_port(),
                                                 dir + "/cf2.log");
  }
  void Restart() {
    std::lock_guard<std::mutex> lock(firmware_mutex);
    firmware.reset();
    StartLocked();
  }
  bool running() {
    std::lock_guard<std::mutex> lock(firmware_mutex);
    return firmware && firmware->running();
  }
  link::LinkUri uri() const { return link::UdpUri{"127.0.0.1", plugin.client_port()}; }
  ConnectionOptions Options() const {
    ConnectionOptions o;
    o.toc_cache_dir = dir + "/toc";
    return o;
  }
  std::string dir;
  SitlPlugin plugin;
  std::mutex firmware_mutex;  // guards firmware and started_ns (the guard thread restarts it)
  std::unique_ptr<FirmwareProcess> firmware;
  std::int64_t started_ns = 0;
  std::atomic<int> hangs{0};
  std::atomic<bool> stop_guard{false};
  std::thread guard;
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
  ASSERT_TRUE(rig.running());
  Connection c(rig.Options(), Connection::FactoryFor(rig.uri()));
  const std::int64_t t0 = SteadyNs();
  ASSERT_TRUE(PollUntil(c, [&] { return c.state() == State::kConnected; }, kConnectLimit))
      << c.status().reason;
  const connection::Status s = c.status();
  std::printf("connect (firmware start, probe, TOCs, blocks): %.2f s; protocol %d\n",
              static_cast<double>(SteadyNs() - t0) * 1e-9, s.protocol_version);
  EXPECT_EQ(s.protocol_version, 7);  // this fork: legacy generic setpoint types
  EXPECT_EQ(s.counters.decode_errors, 0u) << s.last_decode_error;
  EXPECT_EQ(rig.plugin.handshakes(), 1u + static_cast<unsigned>(rig.hangs.load()));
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
    EXPECT_GT(log_first.count, 100u);
    EXPECT_GT(param_first.count, 100u);
    EXPECT_EQ(s.counters.decode_errors, 0u) << s.last_decode_error;
    // The status describes the link that reached kConnected. On a busy
    // machine the first link may be lost mid-connect (a request timed
    // out), and the next one then rightly loads what the first downloaded.
    if (s.counters.reconnect_attempts == 0) {
      EXPECT_FALSE(log_first.from_cache);
      EXPECT_FALSE(param_first.from_cache);
      EXPECT_GE(log_first.items_requested, log_first.count);
    } else {
      std::printf("connected at link attempt %llu (busy machine): TOCs from the first one's cache\n",
                  static_cast<unsigned long long>(s.counters.reconnect_attempts + 1));
    }
    // Either way every log TOC item crossed the wire once, before any
    // cache existed: item requests (log port 5, channel 0, command 2).
    std::set<std::uint16_t> items_asked;
    for (const TracedPacket& p : rig.plugin.trace())
      if (p.leg == Leg::kToFirmware && p.bytes.size() >= 4 && (p.bytes[0] & 0xF3) == 0x50 &&
          p.bytes[1] == 2)
        items_asked.insert(static_cast<std::uint16_t>(p.bytes[2] | (p.bytes[3] << 8)));
    EXPECT_EQ(items_asked.size(), log_first.count);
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

// Connects with `o` and polls until connected; fails the test otherwise.
#define SBLIMP_CONNECT(c)                                                                   \
  ASSERT_TRUE(PollUntil((c), [&] { return (c).state() == State::kConnected; }, kConnectLimit)) \
      << (c).status().reason

TEST(SitlFirmware, LogBlocksStreamAndAMissingVariableDisablesOnlyItsBlock) {
  SBLIMP_NEED_FIRMWARE();
  Rig rig("blocks");
  ASSERT_TRUE(rig.plugin.ok()) << rig.plugin.error();
  Connection c(rig.Options(), Connection::FactoryFor(rig.uri()));
  int imu = 0, estimates = 0;
  connection::ImuSample last_imu;
  c.set_imu_callback([&](const connection::ImuSample& s) {
    ++imu;
    last_imu = s;
  });
  c.set_estimate_callback([&](const connection::EstimateSample&) { ++estimates; });
  SBLIMP_CONNECT(c);
  PollUntil(c, [&] { return imu >= 100 && estimates >= 20; }, 30s);
  const connection::Status s = c.status();
  std::printf("imu records %d, estimates %d in the first seconds\n", imu, estimates);
  EXPECT_GE(imu, 100);
  EXPECT_GE(estimates, 20);
  EXPECT_EQ(s.blocks_active, 3);  // imu, position, quaternion
  bool battery_warned = false;
  for (const auto& b : s.blocks) {
    if (b.name == "battery") {
      EXPECT_FALSE(b.active);
      EXPECT_NE(b.reason.find("pm.vbat"), std::string::npos) << b.reason;
    } else {
      EXPECT_TRUE(b.active) << b.name << ": " << b.reason;
    }
  }
  for (const auto& w : s.warnings) battery_warned |= w.find("pm.vbat") != std::string::npos;
  EXPECT_TRUE(battery_warned) << "no warning names pm.vbat";
  // The plugin feeds a level vehicle at rest: 1 g up, no rotation.
  EXPECT_NEAR(last_imu.accel_g[2], 1.0f, 0.05f);
  EXPECT_NEAR(last_imu.gyro_dps[0], 0.0f, 1.0f);
  EXPECT_EQ(s.counters.decode_errors, 0u) << s.last_decode_error;
}

// Reads one param by id over a fresh link, as cflib's param.py does.
std::optional<crtp::ParamValue> ReadParam(const link::LinkUri& uri, std::uint16_t id) {
  link::UdpTransport l(std::get<link::UdpUri>(uri));
  if (!l.ok()) return std::nullopt;
  const auto req = crtp::Encode(crtp::ParamReadRequest{id}, 7);
  if (!req.ok()) return std::nullopt;
  for (int attempt = 0; attempt < 20; ++attempt) {
    if (l.Send(req.value()) != link::LinkOutcome::kOk) return std::nullopt;
    const auto end = std::chrono::steady_clock::now() + 200ms;
    crtp::Packet p;
    while (std::chrono::steady_clock::now() < end) {
      if (l.Receive(&p, 20) != link::LinkOutcome::kOk) continue;
      const auto m = crtp::Decode(p, crtp::Direction::kFromCrazyflie);
      if (!m.ok()) continue;
      if (const auto* r = std::get_if<crtp::ParamReadReply>(&m.value())) {
        if (r->id == id && r->status == 0) return r->value;
      }
    }
  }
  return std::nullopt;
}

TEST(SitlFirmware, TheControllerParamIsWrittenAndReadBack) {
  SBLIMP_NEED_FIRMWARE();
  Rig rig("controller");
  ASSERT_TRUE(rig.plugin.ok()) << rig.plugin.error();
  ConnectionOptions o = rig.Options();
  o.controller = 2;  // Mellinger in this fork (controller.h), as in upstream
  std::uint16_t id = 0;
  crtp::ParamType type = crtp::ParamType::kUint8;
  {
    Connection c(o, Connection::FactoryFor(rig.uri()));
    SBLIMP_CONNECT(c);
    const connection::Status s = c.status();
    EXPECT_TRUE(s.warnings.empty() || s.warnings.size() == 1) << s.warnings.front();  // pm.vbat
    const connection::TocItem* item = c.param_toc().Find("stabilizer.controller");
    ASSERT_NE(item, nullptr);
    id = item->id;
    type = static_cast<crtp::ParamType>(item->type & 0x0F);
  }
  const auto value = ReadParam(rig.uri(), id);
  ASSERT_TRUE(value.has_value()) << "no answer to the param read";
  const auto v = crtp::ParamAsInt(type, *value);
  ASSERT_TRUE(v.ok());
  EXPECT_EQ(v.value(), 2);
}

// Packets that carry a stop setpoint (generic commander type 0) to the firmware.
bool IsStop(const TracedPacket& p) {
  return p.leg == Leg::kToFirmware && p.bytes.size() == 2 && (p.bytes[0] & 0xF3) == 0x70 &&
         p.bytes[1] == 0;
}
bool AllZero(const MotorSample& m) { return (m.pwm[0] | m.pwm[1] | m.pwm[2] | m.pwm[3]) == 0; }

TEST(SitlFirmware, SetpointsAndExtposeAreTakenAndTheExitStopsTheMotorsAtOnce) {
  SBLIMP_NEED_FIRMWARE();
  Rig rig("setpoints");
  ASSERT_TRUE(rig.plugin.ok()) << rig.plugin.error();
  ConnectionOptions o = rig.Options();
  o.log_imu = false;
  auto c = std::make_unique<Connection>(o, Connection::FactoryFor(rig.uri()));
  connection::EstimateSample est;
  c->set_estimate_callback([&](const connection::EstimateSample& s) { est = s; });
  SBLIMP_CONNECT(*c);
  // A pose away from the origin at 50 Hz and a velocity setpoint re-sent
  // while valid: the estimate must follow the pose, the motors must run.
  const crtp::ExtPose pose{0.5f, -0.3f, 0.2f, 0, 0, 0, 1};
  std::int64_t next_pose_ns = 0;
  std::uint64_t poses = 0;
  ASSERT_TRUE(c->SendSetpoint(crtp::VelocityWorld{0, 0, 0, 0}, SteadyNs(), 60'000 * kMs));
  const bool followed = PollUntil(
      *c,
      [&] {
        return est.has_position && std::fabs(est.p_m[0] - pose.x_m) < 0.05f &&
               std::fabs(est.p_m[1] - pose.y_m) < 0.05f && std::fabs(est.p_m[2] - pose.z_m) < 0.05f;
      },
      30s,
      [&](std::int64_t now) {
        if (now >= next_pose_ns) {
          next_pose_ns = now + 20 * kMs;
          if (c->SendNow(pose)) ++poses;
        }
      });
  EXPECT_TRUE(followed) << "estimate (" << est.p_m[0] << ", " << est.p_m[1] << ", " << est.p_m[2]
                        << ") after " << poses << " poses";
  // Keep it flying a little, then look at the motors.
  PollUntil(*c, [] { return false; }, 1000ms, [&](std::int64_t now) {
    if (now >= next_pose_ns) {
      next_pose_ns = now + 20 * kMs;
      if (c->SendNow(pose)) ++poses;
    }
  });
  const MotorSample before = rig.plugin.last_motors();
  EXPECT_GT(before.t_ns, 0) << "no motor packets";
  EXPECT_FALSE(AllZero(before)) << "motors off while a velocity setpoint is valid";
  const connection::Status s = c->status();
  std::printf("setpoints sent %llu (+%llu re-sends), poses %llu; motors m1..m4 %u %u %u %u\n",
              static_cast<unsigned long long>(s.counters.setpoints_sent),
              static_cast<unsigned long long>(s.counters.setpoint_resends),
              static_cast<unsigned long long>(poses), before.pwm[0], before.pwm[1], before.pwm[2],
              before.pwm[3]);
  EXPECT_EQ(s.counters.decode_errors, 0u) << s.last_decode_error;

  // Letting go as the bridge does: cflib's stop, repeated every 20 ms for
  // 200 ms since UDP has no acks (a starved firmware's 5-deep receive queue
  // drops packets), then the Connection's destructor sends one more.
  const std::int64_t exit_ns = SteadyNs();
  for (int i = 0; i < 10; ++i) {
    EXPECT_TRUE(c->StopMotors());
    std::this_thread::sleep_for(20ms);
  }
  c.reset();
  std::this_thread::sleep_for(1000ms);
  const auto trace = rig.plugin.trace();
  const auto motors = rig.plugin.motors();
  std::int64_t stop_ns = -1;
  for (const TracedPacket& p : trace)
    if (p.t_ns >= exit_ns && IsStop(p)) {
      stop_ns = p.t_ns;
      break;
    }
  ASSERT_GE(stop_ns, 0) << "no stop setpoint reached the firmware after the exit";
  std::int64_t off_ns = -1;
  for (const MotorSample& m : motors)
    if (m.t_ns >= stop_ns && AllZero(m)) {
      off_ns = m.t_ns;
      break;
    }
  ASSERT_GE(off_ns, 0) << "motors still on 1 s after the stop";
  std::printf("exit to stop packet %.1f ms, stop to motors off %.1f ms\n",
              static_cast<double>(stop_ns - exit_ns) * 1e-6,
              static_cast<double>(off_ns - stop_ns) * 1e-6);
  // The watchdog would take 2000 ms; the stop acts on the next control step.
  EXPECT_LT(off_ns - exit_ns, 500 * kMs);
}

// The e-stop this firmware knows (protocol 7: localization port 6, type 3)
// latches: the motors stop and stay off while setpoints keep coming.
TEST(SitlFirmware, TheEmergencyStopLatchesTheMotorsOff) {
  SBLIMP_NEED_FIRMWARE();
  Rig rig("estop");
  ASSERT_TRUE(rig.plugin.ok()) << rig.plugin.error();
  ConnectionOptions o = rig.Options();
  o.log_imu = false;
  Connection c(o, Connection::FactoryFor(rig.uri()));
  SBLIMP_CONNECT(c);
  ASSERT_TRUE(c.SendSetpoint(crtp::VelocityWorld{0, 0, 0, 0}, SteadyNs(), 60'000 * kMs));
  ASSERT_TRUE(PollUntil(c, [&] { return !AllZero(rig.plugin.last_motors()); }, 20s))
      << "the motors never ran";
  const std::int64_t estop_ns = SteadyNs();
  ASSERT_TRUE(c.SendEmergencyStop());
  // The agent goes on asking: a fresh velocity setpoint every 100 ms for 2 s.
  std::int64_t next_ns = 0;
  PollUntil(c, [] { return false; }, 2000ms, [&](std::int64_t now) {
    if (now >= next_ns) {
      next_ns = now + 100 * kMs;
      EXPECT_TRUE(c.SendSetpoint(crtp::VelocityWorld{0, 0, 0.1f, 0}, now, 300 * kMs));
    }
  });
  std::int64_t off_ns = -1;
  std::uint64_t on_after_off = 0;
  for (const MotorSample& m : rig.plugin.motors()) {
    if (m.t_ns < estop_ns) continue;
    if (off_ns < 0 && AllZero(m)) off_ns = m.t_ns;
    if (off_ns >= 0 && !AllZero(m)) ++on_after_off;
  }
  ASSERT_GE(off_ns, 0) << "the motors ran on after the e-stop";
  std::printf("e-stop to motors off: %.1f ms\n", static_cast<double>(off_ns - estop_ns) * 1e-6);
  EXPECT_LT(off_ns - estop_ns, 500 * kMs);
  EXPECT_EQ(on_after_off, 0u) << "motor packets not all zero after the e-stop, setpoints notwithstanding";
}

TEST(SitlFirmware, AFirmwareRestartIsDetectedAndReconnected) {
  SBLIMP_NEED_FIRMWARE();
  Rig rig("restart");
  ASSERT_TRUE(rig.plugin.ok()) << rig.plugin.error();
  ConnectionOptions o = rig.Options();
  o.reconnect_backoff_ms = 200;
  Connection c(o, Connection::FactoryFor(rig.uri()));
  SBLIMP_CONNECT(c);
  rig.Restart();
  const std::int64_t t0 = SteadyNs();
  ASSERT_TRUE(PollUntil(c, [&] { return c.status().counters.reconnects >= 1 &&
                                        c.state() == State::kConnected; },
                        kConnectLimit))
      << c.status().reason;
  const connection::Status s = c.status();
  std::printf("restart to reconnected: %.2f s (log stalls %llu, TOCs from cache %d)\n",
              static_cast<double>(SteadyNs() - t0) * 1e-9,
              static_cast<unsigned long long>(s.counters.log_stalls), s.log_toc.from_cache ? 1 : 0);
  EXPECT_EQ(rig.plugin.handshakes(), 2u + static_cast<unsigned>(rig.hangs.load()));
  EXPECT_TRUE(s.log_toc.from_cache);
  EXPECT_EQ(s.blocks_active, 3);
  EXPECT_EQ(s.counters.decode_errors, 0u) << s.last_decode_error;
}

#ifdef SBLIMP_SITL_CHAIN
// The value after "key": in one line of JSON (first occurrence), as a number
// (true 1, false 0); NaN when absent.
double JsonNumber(const std::string& json, const std::string& key) {
  auto at = json.find("\"" + key + "\":");
  if (at == std::string::npos) return NAN;
  at += key.size() + 3;
  while (at < json.size() && json[at] == ' ') ++at;
  if (json.compare(at, 4, "true") == 0) return 1;
  if (json.compare(at, 5, "false") == 0) return 0;
  return std::atof(json.c_str() + at);
}

// The last complete line of a text ("" when none).
std::string LastLine(const std::string& text) {
  const auto end = text.find_last_of('\n');
  if (end == std::string::npos || end == 0) return "";
  const auto start = text.find_last_of('\n', end - 1);
  return text.substr(start == std::string::npos ? 0 : start + 1,
                     end - (start == std::string::npos ? 0 : start + 1));
}

std::string ReadFile(const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "r");
  if (f == nullptr) return "";
  std::string text;
  char buf[4096];
  std::size_t n = 0;
  while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) text.append(buf, n);
  std::fclose(f);
  return text;
}

// The real-vehicle chain as on a flying day, with the firmware instead of a
// Crazyflie: sblimp-mocap replays a pose, sblimp-agent steps on its ticks in
// real time, sblimp-bridge links the firmware; 25 s of it, ended by SIGTERM.
TEST(SitlFirmware, TheRealVehicleChainRunsAgainstTheFirmware) {
  SBLIMP_NEED_FIRMWARE();  // skips a too-busy machine: the agent runs on the wall clock too
  Rig rig("chain");
  ASSERT_TRUE(rig.plugin.ok()) << rig.plugin.error();
  const std::string swarm = rig.dir + "/swarm.yaml";
  {
    std::FILE* f = std::fopen(swarm.c_str(), "w");
    ASSERT_NE(f, nullptr);
    std::fprintf(f,
                 "world: %s/deploy/worlds/empty.yaml\n"
                 "geofence: {min_W_m: [-3, -3, -1], max_W_m: [3, 3, 3]}\n"
                 "vehicles:\n"
                 "  - id: 1\n"
                 "    start: {p_W_m: [0.5, -0.3, 1], yaw_deg: 0}\n"
                 "    mission: {circle: {center_W_m: [0, 0, 1], radius_m: 1, speed_mps: 0.1}}\n"
                 "    hardware: {uri: \"udp://127.0.0.1:%u\", rigid_body: 1}\n",
                 SBLIMP_SOURCE_DIR, static_cast<unsigned>(rig.plugin.client_port()));
    std::fclose(f);
  }
  const std::string csv = rig.dir + "/pose.csv";
  {
    std::FILE* f = std::fopen(csv.c_str(), "w");
    ASSERT_NE(f, nullptr);
    std::fprintf(f, "t_s,rigid_body_id,x,y,z,qw,qx,qy,qz,tracking_valid\n");
    for (int i = 0; i < 40 * 100; ++i) std::fprintf(f, "%.2f,1,0.5,-0.3,1,1,0,0,0,1\n", 0.01 * i);
    std::fclose(f);
  }
  const std::string domain = std::to_string(SBLIMP_SITL_DOMAIN);
  const std::string summary_path = rig.dir + "/bridge.json";
  // The bridge's TOC cache under the run, not in the user's ~/.cache.
  ::setenv("XDG_CACHE_HOME", (rig.dir + "/cache").c_str(), 1);
  // The bridge is ended as an operator ends it, with SIGTERM (its --duration
  // is only a backstop): the stop must go out on that path too.
  const std::int64_t start_ns = SteadyNs();
  ChildProcess bridge({SBLIMP_BRIDGE_PATH, "--swarm", swarm, "--domain", domain, "--duration", "90",
                       "--summary", summary_path},
                      rig.dir + "/bridge.log");
  ChildProcess agent({SBLIMP_AGENT_PATH, "--vehicle", "1", "--swarm", swarm, "--mode", "realtime",
                      "--domain", domain, "--idle-exit", "10"},
                     rig.dir + "/agent.log");
  ChildProcess mocap({SBLIMP_MOCAP_PATH, "run", "--swarm", swarm, "--replay", csv, "--rate-hz",
                      "100", "--up-axis", "z", "--mode", "realtime", "--domain", domain,
                      "--duration", "30"},
                     rig.dir + "/mocap.log");
  ASSERT_TRUE(bridge.running() && agent.running() && mocap.running());
  // Subscribers on the bridge's topics, as an operator would watch them.
  auto echo = [&](const char* topic) {
    return std::make_unique<ChildProcess>(
        std::vector<std::string>{SBLIMP_CMD_PATH, "--domain", domain, "--vehicle", "1", "echo",
                                 topic, "--count", "50", "--timeout", "60"},
        rig.dir + "/echo_" + topic + ".jsonl");
  };
  auto echo_imu = echo("imu");
  auto echo_onboard = echo("onboard");
  auto echo_link = echo("link");
  // 25 s of the chain, then SIGTERM.
  while (SteadyNs() - start_ns < 25'000 * kMs && bridge.running()) std::this_thread::sleep_for(50ms);
  ASSERT_TRUE(bridge.running()) << "the bridge ended early:\n" << ReadFile(rig.dir + "/bridge.log");
  const int bridge_rc = bridge.Signal(SIGTERM, 20'000);
  const std::int64_t bridge_exit_ns = SteadyNs();
  EXPECT_EQ(bridge_rc, 0) << ReadFile(rig.dir + "/bridge.log");
  std::this_thread::sleep_for(500ms);
  mocap.Stop();
  agent.Stop();
  for (auto* e : {echo_imu.get(), echo_onboard.get(), echo_link.get()})
    EXPECT_EQ(e->Wait(10'000), 0) << "a topic echo did not get its 50 samples";
  for (const char* topic : {"imu", "onboard", "link"}) {
    const std::string text = ReadFile(rig.dir + "/echo_" + topic + ".jsonl");
    std::printf("%s, last sample: %s\n", topic, LastLine(text).c_str());
  }
  // Every LinkStatus sample: UDP, so no radio acks, and no decode error; one
  // at least while connected with the echoes counted (a rate in (0, 1], not
  // the -1 of a peer that does not echo) and log records coming. A busy
  // machine may cost a reconnect, whose samples say link down, and starves
  // the firmware's logging: the healthy figures are printed, not required.
  std::string link_text = ReadFile(rig.dir + "/echo_link.jsonl"), measured_sample;
  int link_samples = 0, healthy_samples = 0;
  for (std::size_t at = 0, nl; (nl = link_text.find('\n', at)) != std::string::npos; at = nl + 1) {
    const std::string line = link_text.substr(at, nl - at);
    ++link_samples;
    EXPECT_EQ(JsonNumber(line, "radio_acks"), 0) << line;
    EXPECT_EQ(JsonNumber(line, "decode_errors"), 0) << line;
    const double ack_rate = JsonNumber(line, "ack_rate");
    EXPECT_TRUE(ack_rate == -1 || (ack_rate >= 0 && ack_rate <= 1)) << line;
    if (JsonNumber(line, "link_up") != 1) continue;
    if (ack_rate > 0 && JsonNumber(line, "rx_packets_per_s") > 0) measured_sample = line;
    if (ack_rate > 0.5 && JsonNumber(line, "rx_packets_per_s") > 50) ++healthy_samples;  // imu at 100 Hz
  }
  std::printf("LinkStatus: %d of %d samples connected with ack rate > 0.5 and > 50 packets/s\n",
              healthy_samples, link_samples);
  EXPECT_EQ(link_samples, 50);
  EXPECT_FALSE(measured_sample.empty())
      << "no LinkStatus sample connected with a measured ack rate:\n" << link_text;
  const std::string json = ReadFile(summary_path);
  ASSERT_FALSE(json.empty()) << "no bridge summary; log:\n" << ReadFile(rig.dir + "/bridge.log");
  std::printf("bridge summary: %s\n", json.c_str());
  EXPECT_EQ(JsonNumber(json, "interrupted"), 1);  // SIGTERM, not --duration
  EXPECT_GE(JsonNumber(json, "wall_time_s"), 20);
  EXPECT_EQ(JsonNumber(json, "decode_errors"), 0);
  EXPECT_EQ(JsonNumber(json, "protocol_version"), 7);
  EXPECT_GE(JsonNumber(json, "connects"), 1);
  EXPECT_GT(JsonNumber(json, "setpoints_forwarded"), 100);  // 20 s of agent ticks at least
  EXPECT_GT(JsonNumber(json, "poses_forwarded"), 500);
  EXPECT_GT(JsonNumber(json, "imu"), 500);        // Imu samples written to DDS
  EXPECT_GT(JsonNumber(json, "estimates"), 100);  // OnboardEstimate samples
  EXPECT_EQ(JsonNumber(json, "exit_stops"), 1);
  // LinkStatus: over UDP the share of null packets the plugin echoed, not 1.000 by fiat.
  EXPECT_GT(JsonNumber(json, "ack_rate"), 0.5);
  EXPECT_LE(JsonNumber(json, "ack_rate"), 1.0);
  // After the bridge's exit: the last packet it sent the firmware is the
  // stop, and the motors are off at once, not at the 2 s watchdog.
  const auto trace = rig.plugin.trace();
  std::int64_t last_stop_ns = -1;
  std::vector<const TracedPacket*> up;  // the bridge's packets to the firmware
  for (const TracedPacket& p : trace) {
    const bool sensor = p.bytes.size() > 1 && (p.bytes[0] >> 4) == 9;
    if (p.leg == Leg::kToFirmware && p.bytes.size() > 1 && !sensor) up.push_back(&p);
  }
  ASSERT_FALSE(up.empty());
  EXPECT_TRUE(IsStop(*up.back())) << "the bridge's last packet to the firmware is not a stop";
  std::size_t first = up.size() - 1;  // the first of the trailing stops (Run's end, then the destructor's)
  while (first > 0 && IsStop(*up[first - 1])) --first;
  last_stop_ns = up[first]->t_ns;
  MotorSample before_stop{}, off{};
  for (const MotorSample& m : rig.plugin.motors()) {
    if (m.t_ns < last_stop_ns) before_stop = m;
    if (m.t_ns >= last_stop_ns && AllZero(m)) {
      off = m;
      break;
    }
  }
  ASSERT_GT(off.t_ns, 0) << "motors still on after the bridge's last stop";
  std::printf("motors before the exit stop %u %u %u %u; off %.1f ms after it\n",
              before_stop.pwm[0], before_stop.pwm[1], before_stop.pwm[2], before_stop.pwm[3],
              static_cast<double>(off.t_ns - last_stop_ns) * 1e-6);
  EXPECT_FALSE(AllZero(before_stop)) << "the motors never ran: nothing for the stop to show";
  EXPECT_LT(off.t_ns - last_stop_ns, 500 * kMs);
  EXPECT_LT(last_stop_ns, bridge_exit_ns);
}
#endif  // SBLIMP_SITL_CHAIN

}  // namespace
}  // namespace sblimp::sitl
