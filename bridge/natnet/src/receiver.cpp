#include "sblimp/natnet/receiver.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/uio.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <ctime>
#include <stdexcept>

namespace sblimp::natnet {
namespace {

bool ParseIpv4(const std::string& text, in_addr* out) {
  return inet_pton(AF_INET, text.c_str(), out) == 1;
}

[[noreturn]] void Fail(const std::string& what) {
  throw std::runtime_error(what + ": " + std::strerror(errno));
}

std::string Format(const sockaddr_in& a) {
  char text[INET_ADDRSTRLEN] = {};
  inet_ntop(AF_INET, &a.sin_addr, text, sizeof text);
  return std::string(text) + ":" + std::to_string(ntohs(a.sin_port));
}

int OpenUdp(const in_addr& addr, std::uint16_t port, bool reuse, int rcvbuf, const char* what) {
  const int fd = socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd < 0) Fail(std::string(what) + ": socket");
  const int one = 1;
  // Several NatNet clients on one host (Motive's own tools, a recorder)
  // share the multicast port.
  if (reuse && setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one) != 0) {
    close(fd);
    Fail(std::string(what) + ": SO_REUSEADDR");
  }
  // Best effort: the kernel caps it at net.core.rmem_max.
  (void)setsockopt(fd, SOL_SOCKET, SO_RCVBUF, &rcvbuf, sizeof rcvbuf);
  // The kernel's receive time (CLOCK_REALTIME), so a datagram that waited
  // in the queue is stamped when it arrived, not when it was read.
  (void)setsockopt(fd, SOL_SOCKET, SO_TIMESTAMPNS, &one, sizeof one);
  sockaddr_in local{};
  local.sin_family = AF_INET;
  local.sin_addr = addr;
  local.sin_port = htons(port);
  if (bind(fd, reinterpret_cast<const sockaddr*>(&local), sizeof local) != 0) {
    const int saved = errno;
    close(fd);
    errno = saved;
    Fail(std::string(what) + ": bind " + Format(local));
  }
  return fd;
}

}  // namespace

std::string FormatAddress(std::uint32_t ipv4, std::uint16_t port) {
  sockaddr_in a{};
  a.sin_addr.s_addr = htonl(ipv4);
  a.sin_port = htons(port);
  return Format(a);
}

void ReceiverOptions::Validate() const {
  in_addr a{};
  if (!ParseIpv4(local_ip, &a))
    throw std::invalid_argument("local ip \"" + local_ip + "\" is not a dotted IPv4 address");
  if (!multicast_group.empty()) {
    if (!ParseIpv4(multicast_group, &a) || !IN_MULTICAST(ntohl(a.s_addr)))
      throw std::invalid_argument("multicast group \"" + multicast_group +
                                  "\" is not an IPv4 multicast address (224.0.0.0/4)");
  }
  if (!server_ip.empty() && !ParseIpv4(server_ip, &a))
    throw std::invalid_argument("server ip \"" + server_ip + "\" is not a dotted IPv4 address");
  if (!server_ip.empty() && command_port == 0)
    throw std::invalid_argument("command port must be in [1, 65535]");
  if (receive_buffer_bytes < (64 << 10) || receive_buffer_bytes > (64 << 20))
    throw std::invalid_argument("receive buffer must be in [64 KiB, 64 MiB]");
}

UdpReceiver::UdpReceiver(const ReceiverOptions& options) {
  options.Validate();
  in_addr local{};
  ParseIpv4(options.local_ip, &local);
  multicast_ = !options.multicast_group.empty();
  in_addr any{};
  any.s_addr = htonl(INADDR_ANY);
  // Multicast datagrams are delivered to sockets bound to the wildcard (or
  // the group), not to an interface's own address.
  data_fd_ = OpenUdp(multicast_ ? any : local, options.data_port, true,
                     options.receive_buffer_bytes, "data socket");
  sockaddr_in bound{};
  socklen_t len = sizeof bound;
  if (getsockname(data_fd_, reinterpret_cast<sockaddr*>(&bound), &len) != 0) {
    close(data_fd_);
    Fail("data socket: getsockname");
  }
  data_port_ = ntohs(bound.sin_port);
  if (multicast_) {
    ip_mreq join{};
    ParseIpv4(options.multicast_group, &join.imr_multiaddr);
    join.imr_interface = local;
    if (setsockopt(data_fd_, IPPROTO_IP, IP_ADD_MEMBERSHIP, &join, sizeof join) != 0) {
      const int saved = errno;
      close(data_fd_);
      errno = saved;
      Fail("data socket: join " + options.multicast_group + " on " + options.local_ip);
    }
  }
  if (!options.server_ip.empty()) {
    try {
      command_fd_ = OpenUdp(local, 0, false, options.receive_buffer_bytes, "command socket");
    } catch (...) {
      close(data_fd_);
      throw;
    }
    in_addr server{};
    ParseIpv4(options.server_ip, &server);
    server_addr_ = server.s_addr;
    command_port_ = options.command_port;
  }
}

