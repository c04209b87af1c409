#include "link_quality.h"

#include <algorithm>

namespace sblimp::connection::detail {

namespace {
constexpr std::int64_t kNsPerMs = 1000000;
constexpr std::int64_t kWindow_ns = 1000 * kNsPerMs;
}  // namespace

void LinkQualityMeter::Reset(bool link_has_acks) {
  has_acks_ = link_has_acks;
  snap_have_ = false;
  quality_.ack_rate = -1;
  quality_.ack_source = AckSource::kNone;
  quality_.echo_rtt_s = -1;
  quality_.tx_packets_per_s = quality_.rx_packets_per_s = 0;
  quality_.retries_last_s = 0;
}

bool LinkQualityMeter::EchoProbeDue(std::int64_t now_ns) const {
  return !has_acks_ && now_ns - last_null_ns_ >= kEchoProbePeriod_ms * kNsPerMs;
}

void LinkQualityMeter::Update(const link::LinkCounters& c, std::int64_t now_ns) {
  quality_.counters = c;
  quality_.retries = c.attempts >= c.packets_sent ? c.attempts - c.packets_sent : 0;
  quality_.send_failures = c.send_failures;
  if (!snap_have_) {
    snap_have_ = true;
    snap_ns_ = now_ns;
    snap_ = c;
    return;
  }
  if (now_ns - snap_ns_ < kWindow_ns) return;
  const std::uint64_t d_att = c.attempts - snap_.attempts;
  const std::uint64_t d_ack = c.acked - snap_.acked;
  const std::uint64_t d_sent = c.packets_sent - snap_.packets_sent;
  const double window_s = static_cast<double>(now_ns - snap_ns_) * 1e-9;
  quality_.tx_packets_per_s = static_cast<double>(d_sent) / window_s;
  quality_.rx_packets_per_s =
      static_cast<double>(c.packets_received - snap_.packets_received) / window_s;
  if (c.has_acks) {
    quality_.ack_source = AckSource::kRadioAcks;
    quality_.ack_rate =
        d_att == 0 ? -1.0 : static_cast<double>(d_ack) / static_cast<double>(d_att);
  } else {
    // No acks (UDP): the share of null packets echoed, once the peer has
    // shown it echoes at all (CrazySim's plugin does; a bare firmware or a
    // double may not, and then nothing is known: -1, not a made-up 1).
    const std::uint64_t d_req = c.echo_requests - snap_.echo_requests;
    const std::uint64_t d_rep = c.echo_replies - snap_.echo_replies;
    const bool echoes = c.echo_replies > 0 && d_req > 0;
    quality_.ack_source = echoes ? AckSource::kNullEchoes : AckSource::kNone;
    quality_.ack_rate =
        echoes ? std::min(1.0, static_cast<double>(d_rep) / static_cast<double>(d_req)) : -1.0;
  }
  quality_.echo_rtt_s = c.echo_rtt_s;
  quality_.retries_last_s = d_att >= d_sent ? d_att - d_sent : 0;
  snap_ns_ = now_ns;
  snap_ = c;
}

}  // namespace sblimp::connection::detail
