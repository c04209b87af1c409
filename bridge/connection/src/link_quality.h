#pragma once
/// @file
/// LinkQualityMeter: the LinkQuality of Status, from the link's counters
/// sampled once per Poll, and the schedule of the null packets whose echo
/// measures a link without acks (UDP).
///
/// Input: link::LinkCounters snapshots with now_ns; the round trips the
/// Connection measures (request/reply, ping). Output: LinkQuality, and
/// whether an echo probe is due. State: the snapshot that opened the
/// current 1 s window; the time of the last null packet.

#include <cstdint>

#include "sblimp/connection/connection.h"
#include "sblimp/link/crtp_link.h"

namespace sblimp::connection::detail {

class LinkQualityMeter {
 public:
  /// Echo probe period on a link without acks, ms: two per 1 s quality window.
  static constexpr std::int64_t kEchoProbePeriod_ms = 500;

  /// A new link: the window restarts; the measures that belong to the old
  /// link are forgotten (the last rtt, retries and counters stay until the
  /// new link's first snapshot).
  void Reset(bool link_has_acks);
  /// One snapshot per Poll; a full 1 s window updates the rates.
  void Update(const link::LinkCounters& counters, std::int64_t now_ns);
  /// The link is going: keep its last counters.
  void Freeze(const link::LinkCounters& counters) { quality_.counters = counters; }
  void set_rtt_s(double rtt_s) { quality_.rtt_s = rtt_s; }

  bool link_has_acks() const { return has_acks_; }
  /// A link without acks wants a null packet every kEchoProbePeriod_ms.
  bool EchoProbeDue(std::int64_t now_ns) const;
  /// A null packet (keepalive or probe) went out.
  void NullSent(std::int64_t now_ns) { last_null_ns_ = now_ns; }

  const LinkQuality& quality() const { return quality_; }

 private:
  LinkQuality quality_;
  bool has_acks_ = true;  // the current link's medium acks (radio), per its counters
  bool snap_have_ = false;
  std::int64_t snap_ns_ = 0;
  link::LinkCounters snap_;
  std::int64_t last_null_ns_ = 0;
};

}  // namespace sblimp::connection::detail
