#include "sblimp/link/radio_link.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <thread>
#include <utility>

namespace sblimp::link {
namespace {

using Clock = std::chrono::steady_clock;

constexpr std::array<std::uint8_t, 3> kSafelinkEnable{0xFF, 0x05, 0x01};
constexpr std::uint8_t kNullHeader = 0xFF;

}  // namespace

RadioLink::RadioLink(std::shared_ptr<Crazyradio> radio, const RadioUri& uri,
                     RadioLinkParams params)
    : radio_(std::move(radio)),
      target_(TargetOf(uri)),
      params_(params),
      uri_text_(ToString(LinkUri{uri})) {
  if (!radio_) {
    error_ = uri_text_ + ": no Crazyradio";
  } else if (!radio_->ok()) {
    error_ = uri_text_ + ": " + radio_->error();
  } else if (std::string why = radio_->CheckUri(uri); !why.empty()) {
    error_ = uri_text_ + ": " + why;
  }
  if (!params_.safelink) safelink_ = Safelink::kOff;
  params_.safelink_tries = std::max(1, params_.safelink_tries);
  params_.max_send_tries = std::max(1, params_.max_send_tries);
  params_.lost_after_unacked = std::max(1, params_.lost_after_unacked);
  params_.max_queued = std::max<std::size_t>(1, params_.max_queued);
}

double RadioLink::mean_latency_s() const {
  return exchanges_ == 0 ? 0.0 : latency_sum_s_ / static_cast<double>(exchanges_);
}

RadioAck RadioLink::ExchangeTimed(const std::uint8_t* frame, std::size_t n) {
  const auto t0 = Clock::now();
  RadioAck ack = radio_->Exchange(target_, frame, n);
  last_latency_s_ = std::chrono::duration<double>(Clock::now() - t0).count();
  latency_sum_s_ += last_latency_s_;
  ++exchanges_;
  ++counters_.attempts;
  if (!ack.transfer_ok) {
    last_error_ = radio_->last_error();
    NoteAck(false);  // an unplugged dongle is a peer gone too
  }
  return ack;
}

void RadioLink::NoteAck(bool acked) {
  if (acked) {
    ++counters_.acked;
    consecutive_unacked_ = 0;
    return;
  }
  if (++consecutive_unacked_ >= params_.lost_after_unacked) lost_ = true;
}

RadioLink::Readiness RadioLink::EnsureSafelink() {
  if (safelink_ != Safelink::kPending) return Readiness::kReady;
  bool acked_without_echo = false;
  for (int i = 0; i < params_.safelink_tries; ++i) {
    const RadioAck ack = ExchangeTimed(kSafelinkEnable.data(), kSafelinkEnable.size());
    if (!ack.transfer_ok) return Readiness::kUsbError;
    NoteAck(ack.acked);
    if (!ack.acked) continue;
    if (ack.payload_size == kSafelinkEnable.size() &&
        std::equal(kSafelinkEnable.begin(), kSafelinkEnable.end(), ack.payload.begin())) {
      // The nrf firmware resets its counters on the request (esb.c): it takes
      // an uplink whose bit 3 is 0 next and answers a bit-2 of 0 with new data.
      // (cflib starts down at 1: its first ack is the echo resent, a null
      // packet it ignores; 0 gets new data one exchange sooner.)
      safelink_ = Safelink::kOn;
      up_ = 0;
      down_ = 0;
      return Readiness::kReady;
    }
    // Firmware that does not know safelink answers the null packet normally:
    // keep whatever data it carried.
    acked_without_echo = true;
    TakeAckPayload(ack);
  }
  if (acked_without_echo) {
    safelink_ = Safelink::kOff;
    return Readiness::kReady;
  }
  return Readiness::kNoAnswer;  // the Crazyflie may be off: try again on the next call
}

RadioLink::TxResult RadioLink::Transmit(const crtp::Packet& packet, bool poll) {
  std::array<std::uint8_t, 1 + crtp::kMaxPayload> frame{};
  const std::size_t n = packet.ToBytes(frame.data(), frame.size());
  if (safelink_ == Safelink::kOn) {
    frame[0] = static_cast<std::uint8_t>((frame[0] & crtp::kHeaderMask) | (up_ << 3) | (down_ << 2));
  }
  if (poll) ++counters_.polls;
  const RadioAck ack = ExchangeTimed(frame.data(), n);
  TxResult result;
  result.transfer_ok = ack.transfer_ok;
  if (!ack.transfer_ok) return result;
  NoteAck(ack.acked);
  result.acked = ack.acked;
  if (!ack.acked) return result;
  if (safelink_ == Safelink::kOn) up_ ^= 1u;
  TakeAckPayload(ack);
  return result;
}

void RadioLink::TakeAckPayload(const RadioAck& ack) {
  if (ack.payload_size == 0) return;
  if (safelink_ == Safelink::kOn) {
    if ((ack.payload[0] & 0x04u) != (down_ << 2)) {
      // A copy of data already taken: drop it (crazyflie-link-cpp does the same).
      if ((ack.payload[0] & crtp::kHeaderMask) != crtp::kHeaderMask) ++counters_.rejected;
      return;
    }
    down_ ^= 1u;
  }
  Deliver(ack.payload.data(), ack.payload_size);
}

void RadioLink::Deliver(const std::uint8_t* bytes, std::size_t n) {
  // Null packets carry the empty safelink ack and radio side channels only.
  if ((bytes[0] & crtp::kHeaderMask) == crtp::kHeaderMask) return;
  auto packet = crtp::Packet::FromBytes(bytes, n);
  if (!packet.ok()) {
    ++counters_.rejected;
    return;
  }
  crtp::Packet p = packet.value();
  if (safelink_ == Safelink::kOn) p.set_link_bits(0);
  if (queue_.size() >= params_.max_queued) {
    queue_.pop_front();  // nobody is reading: keep the newest
    ++counters_.rejected;
  }
  queue_.push_back(p);
}

LinkOutcome RadioLink::Send(const crtp::Packet& packet) {
  ++counters_.packets_sent;
  if (!ok() || EnsureSafelink() != Readiness::kReady) {
    ++counters_.send_failures;
    return LinkOutcome::kError;
  }
  for (int i = 0; i < params_.max_send_tries; ++i) {
    const TxResult r = Transmit(packet, false);
    if (!r.transfer_ok) break;
    if (r.acked) return LinkOutcome::kOk;
  }
  ++counters_.send_failures;
  return LinkOutcome::kError;
}

LinkOutcome RadioLink::Receive(crtp::Packet* packet, int timeout_ms) {
  const auto pop = [&] {
    if (packet != nullptr) *packet = queue_.front();
    queue_.pop_front();
    ++counters_.packets_received;
    return LinkOutcome::kOk;
  };
  if (!queue_.empty()) return pop();
  if (!ok()) return LinkOutcome::kError;
  const auto deadline = Clock::now() + std::chrono::milliseconds(std::max(0, timeout_ms));
  const crtp::Packet null_packet(kNullHeader);
  while (true) {
    const Readiness ready = EnsureSafelink();
    if (ready == Readiness::kUsbError) return LinkOutcome::kError;
    if (ready == Readiness::kReady) {
      if (!queue_.empty()) return pop();  // the handshake itself brought data
      const TxResult r = Transmit(null_packet, true);
      if (!r.transfer_ok) return LinkOutcome::kError;
      if (!queue_.empty()) return pop();
    }
    const auto now = Clock::now();
    if (now >= deadline) return LinkOutcome::kTimeout;
    // Empty poll: leave the shared radio to the other links for a moment.
    if (params_.idle_poll_sleep_us > 0) {
      const auto pause = std::min<Clock::duration>(
          std::chrono::microseconds(params_.idle_poll_sleep_us), deadline - now);
      std::this_thread::sleep_for(pause);
    }
  }
}

}  // namespace sblimp::link
