#pragma once
/// @file
/// RadioLink: the CrtpLink of one Crazyflie reached through a Crazyradio
/// that it may share with other Crazyflies (one shared_ptr<Crazyradio>, one
/// RadioLink per Crazyflie).
///
/// Inputs: uplink packets (Send), requests for downlink (Receive).
/// Outputs: downlink packets that rode on ack payloads.
/// State: safelink sequence bits, the downlink queue, the run of unacked
/// transmissions, counters and round-trip times.
/// Parameters: RadioLinkParams (tries, lost threshold, queue length).
///
/// Contract (docs/crtp.md "Crazyradio USB", "Safelink"; cflib radiodriver.py
/// _RadioDriverThread; crazyflie-link-cpp CrazyradioThread.cpp)
/// - Every transmission goes through Crazyradio::Exchange(), which first sets
///   this link's channel, rate and address (only those that differ from what
///   the dongle holds) under the radio's lock.
/// - Safelink: the first exchange sends `FF 05 01` until the ack payload
///   echoes it (up to 10 tries). Then every uplink header carries
///   `up<<3 | down<<2`; `up` toggles on every acked transmission, `down`
///   toggles when an ack payload's bit 2 equals `down<<2`. Ack data whose bit
///   does not match is a duplicate: dropped, and counted in `rejected` when
///   it is a real packet. Acks that came back without the echo mean firmware
///   without safelink: the link goes on without it, as cflib does. No ack at
///   all: the handshake is retried on the next call (the Crazyflie may be off).
/// - Send(): resends an unacked packet (same sequence bits, so the Crazyflie
///   drops a copy it already took) up to max_send_tries transmissions, then
///   kError. Its ack payload is queued for Receive().
/// - Receive(): returns a queued packet; otherwise polls with null packets
///   (`FF` plus the safelink bits) until data arrives or timeout_ms passes
///   (0: one poll). Null packets (the empty safelink ack `F3|bit`, RSSI side
///   channels) are never returned. Delivered packets have their link bits
///   cleared: the sequence bit belongs to the link, not to the packet.
/// - lost(): latches after lost_after_unacked (100) unacked transmissions in
///   a row (a failed USB transfer counts as unacked); the connection layer
///   then opens a new link.
/// - Counters (LinkCounters): packets_sent counts Send() calls (failed ones
///   too; send_failures is the failed subset); attempts counts every
///   transmission: first tries, resends, polls and safelink handshakes;
///   acked the acked ones; polls the null packets sent by Receive().
/// - Latency: the wall time of each exchange (settings switch if any, bulk
///   OUT, status IN), seconds; mean over the link's life, or over a window from differences
///   of latency_sum_s() and exchanges().
/// - Not thread-safe itself (one owner per link); links sharing a radio may
///   live on different threads.

#include <cstddef>
#include <cstdint>
#include <deque>
#include <memory>
#include <string>

#include "sblimp/crtp/packet.h"
#include "sblimp/link/crazyradio.h"
#include "sblimp/link/crtp_link.h"
#include "sblimp/link/uri.h"

namespace sblimp::link {

struct RadioLinkParams {
  bool safelink = true;            ///< cflib uses it; off: plain acks (duplicates possible)
  int safelink_tries = 10;         ///< handshake transmissions per attempt (cflib: 10)
  int max_send_tries = 10;         ///< transmissions of one uplink packet before kError
  int lost_after_unacked = 100;    ///< consecutive unacked transmissions that mean lost
  std::size_t max_queued = 64;     ///< downlink packets held for Receive(); oldest dropped past it
  int idle_poll_sleep_us = 500;    ///< pause after an empty poll while Receive() waits, us
};

class RadioLink final : public CrtpLink {
 public:
  /// No I/O here; the safelink handshake happens on the first exchange.
  /// ok() is false when radio is null or not open, or cannot carry uri
  /// (Crazyradio 2.0 with 250K or a channel above 100).
  RadioLink(std::shared_ptr<Crazyradio> radio, const RadioUri& uri, RadioLinkParams params = {});

  bool ok() const { return error_.empty(); }
  const std::string& error() const { return error_; }
  /// The last transfer failure ("" when none).
  const std::string& last_error() const { return last_error_; }

  LinkOutcome Send(const crtp::Packet& packet) override;
  LinkOutcome Receive(crtp::Packet* packet, int timeout_ms) override;
  bool lost() const override { return lost_; }
  LinkCounters counters() const override { return counters_; }
  std::string uri() const override { return uri_text_; }

  /// The radio this link shares, e.g. for packed extpose broadcasts to all
  /// Crazyflies on its channel (Crazyradio::SendBroadcast).
  const std::shared_ptr<Crazyradio>& radio() const { return radio_; }
  /// True once the Crazyflie echoed the safelink request.
  bool safelink_active() const { return safelink_ == Safelink::kOn; }
  /// Round-trip time of the last exchange, s (0 before the first).
  double last_latency_s() const { return last_latency_s_; }
  /// Mean round-trip time over all exchanges, s (0 before the first).
  double mean_latency_s() const;
  double latency_sum_s() const { return latency_sum_s_; }
  std::uint64_t exchanges() const { return exchanges_; }
  int consecutive_unacked() const { return consecutive_unacked_; }
  std::size_t queued() const { return queue_.size(); }

 private:
  enum class Safelink : std::uint8_t { kPending, kOn, kOff };
  struct TxResult {
    bool transfer_ok = false;
    bool acked = false;
  };

  enum class Readiness : std::uint8_t { kReady, kNoAnswer, kUsbError };
  // Runs the safelink handshake while it is pending.
  Readiness EnsureSafelink();
  // One transmission of header+payload with this link's settings.
  TxResult Transmit(const crtp::Packet& packet, bool poll);
  RadioAck ExchangeTimed(const std::uint8_t* frame, std::size_t n);
  void NoteAck(bool acked);
  void TakeAckPayload(const RadioAck& ack);
  void Deliver(const std::uint8_t* bytes, std::size_t n);

  std::shared_ptr<Crazyradio> radio_;
  RadioTarget target_;
  RadioLinkParams params_;
  std::string uri_text_;
  std::string error_;
  std::string last_error_;

  Safelink safelink_ = Safelink::kPending;
  unsigned up_ = 0;    // safelink uplink sequence bit
  unsigned down_ = 0;  // safelink downlink sequence bit
  std::deque<crtp::Packet> queue_;
  int consecutive_unacked_ = 0;
  bool lost_ = false;
  LinkCounters counters_;
  double last_latency_s_ = 0.0;
  double latency_sum_s_ = 0.0;
  std::uint64_t exchanges_ = 0;
};

}  // namespace sblimp::link
