#pragma once
/// @file
/// UdpTransport: CRTP over UDP, the datagram format simulated Crazyflies
/// use (CrazySim; cflib's udp driver): one datagram is one raw CRTP packet,
/// header byte first, at most 31 bytes. No safelink, no acks: the datagram
/// either arrives or not.
///
/// Send() writes one packet; Receive() waits up to a timeout for one. A
/// datagram that is not a CRTP packet (empty, longer than 31 bytes) is
/// dropped and counted, never returned. Move-only; closes its socket.
///
/// Link quality: with no acks, counters() says so (has_acks false, acked 0)
/// instead of counting every datagram sent as delivered. What it can
/// measure: CrazySim's plugin answers an empty null packet `FF` with `FF`,
/// so each one sent is an echo request, each empty null packet from the
/// peer an echo reply (counted, timed against the oldest request still
/// unanswered, and not returned: it says the plugin is there, not the
/// firmware).

#include <cstdint>
#include <string>

#include "sblimp/crtp/packet.h"
#include "sblimp/link/crtp_link.h"
#include "sblimp/link/uri.h"

namespace sblimp::link {

class UdpTransport final : public CrtpLink {
 public:
  using Outcome = LinkOutcome;

  /// Opens a socket bound to an ephemeral loopback-or-any port and sends to
  /// uri's host:port. On failure ok() is false and error() says why.
  explicit UdpTransport(const UdpUri& uri);
  ~UdpTransport() override;
  UdpTransport(UdpTransport&& other) noexcept;
  UdpTransport& operator=(UdpTransport&& other) noexcept;
  UdpTransport(const UdpTransport&) = delete;
  UdpTransport& operator=(const UdpTransport&) = delete;

  bool ok() const { return fd_ >= 0; }
  const std::string& error() const { return error_; }

  Outcome Send(const crtp::Packet& packet) override;
  /// Waits up to timeout_ms (0: poll) for one well-formed packet from the peer.
  Outcome Receive(crtp::Packet* packet, int timeout_ms) override;
  /// UDP cannot see a peer go away; the connection layer watches for silence.
  bool lost() const override { return false; }
  LinkCounters counters() const override;
  std::string uri() const override { return uri_; }

  std::uint64_t sent() const { return sent_; }
  std::uint64_t received() const { return received_; }
  /// Datagrams dropped: not CRTP-shaped, or from another address than the peer.
  std::uint64_t rejected() const { return rejected_; }

 private:
  int fd_ = -1;
  std::string uri_;
  std::string error_;
  std::uint64_t sent_ = 0, received_ = 0, rejected_ = 0;
  std::uint64_t echo_requests_ = 0, echo_replies_ = 0;
  std::int64_t echo_sent_ns_ = -1;  // steady clock of the oldest unanswered echo request
  double echo_rtt_s_ = -1;
  std::uint32_t peer_addr_ = 0;  // network order
  std::uint16_t peer_port_ = 0;  // network order
};

}  // namespace sblimp::link
