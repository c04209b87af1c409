#pragma once
/// @file
/// CrtpLink: one Crazyflie's packet link, whatever carries it (a Crazyradio
/// over USB, or UDP datagrams to a simulated Crazyflie). The connection
/// layer (protocol probe, TOCs, log blocks, keepalive, reconnect) is written
/// against this interface only.
///
/// Contract
/// - Send() hands one uplink packet to the medium. A radio link blocks until
///   the packet is acked or its retries are spent (kError then, counted);
///   any ack payload it brings back is queued for Receive(). UDP never
///   blocks and never knows whether a datagram arrived; an empty null packet
///   it sends is echoed by CrazySim's plugin, which it counts (and times).
/// - Receive() returns one downlink packet, waiting up to timeout_ms
///   (0: poll). A radio link polls the Crazyflie with null packets while it
///   waits (downlink data only rides on acks). Null packets and safelink
///   side-channel replies are never returned.
/// - lost(): the medium itself says the peer is gone (a radio: 100 unacked
///   packets in a row). UDP cannot tell; the connection layer detects
///   silence on its own.
/// - Not thread-safe: one owner drives a link.

#include <cstdint>
#include <memory>
#include <string>

#include "sblimp/crtp/packet.h"
#include "sblimp/link/uri.h"

namespace sblimp::link {

enum class LinkOutcome : std::uint8_t { kOk, kTimeout, kError };

/// Cumulative counters; link quality is computed from differences of two
/// snapshots (ack rate = d(acked) / d(attempts)).
struct LinkCounters {
  std::uint64_t packets_sent = 0;      ///< uplink packets Send() accepted
  std::uint64_t attempts = 0;          ///< transmissions, first tries and resends (UDP: = sent)
  std::uint64_t acked = 0;             ///< transmissions acked (UDP: 0, see has_acks)
  /// The medium acks every transmission (a radio). UDP has no acks: acked
  /// stays 0 and link quality comes from null-packet echoes instead.
  bool has_acks = true;
  /// UDP: empty null packets sent (`FF`), each of which CrazySim's plugin
  /// echoes back; and the echoes received (never returned by Receive).
  std::uint64_t echo_requests = 0;
  std::uint64_t echo_replies = 0;
  /// UDP: round trip of the last echoed null packet, s; -1 = none yet.
  double echo_rtt_s = -1;
  std::uint64_t send_failures = 0;     ///< Send() gave up (retries spent, I/O error)
  std::uint64_t packets_received = 0;  ///< downlink packets returned by Receive()
  std::uint64_t rejected = 0;          ///< downlink dropped: malformed, duplicate, wrong peer
  std::uint64_t polls = 0;             ///< null packets sent to fetch downlink data (radio)
};

class CrtpLink {
 public:
  virtual ~CrtpLink() = default;
  virtual LinkOutcome Send(const crtp::Packet& packet) = 0;
  virtual LinkOutcome Receive(crtp::Packet* packet, int timeout_ms) = 0;
  virtual bool lost() const = 0;
  virtual LinkCounters counters() const = 0;
  /// The URI this link was opened with, for logs and status.
  virtual std::string uri() const = 0;
};

struct OpenedLink {
  std::unique_ptr<CrtpLink> link;  ///< null on failure
  std::string error;               ///< why, when link is null
};

/// Opens the link a URI names: udp:// gives a UdpTransport; radio:// opens
/// (or shares) the Crazyradio with that dongle index. A missing dongle is an
/// error naming USB 1915:7777.
OpenedLink OpenLink(const LinkUri& uri);

class Crazyradio;
struct SharedRadio {
  std::shared_ptr<Crazyradio> radio;  ///< null on failure
  std::string error;
};
/// The process's Crazyradio for a dongle index, the one every radio:// link
/// on it shares (opened if none is): for broadcasts to all its Crazyflies.
SharedRadio SharedCrazyradio(int dongle);

}  // namespace sblimp::link
