#include "sblimp/core/input_clock.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace sblimp::core {
namespace {

constexpr std::int64_t kMaxPastWindow_ns = 10'000'000'000;
constexpr double kMaxRate = 1000.0;

// a + b, saturated: stamps come from the wire and may be anything.
std::int64_t SatAdd(std::int64_t a, std::int64_t b) noexcept {
  std::int64_t r = 0;
  if (__builtin_add_overflow(a, b, &r))
    return b > 0 ? std::numeric_limits<std::int64_t>::max() : std::numeric_limits<std::int64_t>::min();
  return r;
}

// x * factor as ns, saturated.
std::int64_t Scale(std::int64_t x, double factor) noexcept {
  const double y = static_cast<double>(x) * factor;
  if (!(y < 9.0e18)) return std::numeric_limits<std::int64_t>::max();
  if (!(y > -9.0e18)) return std::numeric_limits<std::int64_t>::min();
  return static_cast<std::int64_t>(y);
}

}  // namespace

const char* ToString(TimeCheck check) noexcept {
  switch (check) {
    case TimeCheck::kOk: return "ok";
    case TimeCheck::kDuplicate: return "the same tick again";
    case TimeCheck::kOutOfOrder: return "older than the last tick";
    case TimeCheck::kOutOfWindow: return "stamped outside the clock's window";
    case TimeCheck::kNoClock: return "before the first tick";
  }
  return "unknown";
}

Status InputClockParams::Validate() const {
  if (past_window_realtime_ns < 0 || past_window_realtime_ns > kMaxPastWindow_ns)
    return Status::Reject("input_clock.past_window_realtime_ns", "outside [0, 10 s]");
  if (!(rate_slack >= 1.0 && rate_slack <= 10.0))
    return Status::Reject("input_clock.rate_slack", "outside [1, 10]");
  return Status::Ok();
}

InputClock::InputClock(const InputClockParams& params) : params_(params) {
  if (const Status s = params.Validate(); !s)
    throw std::invalid_argument(std::string(s.field()) + ": " + s.reason());
}

void InputClock::SetRate(double world_per_wall) noexcept {
  if (std::isfinite(world_per_wall) && world_per_wall > 0.0 && world_per_wall <= kMaxRate)
    rate_ = world_per_wall;
}

std::int64_t InputClock::Now(std::int64_t mono_ns) const noexcept {
  if (!started_) return 0;
  if (params_.lockstep) return last_t_ns_;
  return SatAdd(last_t_ns_, Scale(std::max<std::int64_t>(0, mono_ns - last_mono_ns_), rate_));
}

TimeCheck InputClock::AcceptTick(std::uint64_t index, std::int64_t t_ns, std::int64_t dt_ns,
                                 std::int64_t mono_ns) noexcept {
  if (started_) {
    if (index == last_index_) return TimeCheck::kDuplicate;
    if (index < last_index_ || t_ns <= last_t_ns_) return TimeCheck::kOutOfOrder;
    if (params_.lockstep) {
      // Where tick `index` must be, from the last one's time and period.
      const std::uint64_t steps = index - last_index_;
      const double expected = static_cast<double>(last_t_ns_) +
                              static_cast<double>(steps) * static_cast<double>(last_dt_ns_);
      if (std::abs(static_cast<double>(t_ns) - expected) > static_cast<double>(window_ns_))
        return TimeCheck::kOutOfWindow;
    } else {
      const std::int64_t elapsed = std::max<std::int64_t>(0, mono_ns - last_mono_ns_);
      const std::int64_t latest =
          SatAdd(SatAdd(last_t_ns_, Scale(elapsed, rate_ * params_.rate_slack)), window_ns_);
      if (t_ns > latest) return TimeCheck::kOutOfWindow;
    }
  }
  started_ = true;
  last_index_ = index;
  last_t_ns_ = t_ns;
  last_dt_ns_ = dt_ns;
  last_mono_ns_ = mono_ns;
  window_ns_ = std::clamp(dt_ns, kMinWindow_ns, kMaxWindow_ns);
  return TimeCheck::kOk;
}

TimeCheck InputClock::CheckSample(std::int64_t stamp_ns, std::int64_t mono_ns) const noexcept {
  if (!started_) return TimeCheck::kNoClock;
  const std::int64_t now = Now(mono_ns);
  const std::int64_t past =
      params_.lockstep ? window_ns_ : SatAdd(window_ns_, params_.past_window_realtime_ns);
  if (stamp_ns > SatAdd(now, window_ns_) || stamp_ns < SatAdd(now, -past))
    return TimeCheck::kOutOfWindow;
  return TimeCheck::kOk;
}

}  // namespace sblimp::core
