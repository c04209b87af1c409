#pragma once
/// @file
/// UdpReceiver: the sockets of a NatNet client (docs/natnet.md sect. 1 and 3).
/// IPv4 only, POSIX sockets, no threads; decoding is decoder.h's job.
///
///   - Data socket: bound to the data port (1511). In multicast mode
///     (multicast_group set, default 239.255.42.99) it binds INADDR_ANY and
///     joins the group on the interface local_ip; in unicast mode it binds
///     local_ip and joins nothing (Motive's "Unicast" transmission, or a
///     test sending to 127.0.0.1).
///   - Command socket (only with server_ip): an ephemeral port on local_ip
///     that sends NAT_CONNECT and NAT_KEEPALIVE to server_ip:command_port
///     (1510) and receives NAT_SERVERINFO. Frames arriving on it are
///     delivered too: the references decode frames on both sockets.
/// Receive() waits on both with poll(); EINTR returns 0 so a signal handler
/// that sets a flag stops the caller's loop promptly. Each datagram carries
/// the kernel's receive time (SO_TIMESTAMPNS, CLOCK_REALTIME).

#include <cstddef>
#include <cstdint>
#include <string>

#include "sblimp/natnet/decoder.h"

namespace sblimp::natnet {

struct ReceiverOptions {
  /// Interface address [dotted IPv4]: multicast join interface, bind address
  /// in unicast mode and for the command socket. "0.0.0.0": any.
  std::string local_ip = "0.0.0.0";
  /// Multicast group [dotted IPv4, 224.0.0.0/4]; "" selects unicast.
  std::string multicast_group = kMulticastGroup;
  /// Data port [1..65535]; 0 binds an ephemeral port (tests: see data_port()).
  std::uint16_t data_port = kDataPort;
  /// Motive host [dotted IPv4]; "" sends no commands (no command socket).
  std::string server_ip;
  /// Motive's command port [1..65535].
  std::uint16_t command_port = kCommandPort;
  /// SO_RCVBUF request [bytes], [64 KiB, 64 MiB]: a burst of 1.5 KiB frames
  /// at 360 Hz must not overflow while the writer is busy.
  int receive_buffer_bytes = 4 << 20;

  /// Throws std::invalid_argument naming the field.
  void Validate() const;
};

/// Which socket a datagram came in on.
enum class SocketKind : std::uint8_t { kData, kCommand };

/// What Receive() got. Plain values, so receiving allocates nothing.
struct DatagramInfo {
  std::size_t size = 0;  ///< bytes written to the buffer
  SocketKind socket = SocketKind::kData;
  std::uint32_t from_ipv4 = 0;  ///< sender address, host byte order
  std::uint16_t from_port = 0;  ///< sender port
  bool truncated = false;       ///< larger than the buffer (MSG_TRUNC): the rest is lost
  /// When the kernel received it, CLOCK_REALTIME ns (SO_TIMESTAMPNS); 0 if
  /// the kernel gave none (then take the clock on return).
  std::int64_t receipt_realtime_ns = 0;
};

/// "a.b.c.d:port" (for logs).
std::string FormatAddress(std::uint32_t ipv4, std::uint16_t port);

class UdpReceiver {
 public:
  /// Opens and binds the sockets. Throws std::invalid_argument for bad
  /// options and std::runtime_error (with strerror) when a socket call fails.
  explicit UdpReceiver(const ReceiverOptions& options);
  ~UdpReceiver();
  UdpReceiver(const UdpReceiver&) = delete;
  UdpReceiver& operator=(const UdpReceiver&) = delete;

  /// Waits up to timeout_ms [ms] (>= 0) for one datagram on either socket.
  /// Returns 1 with *buffer and *info filled, 0 on timeout or a signal, -1
  /// on a socket error (errno kept).
  int Receive(int timeout_ms, std::uint8_t* buffer, std::size_t capacity, DatagramInfo* info);

  /// NAT_CONNECT, the legacy "Ping" form every Motive answers with
  /// NAT_SERVERINFO (docs/natnet.md sect. 3). False without server_ip or when
  /// sendto fails.
  bool SendConnect();
  /// NAT_KEEPALIVE (header only, 4 bytes), for unicast sessions.
  bool SendKeepAlive();

  bool multicast() const { return multicast_; }
  bool has_command_socket() const { return command_fd_ >= 0; }
  /// The data port actually bound (the ephemeral one when asked for 0).
  std::uint16_t data_port() const { return data_port_; }

 private:
  bool SendCommand(std::uint16_t id, const std::uint8_t* payload, std::uint16_t count);

  int data_fd_ = -1;
  int command_fd_ = -1;
  bool multicast_ = false;
  std::uint16_t data_port_ = 0;
  std::uint32_t server_addr_ = 0;  ///< network order
  std::uint16_t command_port_ = 0;
};

}  // namespace sblimp::natnet
