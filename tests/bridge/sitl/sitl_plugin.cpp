#include "sitl_plugin.h"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>

extern char** environ;

namespace sblimp::sitl {

namespace {

constexpr std::size_t kMaxTrace = 4'000'000;  // entries; about an hour at 1 kHz each way
constexpr std::uint8_t kHandshake = 0xF3;
constexpr std::uint8_t kSimPort = 9;  // CRTP_PORT_SETPOINT_SIM

std::int64_t SteadyNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

int BindLoopback(std::uint16_t* port, std::string* error) {
  const int fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd < 0) {
    *error = std::string("socket: ") + std::strerror(errno);
    return -1;
  }
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = 0;
  if (::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
    *error = std::string("bind: ") + std::strerror(errno);
    ::close(fd);
    return -1;
  }
  socklen_t len = sizeof a;
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len);
  *port = ntohs(a.sin_port);
  return fd;
}

void SendTo(int fd, std::uint32_t addr, std::uint16_t port, const std::uint8_t* bytes,
            std::size_t n) {
  sockaddr_in to{};
  to.sin_family = AF_INET;
  to.sin_addr.s_addr = addr;
  to.sin_port = port;
  (void)::sendto(fd, bytes, n, 0, reinterpret_cast<const sockaddr*>(&to), sizeof to);
}

void PutI16(std::uint8_t* p, int v) {
  const auto u = static_cast<std::uint16_t>(static_cast<std::int16_t>(v));
  p[0] = static_cast<std::uint8_t>(u & 0xFF);
  p[1] = static_cast<std::uint8_t>(u >> 8);
}

}  // namespace

const char* ToString(Leg leg) {
  switch (leg) {
    case Leg::kFromFirmware: return "fw->plugin";
    case Leg::kToFirmware: return "plugin->fw";
    case Leg::kFromClient: return "client->plugin";
    case Leg::kToClient: return "plugin->client";
  }
  return "?";
}

SitlPlugin::SitlPlugin(double imu_hz) {
  if (!(imu_hz >= 1.0 && imu_hz <= 2000.0)) {
    error_ = "imu_hz must be in [1, 2000]";
    return;
  }
  fw_fd_ = BindLoopback(&firmware_port_, &error_);
  if (fw_fd_ < 0) return;
  client_fd_ = BindLoopback(&client_port_, &error_);
  if (client_fd_ < 0) return;
  trace_.reserve(1 << 16);
  ok_ = true;
  serve_ = std::thread([this] { ServeLoop(); });
  imu_ = std::thread([this, imu_hz] { ImuLoop(imu_hz); });
}

SitlPlugin::~SitlPlugin() {
  stop_.store(true);
  if (serve_.joinable()) serve_.join();
  if (imu_.joinable()) imu_.join();
  if (fw_fd_ >= 0) ::close(fw_fd_);
  if (client_fd_ >= 0) ::close(client_fd_);
}

void SitlPlugin::Record(Leg leg, const std::uint8_t* bytes, std::size_t n) {
  // mu_ held by the caller.
  if (trace_.size() >= kMaxTrace) return;
  trace_.push_back(TracedPacket{SteadyNs(), leg, std::vector<std::uint8_t>(bytes, bytes + n)});
}

void SitlPlugin::SendToFirmware(const std::uint8_t* bytes, std::size_t n) {
  // mu_ held by the caller.
  if (!have_firmware_) {
    ++counters_.dropped;
    return;
  }
  SendTo(fw_fd_, fw_addr_, fw_port_, bytes, n);
  Record(Leg::kToFirmware, bytes, n);
}

void SitlPlugin::ServeLoop() {
  pollfd fds[2] = {{fw_fd_, POLLIN, 0}, {client_fd_, POLLIN, 0}};
  std::uint8_t buf[64];
  while (!stop_.load()) {
    const int ready = ::poll(fds, 2, 20);
    if (ready <= 0) continue;
    for (int k = 0; k < 2; ++k) {
      if ((fds[k].revents & POLLIN) == 0) continue;
      sockaddr_in from{};
      socklen_t len = sizeof from;
      const ssize_t got =
          ::recvfrom(fds[k].fd, buf, sizeof buf, 0, reinterpret_cast<sockaddr*>(&from), &len);
      if (got <= 0) continue;
      const auto n = static_cast<std::size_t>(got);
      std::lock_guard<std::mutex> lock(mu_);
      if (k == 0) {  // the firmware's side
        Record(Leg::kFromFirmware, buf, n);
        last_firmware_ns_ = SteadyNs();
        if (n == 1 && buf[0] == kHandshake) {
          // A (re)started firmware: talk to it from now on.
          have_firmware_ = true;
          fw_addr_ = from.sin_addr.s_addr;
          fw_port_ = from.sin_port;
          ++counters_.handshakes;
          SendTo(fw_fd_, fw_addr_, fw_port_, &kHandshake, 1);
          Record(Leg::kToFirmware, &kHandshake, 1);
          continue;
        }
        if (!have_firmware_ || from.sin_addr.s_addr != fw_addr_ || from.sin_port != fw_port_)
          continue;  // an old instance, still talking
        const std::uint8_t port = static_cast<std::uint8_t>(buf[0] >> 4);
        if (port == kSimPort) {
          if (n == 9 && (buf[0] & 0x03) == 0) {
            MotorSample m;
            m.t_ns = trace_.empty() ? SteadyNs() : trace_.back().t_ns;
            for (int i = 0; i < 4; ++i)
              m.pwm[i] = static_cast<std::uint16_t>(buf[1 + 2 * i] | (buf[2 + 2 * i] << 8));
            m.trace_index = trace_.empty() ? 0 : trace_.size() - 1;
            motors_.push_back(m);
            ++counters_.motor_packets;
          }
          continue;  // sensors and motors stay here, as in CrazySim's plugin
        }
        if (!have_client_) {
          ++counters_.dropped;
          continue;
        }
        SendTo(client_fd_, client_addr_, cl_port_, buf, n);
        Record(Leg::kToClient, buf, n);
        ++counters_.to_client;
      } else {  // the client's side
        Record(Leg::kFromClient, buf, n);
        have_client_ = true;
        client_addr_ = from.sin_addr.s_addr;
        cl_port_ = from.sin_port;
        if (n == 1 && (buf[0] & 0xF3) == 0xF3) {  // an empty null packet: echo it
          SendTo(client_fd_, client_addr_, cl_port_, buf, n);
          Record(Leg::kToClient, buf, n);
          ++counters_.echoes;
          continue;
        }
        SendToFirmware(buf, n);
        ++counters_.to_firmware;
      }
    }
  }
}

