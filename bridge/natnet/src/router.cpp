#include "sblimp/natnet/router.h"

#include <algorithm>
#include <cmath>
#include <optional>
#include <stdexcept>
#include <string>

#include "sblimp/natnet/decoder.h"

namespace sblimp::natnet {
namespace {

constexpr std::int64_t kNsPerS = 1'000'000'000;
constexpr std::int64_t kMaxPeriodNs = kNsPerS;

}  // namespace

const char* ToString(LatencySource source) {
  switch (source) {
    case LatencySource::kSystem:
      return "system";
    case LatencySource::kSoftware:
      return "software";
    case LatencySource::kDefault:
      return "default";
  }
  return "?";
}

void RouterOptions::Validate() const {
  if (max_latency_ns <= 0 || max_latency_ns > 10 * kNsPerS)
    throw std::invalid_argument("max_latency_ns: must be in (0, 10 s]");
  if (default_latency_ns < 0 || default_latency_ns > max_latency_ns)
    throw std::invalid_argument("default_latency_ns: must be in [0, max_latency_ns]");
  if (default_period_ns <= 0 || default_period_ns > kMaxPeriodNs)
    throw std::invalid_argument("default_period_ns: must be in (0, 1 s]");
}

MocapRouter::MocapRouter(const std::vector<RouteEntry>& routes, const RouterOptions& options)
    : options_(options) {
  options_.Validate();
  if (routes.empty()) throw std::invalid_argument("no vehicle to route mocap to");
  for (std::size_t i = 0; i < routes.size(); ++i) {
    for (std::size_t j = 0; j < i; ++j) {
      if (routes[j].rigid_body_id == routes[i].rigid_body_id)
        throw std::invalid_argument(
            "rigid body " + std::to_string(routes[i].rigid_body_id) + " is mapped to vehicles " +
            std::to_string(routes[j].vehicle_id) + " and " + std::to_string(routes[i].vehicle_id));
      if (routes[j].vehicle_id == routes[i].vehicle_id)
        throw std::invalid_argument("vehicle " + std::to_string(routes[i].vehicle_id) +
                                    " is mapped twice");
    }
    lookup_.push_back(Lookup{routes[i].rigid_body_id, i});
    VehicleSlot slot;
    slot.vehicle_id = routes[i].vehicle_id;
    slot.rigid_body_id = routes[i].rigid_body_id;
    out_.slots.push_back(slot);
    VehicleCounters c;
    c.vehicle_id = routes[i].vehicle_id;
    c.rigid_body_id = routes[i].rigid_body_id;
    vehicles_.push_back(c);
  }
  seen_.assign(routes.size(), false);
  std::sort(lookup_.begin(), lookup_.end(),
            [](const Lookup& a, const Lookup& b) { return a.rigid_body_id < b.rigid_body_id; });
}

std::int64_t MocapRouter::MeasureLatency(const Frame& frame, LatencySource* source) {
  *source = LatencySource::kDefault;
  const std::optional<Latency> measured = ComputeLatency(frame, options_.clock_frequency_hz);
  if (!measured) return options_.default_latency_ns;
  const double s = measured->has_system ? measured->system_s : measured->software_s;
  const double ns = s * 1e9;
  // Ticks can wrap or come from a rebooted host: do not trust nonsense.
  if (!std::isfinite(ns) || ns < 0 || ns > static_cast<double>(options_.max_latency_ns)) {
    ++counters_.latency_implausible;
    return options_.default_latency_ns;
  }
  *source = measured->has_system ? LatencySource::kSystem : LatencySource::kSoftware;
  return static_cast<std::int64_t>(std::llround(ns));
}

const RoutedFrame& MocapRouter::Route(const Frame& frame, std::int64_t receipt_ns) {
  out_.index = counters_.frames++;
  out_.frame_number = static_cast<std::uint32_t>(frame.frame_number);
  if (out_.index > 0 && receipt_ns <= out_.stamp_ns) {
    ++counters_.clock_steps_back;
    receipt_ns = out_.stamp_ns + 1;
  }
  out_.stamp_ns = receipt_ns;
  out_.latency_ns = MeasureLatency(frame, &out_.latency_source);
  switch (out_.latency_source) {
    case LatencySource::kSystem:
      ++counters_.latency_system;
      break;
    case LatencySource::kSoftware:
      ++counters_.latency_software;
      break;
    case LatencySource::kDefault:
      ++counters_.latency_default;
      break;
  }
  out_.capture_ns = out_.stamp_ns - out_.latency_ns;

  out_.period_ns = options_.default_period_ns;
  if (has_previous_) {
    const double dt_ns = (frame.timestamp_s - previous_timestamp_s_) * 1e9;
    if (std::isfinite(dt_ns) && dt_ns >= 1.0 && dt_ns <= static_cast<double>(kMaxPeriodNs))
      out_.period_ns = static_cast<std::int64_t>(std::llround(dt_ns));
  }
  has_previous_ = std::isfinite(frame.timestamp_s);
  previous_timestamp_s_ = frame.timestamp_s;

  for (VehicleSlot& slot : out_.slots) slot.present = false;
  std::fill(seen_.begin(), seen_.end(), false);
  const std::size_t n = std::min(frame.rigid_body_count, frame.rigid_bodies.size());
  for (std::size_t b = 0; b < n; ++b) {
    const RigidBody& body = frame.rigid_bodies[b];
    const auto it =
        std::lower_bound(lookup_.begin(), lookup_.end(), body.id,
                         [](const Lookup& l, std::int32_t id) { return l.rigid_body_id < id; });
    if (it == lookup_.end() || it->rigid_body_id != body.id) {
      ++counters_.unknown_bodies;
      continue;
    }
    VehicleSlot& slot = out_.slots[it->slot];
    VehicleCounters& vc = vehicles_[it->slot];
    seen_[it->slot] = true;
    // MarkBodyIssues marks every body of a duplicated id, so a vehicle never
    // gets one of two conflicting poses.
    if (body.issue != BodyIssue::kNone) {
      switch (body.issue) {
        case BodyIssue::kNonFinite:
          ++counters_.rejected_non_finite;
          break;
        case BodyIssue::kNotUnitQuaternion:
          ++counters_.rejected_not_unit;
          break;
        default:
          ++counters_.rejected_duplicate;
          break;
      }
      ++vc.rejected;
      continue;
    }
    const WorldPose pose = ToWorld(options_.up, body);
    // The decoder checked the f32 values; the conversion keeps them finite,
    // but this is the last stop before a controller, so check again.
    if (!pose.p_W_m.allFinite() || !pose.q_WB.coeffs().allFinite() ||
        !std::isfinite(body.mean_error_m)) {
      ++counters_.rejected_non_finite;
      ++vc.rejected;
      continue;
    }
    slot.present = true;
    slot.p_W_m = pose.p_W_m;
    slot.q_WB = pose.q_WB;
    slot.tracking_valid = body.tracking_valid;
    slot.marker_error_m = static_cast<double>(body.mean_error_m);
    ++vc.poses;
    if (!body.tracking_valid) ++vc.untracked;
  }
  // Absent and rejected are told apart: a rejected body was seen.
  for (std::size_t i = 0; i < out_.slots.size(); ++i)
    if (!seen_[i]) ++vehicles_[i].missing;
  return out_;
}

std::int64_t LatencyStats::Quantile(double q) const {
  if (samples_.empty()) return 0;
  std::vector<std::int64_t> sorted = samples_;
  const double clamped = std::min(1.0, std::max(0.0, q));
  // Nearest rank: the smallest sample with at least q of them at or below it.
  std::size_t rank =
      static_cast<std::size_t>(std::ceil(clamped * static_cast<double>(sorted.size())));
  rank = std::max<std::size_t>(rank, 1) - 1;
  std::nth_element(sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>(rank),
                   sorted.end());
  return sorted[rank];
}

}  // namespace sblimp::natnet
