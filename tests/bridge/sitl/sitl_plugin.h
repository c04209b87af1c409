#pragma once
/// @file
/// SitlPlugin: what CrazySim's Gazebo plugin (crazysim_plugin.cpp) is to a
/// SITL Crazyflie, for tests: the UDP server both sides talk to.
///
/// - Firmware side: a UDP server on firmware_port(). The firmware (`cf2 PORT
///   127.0.0.1`) is a client: it sends one byte `F3` and waits for `F3` back,
///   then sends every CRTP packet to us and takes packets only from us. A
///   restarted firmware handshakes again from a new port; the plugin answers
///   and from then on talks to the new one (restarts() counts them).
/// - Sensors: a 1 kHz feed (its own thread, wall clock) of IMU packets, port 9
///   ch 0 `90 00 ax ay az gx gy gz` (int16 LE; 2048 = 1 g, 65536 = 4000 deg/s),
///   level and at rest: acc (0, 0, 1 g), gyro 0. The firmware's stabilizer runs
///   once per IMU packet and its rate supervisor expects 997..1003 Hz.
/// - Motors: the firmware's port 9 packets of 8 bytes (four uint16 PWM ratios,
///   m1..m4) are kept (motors()), never forwarded, as the plugin does; so are
///   its other port 9 packets (gyro bias found).
/// - Client side: a UDP server on client_port() for a cflib-like client (the
///   bridge's UdpTransport, itself a client): an empty null packet `FF` is
///   echoed as `FF`; every other packet goes to the firmware, and every
///   firmware packet that is not port 9 goes to the last client address seen.
/// - Trace: every datagram either way, timed (steady clock), in order.
///
/// Thread-safe: the accessors copy under a lock.

#include <atomic>
#include <cstdint>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace sblimp::sitl {

/// Where a traced datagram went.
enum class Leg : std::uint8_t {
  kFromFirmware,  ///< firmware -> plugin
  kToFirmware,    ///< plugin -> firmware (forwarded client packets, sensors, handshake)
  kFromClient,    ///< client -> plugin
  kToClient,      ///< plugin -> client (forwarded firmware packets, echoes)
};
const char* ToString(Leg leg);

struct TracedPacket {
  std::int64_t t_ns = 0;  ///< steady clock
  Leg leg = Leg::kFromFirmware;
  std::vector<std::uint8_t> bytes;  ///< the whole datagram, header first
};

struct MotorSample {
  std::int64_t t_ns = 0;  ///< steady clock of arrival
  std::uint16_t pwm[4] = {0, 0, 0, 0};  ///< m1..m4, 0..65535
  std::size_t trace_index = 0;  ///< its place in trace()
};

struct SitlPluginCounters {
  std::uint64_t handshakes = 0;     ///< firmware `F3` answered
  std::uint64_t imu_sent = 0;       ///< IMU packets sent
  std::uint64_t to_firmware = 0;    ///< client packets forwarded to the firmware
  std::uint64_t to_client = 0;      ///< firmware packets forwarded to the client
  std::uint64_t echoes = 0;         ///< null packets echoed to the client
  std::uint64_t motor_packets = 0;  ///< port 9 motor packets kept
  std::uint64_t dropped = 0;        ///< client packets with no firmware yet, firmware packets with no client
};

class SitlPlugin {
 public:
  /// Binds both servers on 127.0.0.1, ephemeral ports; starts the threads.
  /// ok() false (error() says why) when a socket cannot be had.
  /// imu_hz: the feed's rate, 1..2000 Hz (the firmware wants 1000).
  explicit SitlPlugin(double imu_hz = 1000.0);
  ~SitlPlugin();
  SitlPlugin(const SitlPlugin&) = delete;
  SitlPlugin& operator=(const SitlPlugin&) = delete;

  bool ok() const { return ok_; }
  const std::string& error() const { return error_; }
  std::uint16_t firmware_port() const { return firmware_port_; }
  std::uint16_t client_port() const { return client_port_; }

  /// Handshakes answered (a restarted firmware handshakes again).
  std::uint64_t handshakes() const;
  SitlPluginCounters counters() const;
  std::vector<TracedPacket> trace() const;
  std::size_t trace_size() const;
  std::vector<MotorSample> motors() const;
  /// The latest motor sample, or one with t_ns 0 when none came yet.
  MotorSample last_motors() const;
  /// Steady clock of the firmware's last packet; 0 before the first.
  std::int64_t last_firmware_ns() const;
  /// Forgets the trace and the motor samples (counters stay).
  void ClearTrace();

 private:
  void ServeLoop();
  void ImuLoop(double hz);
  void Record(Leg leg, const std::uint8_t* bytes, std::size_t n);
  void SendToFirmware(const std::uint8_t* bytes, std::size_t n);

  bool ok_ = false;
  std::string error_;
  int fw_fd_ = -1, client_fd_ = -1;
  std::uint16_t firmware_port_ = 0, client_port_ = 0;
  std::atomic<bool> stop_{false};
  std::thread serve_, imu_;

  mutable std::mutex mu_;
  bool have_firmware_ = false, have_client_ = false;
  std::int64_t last_firmware_ns_ = 0;
  std::uint32_t fw_addr_ = 0, client_addr_ = 0;  // network order
  std::uint16_t fw_port_ = 0, cl_port_ = 0;      // network order
  SitlPluginCounters counters_;
  std::vector<TracedPacket> trace_;
  std::vector<MotorSample> motors_;
};

/// A child process, its stdout and stderr appended to a log file. Stop()
/// sends SIGTERM, then SIGKILL after 2 s; the destructor stops it.
class ChildProcess {
 public:
  ChildProcess(std::vector<std::string> argv, const std::string& log_path);
  ~ChildProcess();
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;
  bool running() const { return pid_ > 0; }
  const std::string& error() const { return error_; }
  /// Waits up to timeout_ms for it to exit: its exit code, 128 + signal, or
  /// -1 when it is still running (or never started).
  int Wait(int timeout_ms);
  /// Sends `signal` (SIGINT, SIGTERM), then Wait(timeout_ms).
  int Signal(int signal, int timeout_ms);
  void Stop();

 private:
  int pid_ = -1;
  std::string error_;
};

/// The firmware: `cf2 PORT 127.0.0.1`, under `stdbuf -oL` when there is one
/// (its DEBUG_PRINTs go to a buffered stdout, lost when it is killed).
class FirmwareProcess : public ChildProcess {
 public:
  FirmwareProcess(const std::string& binary, std::uint16_t port, const std::string& log_path)
      : ChildProcess(Argv(binary, port), log_path) {}
  static std::vector<std::string> Argv(const std::string& binary, std::uint16_t port);
};

}  // namespace sblimp::sitl