UdpReceiver::~UdpReceiver() {
  if (data_fd_ >= 0) close(data_fd_);
  if (command_fd_ >= 0) close(command_fd_);
}

int UdpReceiver::Receive(int timeout_ms, std::uint8_t* buffer, std::size_t capacity,
                         DatagramInfo* info) {
  pollfd fds[2] = {{data_fd_, POLLIN, 0}, {command_fd_, POLLIN, 0}};
  const nfds_t n = command_fd_ >= 0 ? 2 : 1;
  const int ready = poll(fds, n, timeout_ms < 0 ? 0 : timeout_ms);
  if (ready < 0) return errno == EINTR ? 0 : -1;
  if (ready == 0) return 0;
  // The data socket first: frames matter more than command replies.
  for (nfds_t i = 0; i < n; ++i) {
    if ((fds[i].revents & (POLLIN | POLLERR)) == 0) continue;
    sockaddr_in from{};
    iovec iov{buffer, capacity};
    alignas(cmsghdr) char control[CMSG_SPACE(sizeof(timespec))];
    msghdr msg{};
    msg.msg_name = &from;
    msg.msg_namelen = sizeof from;
    msg.msg_iov = &iov;
    msg.msg_iovlen = 1;
    msg.msg_control = control;
    msg.msg_controllen = sizeof control;
    const ssize_t got = recvmsg(fds[i].fd, &msg, MSG_TRUNC | MSG_DONTWAIT);
    if (got < 0) {
      if (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR) continue;
      // ICMP port unreachable from a server that is not up yet surfaces as
      // ECONNREFUSED on the command socket: not fatal.
      if (errno == ECONNREFUSED) continue;
      return -1;
    }
    info->truncated = static_cast<std::size_t>(got) > capacity;
    info->size = info->truncated ? capacity : static_cast<std::size_t>(got);
    info->socket = i == 0 ? SocketKind::kData : SocketKind::kCommand;
    info->from_ipv4 = ntohl(from.sin_addr.s_addr);
    info->from_port = ntohs(from.sin_port);
    info->receipt_realtime_ns = 0;
    for (cmsghdr* c = CMSG_FIRSTHDR(&msg); c != nullptr; c = CMSG_NXTHDR(&msg, c)) {
      if (c->cmsg_level != SOL_SOCKET || c->cmsg_type != SCM_TIMESTAMPNS) continue;
      timespec ts{};
      std::memcpy(&ts, CMSG_DATA(c), sizeof ts);
      info->receipt_realtime_ns = static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
    }
    return 1;
  }
  return 0;
}

bool UdpReceiver::SendCommand(std::uint16_t id, const std::uint8_t* payload, std::uint16_t count) {
  if (command_fd_ < 0) return false;
  std::uint8_t packet[kHeaderBytes + 64] = {};
  if (count > 64) return false;
  packet[0] = static_cast<std::uint8_t>(id);
  packet[1] = static_cast<std::uint8_t>(id >> 8);
  packet[2] = static_cast<std::uint8_t>(count);
  packet[3] = static_cast<std::uint8_t>(count >> 8);
  if (count > 0) std::memcpy(packet + kHeaderBytes, payload, count);
  sockaddr_in to{};
  to.sin_family = AF_INET;
  to.sin_addr.s_addr = server_addr_;
  to.sin_port = htons(command_port_);
  const ssize_t sent = sendto(command_fd_, packet, kHeaderBytes + count, 0,
                              reinterpret_cast<const sockaddr*>(&to), sizeof to);
  return sent == static_cast<ssize_t>(kHeaderBytes + count);
}

bool UdpReceiver::SendConnect() {
  static constexpr std::uint8_t kPing[] = {'P', 'i', 'n', 'g', 0};
  return SendCommand(static_cast<std::uint16_t>(MessageId::kConnect), kPing, sizeof kPing);
}

bool UdpReceiver::SendKeepAlive() {
  return SendCommand(static_cast<std::uint16_t>(MessageId::kKeepAlive), nullptr, 0);
}

}  // namespace sblimp::natnet