void SitlPlugin::ImuLoop(double hz) {
  // Level and at rest: acc (0, 0, 1 g) at 2048 LSB/g, gyro 0.
  std::uint8_t imu[14] = {0x90, 0x00};
  PutI16(imu + 2, 0);
  PutI16(imu + 4, 0);
  PutI16(imu + 6, 2048);
  PutI16(imu + 8, 0);
  PutI16(imu + 10, 0);
  PutI16(imu + 12, 0);
  const auto period = std::chrono::nanoseconds(static_cast<std::int64_t>(std::llround(1e9 / hz)));
  auto next = std::chrono::steady_clock::now();
  while (!stop_.load()) {
    next += period;
    {
      std::lock_guard<std::mutex> lock(mu_);
      if (have_firmware_) {
        SendTo(fw_fd_, fw_addr_, fw_port_, imu, sizeof imu);
        Record(Leg::kToFirmware, imu, sizeof imu);
        ++counters_.imu_sent;
      }
    }
    const auto now = std::chrono::steady_clock::now();
    if (next < now - std::chrono::milliseconds(50)) next = now;  // fell far behind: no burst
    std::this_thread::sleep_until(next);
  }
}

std::uint64_t SitlPlugin::handshakes() const {
  std::lock_guard<std::mutex> lock(mu_);
  return counters_.handshakes;
}

SitlPluginCounters SitlPlugin::counters() const {
  std::lock_guard<std::mutex> lock(mu_);
  return counters_;
}

std::vector<TracedPacket> SitlPlugin::trace() const {
  std::lock_guard<std::mutex> lock(mu_);
  return trace_;
}

std::size_t SitlPlugin::trace_size() const {
  std::lock_guard<std::mutex> lock(mu_);
  return trace_.size();
}

std::vector<MotorSample> SitlPlugin::motors() const {
  std::lock_guard<std::mutex> lock(mu_);
  return motors_;
}

MotorSample SitlPlugin::last_motors() const {
  std::lock_guard<std::mutex> lock(mu_);
  return motors_.empty() ? MotorSample{} : motors_.back();
}

std::int64_t SitlPlugin::last_firmware_ns() const {
  std::lock_guard<std::mutex> lock(mu_);
  return last_firmware_ns_;
}

void SitlPlugin::ClearTrace() {
  std::lock_guard<std::mutex> lock(mu_);
  trace_.clear();
  motors_.clear();
}

ChildProcess::ChildProcess(std::vector<std::string> argv, const std::string& log_path) {
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, log_path.c_str(), O_WRONLY | O_CREAT | O_APPEND,
                                   0644);
  posix_spawn_file_actions_adddup2(&actions, 1, 2);
  posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
  std::vector<char*> args;
  for (std::string& a : argv) args.push_back(a.data());
  args.push_back(nullptr);
  pid_t pid = -1;
  const int rc = ::posix_spawn(&pid, argv.at(0).c_str(), &actions, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) {
    error_ = "posix_spawn " + argv.at(0) + ": " + std::strerror(rc);
    return;
  }
  pid_ = pid;
}

ChildProcess::~ChildProcess() { Stop(); }

std::vector<std::string> FirmwareProcess::Argv(const std::string& binary, std::uint16_t port) {
  constexpr const char* kStdbuf = "/usr/bin/stdbuf";
  std::vector<std::string> argv;
  if (::access(kStdbuf, X_OK) == 0) argv = {kStdbuf, "-oL"};
  argv.insert(argv.end(), {binary, std::to_string(port), "127.0.0.1"});
  return argv;
}

int ChildProcess::Wait(int timeout_ms) {
  if (pid_ <= 0) return -1;
  const auto end = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
  for (;;) {
    int status = 0;
    if (::waitpid(pid_, &status, WNOHANG) == pid_) {
      pid_ = -1;
      return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    }
    if (std::chrono::steady_clock::now() >= end) return -1;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
}

int ChildProcess::Signal(int signal, int timeout_ms) {
  if (pid_ <= 0) return -1;
  ::kill(pid_, signal);
  return Wait(timeout_ms);
}

void ChildProcess::Stop() {
  if (pid_ <= 0) return;
  ::kill(pid_, SIGTERM);
  if (Wait(2000) != -1) return;
  ::kill(pid_, SIGKILL);
  int status = 0;
  ::waitpid(pid_, &status, 0);
  pid_ = -1;
}

}  // namespace sblimp::sitl
