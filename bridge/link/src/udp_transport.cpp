#include "sblimp/link/udp_transport.h"

#include "sblimp/link/udp_address.h"

#include <arpa/inet.h>
#include <netdb.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <utility>

namespace sblimp::link {

namespace {
std::int64_t SteadyNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}
}  // namespace

UdpTransport::UdpTransport(const UdpUri& uri) : uri_(ToString(LinkUri{uri})) {
  sockaddr_in peer{};
  if (!ResolveUdp(uri, false, &peer, &error_)) return;
  peer_addr_ = peer.sin_addr.s_addr;
  peer_port_ = peer.sin_port;
  const int fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd < 0) {
    error_ = std::string("socket: ") + std::strerror(errno);
    return;
  }
  sockaddr_in local{};
  local.sin_family = AF_INET;
  local.sin_addr.s_addr = htonl(INADDR_ANY);
  local.sin_port = 0;  // ephemeral: the peer answers to wherever we send from
  if (::bind(fd, reinterpret_cast<const sockaddr*>(&local), sizeof local) != 0) {
    error_ = std::string("bind: ") + std::strerror(errno);
    ::close(fd);
    return;
  }
  fd_ = fd;
}

UdpTransport::~UdpTransport() {
  if (fd_ >= 0) ::close(fd_);
}

UdpTransport::UdpTransport(UdpTransport&& o) noexcept
    : fd_(std::exchange(o.fd_, -1)),
      uri_(std::move(o.uri_)),
      error_(std::move(o.error_)),
      sent_(o.sent_),
      received_(o.received_),
      rejected_(o.rejected_),
      echo_requests_(o.echo_requests_),
      echo_replies_(o.echo_replies_),
      echo_sent_ns_(o.echo_sent_ns_),
      echo_rtt_s_(o.echo_rtt_s_),
      peer_addr_(o.peer_addr_),
      peer_port_(o.peer_port_) {}

UdpTransport& UdpTransport::operator=(UdpTransport&& o) noexcept {
  if (this != &o) {
    if (fd_ >= 0) ::close(fd_);
    fd_ = std::exchange(o.fd_, -1);
    uri_ = std::move(o.uri_);
    error_ = std::move(o.error_);
    sent_ = o.sent_;
    received_ = o.received_;
    rejected_ = o.rejected_;
    echo_requests_ = o.echo_requests_;
    echo_replies_ = o.echo_replies_;
    echo_sent_ns_ = o.echo_sent_ns_;
    echo_rtt_s_ = o.echo_rtt_s_;
    peer_addr_ = o.peer_addr_;
    peer_port_ = o.peer_port_;
  }
  return *this;
}

UdpTransport::Outcome UdpTransport::Send(const crtp::Packet& packet) {
  if (fd_ < 0) return Outcome::kError;
  std::uint8_t bytes[1 + crtp::kMaxPayload];
  const std::size_t n = packet.ToBytes(bytes, sizeof bytes);
  sockaddr_in peer{};
  peer.sin_family = AF_INET;
  peer.sin_addr.s_addr = peer_addr_;
  peer.sin_port = peer_port_;
  const ssize_t sent =
      ::sendto(fd_, bytes, n, 0, reinterpret_cast<const sockaddr*>(&peer), sizeof peer);
  if (sent != static_cast<ssize_t>(n)) return Outcome::kError;
  ++sent_;
  if (packet.is_null() && packet.empty()) {
    ++echo_requests_;
    if (echo_sent_ns_ < 0) echo_sent_ns_ = SteadyNs();
  }
  return Outcome::kOk;
}

UdpTransport::Outcome UdpTransport::Receive(crtp::Packet* packet, int timeout_ms) {
  if (fd_ < 0) return Outcome::kError;
  using Clock = std::chrono::steady_clock;
  const auto deadline = Clock::now() + std::chrono::milliseconds(timeout_ms);
  for (;;) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now());
    pollfd p{fd_, POLLIN, 0};
    const int ready = ::poll(&p, 1, static_cast<int>(std::max<long long>(0, left.count())));
    if (ready < 0 && errno != EINTR) return Outcome::kError;
    if (ready <= 0) {
      if (Clock::now() >= deadline) return Outcome::kTimeout;
      continue;
    }
    // One byte more than a CRTP packet can hold, to see an oversized datagram.
    std::uint8_t bytes[2 + crtp::kMaxPayload];
    sockaddr_in from{};
    socklen_t from_len = sizeof from;
    const ssize_t n = ::recvfrom(fd_, bytes, sizeof bytes, MSG_TRUNC,
                                 reinterpret_cast<sockaddr*>(&from), &from_len);
    if (n < 0) {
      if (errno == EINTR) continue;
      return Outcome::kError;
    }
    const bool from_peer = from.sin_addr.s_addr == peer_addr_ && from.sin_port == peer_port_;
    const auto parsed = crtp::Packet::FromBytes(bytes, static_cast<std::size_t>(n) > sizeof bytes
                                                           ? sizeof bytes
                                                           : static_cast<std::size_t>(n));
    if (!from_peer || !parsed) {
      ++rejected_;
      continue;
    }
    if (parsed->is_null() && parsed->empty()) {  // the plugin's echo of our `FF`
      ++echo_replies_;
      if (echo_sent_ns_ >= 0) {
        echo_rtt_s_ = static_cast<double>(SteadyNs() - echo_sent_ns_) * 1e-9;
        echo_sent_ns_ = -1;
      }
      continue;
    }
    *packet = parsed.value();
    ++received_;
    return Outcome::kOk;
  }
}

LinkCounters UdpTransport::counters() const {
  LinkCounters c;
  c.packets_sent = c.attempts = sent_;
  c.acked = 0;  // no acks over UDP: nothing is known to have arrived
  c.has_acks = false;
  c.echo_requests = echo_requests_;
  c.echo_replies = echo_replies_;
  c.echo_rtt_s = echo_rtt_s_;
  c.packets_received = received_;
  c.rejected = rejected_;
  return c;
}

}  // namespace sblimp::link
