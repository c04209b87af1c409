#include "sblimp/virtual_cf/server.h"

#include "sblimp/link/udp_address.h"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netdb.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <utility>

namespace sblimp::virtual_cf {

VirtualCrazyflieServer::VirtualCrazyflieServer(const link::UdpUri& bind,
                                               const VirtualCrazyflieParams& params,
                                               bool answer_null_packets)
    : params_(params),
      vehicle_(params),
      answer_null_packets_(answer_null_packets),
      host_(bind.host) {
  const std::string port = std::to_string(bind.port);
  sockaddr_in local{};
  if (!link::ResolveUdp(bind, true, &local, &error_)) return;
  const int fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd < 0) {
    error_ = std::string("socket: ") + std::strerror(errno);
    return;
  }
  if (::bind(fd, reinterpret_cast<const sockaddr*>(&local), sizeof local) != 0) {
    error_ = "bind udp://" + bind.host + ":" + port + ": " + std::strerror(errno);
    ::close(fd);
    return;
  }
  socklen_t len = sizeof local;
  if (::getsockname(fd, reinterpret_cast<sockaddr*>(&local), &len) != 0) {
    error_ = std::string("getsockname: ") + std::strerror(errno);
    ::close(fd);
    return;
  }
  if (::pipe2(wake_, O_CLOEXEC | O_NONBLOCK) != 0) {
    error_ = std::string("pipe2: ") + std::strerror(errno);
    wake_[0] = wake_[1] = -1;
    ::close(fd);
    return;
  }
  fd_ = fd;
  port_ = ntohs(local.sin_port);
  thread_ = std::thread([this] { ReceiveLoop(); });
}

VirtualCrazyflieServer::~VirtualCrazyflieServer() {
  stop_.store(true);
  if (wake_[1] >= 0) {
    const char b = 1;
    (void)!::write(wake_[1], &b, 1);
  }
  if (thread_.joinable()) thread_.join();
  if (fd_ >= 0) ::close(fd_);
  for (int& w : wake_)
    if (w >= 0) ::close(w);
}

std::string VirtualCrazyflieServer::uri() const {
  return "udp://" + host_ + ":" + std::to_string(port_);
}

void VirtualCrazyflieServer::SendAll(const Replies& replies) {
  for (const auto& p : replies) {
    if (fd_ < 0 || !has_peer_) {
      ++counters_.send_failures;
      continue;
    }
    std::uint8_t bytes[1 + crtp::kMaxPayload];
    const std::size_t n = p.ToBytes(bytes, sizeof bytes);
    sockaddr_in peer{};
    peer.sin_family = AF_INET;
    peer.sin_addr.s_addr = peer_addr_;
    peer.sin_port = peer_port_;
    const ssize_t sent =
        ::sendto(fd_, bytes, n, MSG_DONTWAIT, reinterpret_cast<const sockaddr*>(&peer), sizeof peer);
    if (sent == static_cast<ssize_t>(n)) {
      ++counters_.datagrams_sent;
    } else {
      ++counters_.send_failures;
    }
  }
}

void VirtualCrazyflieServer::ReceiveLoop() {
  while (!stop_.load()) {
    pollfd fds[2] = {{fd_, POLLIN, 0}, {wake_[0], POLLIN, 0}};
    const int ready = ::poll(fds, 2, -1);
    if (ready < 0) {
      if (errno == EINTR) continue;
      return;
    }
    if (fds[1].revents != 0 || stop_.load()) return;
    if ((fds[0].revents & POLLIN) == 0) continue;
    // One byte more than a CRTP packet holds, to see an oversized datagram.
    std::uint8_t bytes[2 + crtp::kMaxPayload];
    sockaddr_in from{};
    socklen_t from_len = sizeof from;
    const ssize_t n = ::recvfrom(fd_, bytes, sizeof bytes, MSG_TRUNC | MSG_DONTWAIT,
                                 reinterpret_cast<sockaddr*>(&from), &from_len);
    if (n < 0) continue;  // EINTR, EAGAIN, or an ICMP error from a previous send
    const auto size = static_cast<std::size_t>(n);
    const auto packet = crtp::Packet::FromBytes(bytes, size > sizeof bytes ? sizeof bytes : size);
    std::lock_guard<std::mutex> lock(mu_);
    if (!packet) {
      ++counters_.bad_datagrams;
      continue;
    }
    ++counters_.datagrams_received;
    has_peer_ = true;
    peer_addr_ = from.sin_addr.s_addr;
    peer_port_ = from.sin_port;
    Replies replies;
    vehicle_.HandlePacket(packet.value(), now_ns_, &replies);
    if (replies.empty() && answer_null_packets_ && packet->is_null()) {
      // The radio's empty ack: header F3, link bits 0 (the codec encodes
      // nulls as cflib sends them, FF).
      (void)replies.push_back(crtp::Packet(0xF3));
    }
    SendAll(replies);
  }
}

void VirtualCrazyflieServer::OnImu(const Eigen::Vector3d& gyro_B_radps,
                                   const Eigen::Vector3d& accel_B_mps2, std::int64_t t_ns) {
  std::lock_guard<std::mutex> lock(mu_);
  if (t_ns > now_ns_) now_ns_ = t_ns;
  vehicle_.OnImu(gyro_B_radps, accel_B_mps2, t_ns);
}

Actuation VirtualCrazyflieServer::Step(std::int64_t now_ns) {
  std::lock_guard<std::mutex> lock(mu_);
  if (now_ns > now_ns_) now_ns_ = now_ns;
  const Actuation a = vehicle_.Step(now_ns);
  Replies due;
  vehicle_.CollectDue(now_ns, &due);
  SendAll(due);
  return a;
}

void VirtualCrazyflieServer::Reboot() {
  VirtualCrazyflie fresh(params_);  // built outside the lock: it allocates
  std::lock_guard<std::mutex> lock(mu_);
  vehicle_ = std::move(fresh);
}

VirtualCrazyflieCounters VirtualCrazyflieServer::counters() const {
  std::lock_guard<std::mutex> lock(mu_);
  return vehicle_.counters();
}

ServerCounters VirtualCrazyflieServer::server_counters() const {
  std::lock_guard<std::mutex> lock(mu_);
  return counters_;
}

void VirtualCrazyflieServer::With(const std::function<void(const VirtualCrazyflie&)>& fn) const {
  std::lock_guard<std::mutex> lock(mu_);
  fn(vehicle_);
}

}  // namespace sblimp::virtual_cf
