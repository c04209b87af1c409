#pragma once
/// @file
/// InputClock: an agent's clock, taken from its world's ticks only, and the
/// time gate every tick and sample passes before it reaches the flight
/// computer. One tick or sample stamped far in the future would otherwise
/// move the estimator's clock ahead of every real sample that follows, and
/// take the blimp down for good.
///
/// The clock is world time (sim time, or the wall clock of a hardware run):
/// - lockstep: the last accepted tick's t_ns, exactly;
/// - real time: the last accepted tick's t_ns advanced by the caller's
///   monotonic clock times the world's rate (SimStatus.real_time_factor;
///   1 for hardware).
///
/// Ticks (AcceptTick), from the one writer the caller trusts as its world:
/// - an index or time not after the last accepted tick's is refused
///   (kDuplicate for the same index, kOutOfOrder for an older one);
/// - lockstep: t_ns must be the last tick's t_ns + (index - last index) * dt
///   within one control period (the last tick's dt_ns);
/// - real time: t_ns may not be ahead of the clock by more than one control
///   period (the clock is advanced with rate * rate_slack, as the rate is a
///   measured figure). A late tick is accepted: a world that falls behind
///   the wall clock (a busy machine) keeps its blimps flying.
/// The first tick is accepted as it comes; Reset() forgets the world (a new
/// world took over).
///
/// Samples (CheckSample): stamped within [now - past window, now + one control
/// period] of the clock. Lockstep's past window is one control period (a
/// tick's samples are due at its time); real time adds the transport's
/// latency (past_window_realtime_ns). Before the first tick there is no
/// clock, and every sample is refused (kNoClock).
/// A refused tick or sample changes nothing: the next good one flies.
///
/// The control period is the tick's own dt_ns, clamped to
/// [kMinWindow_ns, kMaxWindow_ns] so that no tick widens the gate past 1 s.
/// Pure: time is passed in, nothing allocates.

#include <cstdint>

#include "sblimp/core/status.h"

namespace sblimp::core {

enum class TimeCheck : std::uint8_t {
  kOk,
  kDuplicate,    ///< the same tick index again
  kOutOfOrder,   ///< older than the last accepted tick
  kOutOfWindow,  ///< stamped outside the clock's window
  kNoClock,      ///< a sample before the first tick
};

const char* ToString(TimeCheck check) noexcept;

struct InputClockParams {
  bool lockstep = true;
  /// [ns] real time only: how much older than the clock a sample may be
  /// (transport latency on top of one control period); [0, 10 s].
  std::int64_t past_window_realtime_ns = 250'000'000;
  /// Real time only: the clock runs this much faster than the world's rate
  /// when a tick is checked, so a measured rate a little low refuses
  /// nothing; [1, 10].
  double rate_slack = 1.25;
  Status Validate() const;
};

/// The gate's narrowest and widest control period [ns].
inline constexpr std::int64_t kMinWindow_ns = 1'000'000;
inline constexpr std::int64_t kMaxWindow_ns = 1'000'000'000;

class InputClock {
 public:
  /// Throws std::invalid_argument naming the bad field.
  explicit InputClock(const InputClockParams& params);

  /// Tick `index` at world time t_ns, applied for dt_ns, received at the
  /// caller's monotonic mono_ns. kOk moves the clock to t_ns.
  TimeCheck AcceptTick(std::uint64_t index, std::int64_t t_ns, std::int64_t dt_ns,
                       std::int64_t mono_ns) noexcept;
  /// A sample stamped stamp_ns (world time), received at mono_ns.
  TimeCheck CheckSample(std::int64_t stamp_ns, std::int64_t mono_ns) const noexcept;

  /// Real time: world seconds per monotonic second (SimStatus's
  /// real_time_factor); ignored unless finite and in (0, 1000].
  void SetRate(double world_per_wall) noexcept;
  /// Forgets the world's ticks: the next tick is accepted as it comes.
  void Reset() noexcept { started_ = false; }

  bool started() const noexcept { return started_; }
  /// [ns] world time now (lockstep: the last tick's time); 0 before a tick.
  std::int64_t Now(std::int64_t mono_ns) const noexcept;
  /// [ns] the control period the gate uses (the last tick's dt_ns, clamped).
  std::int64_t window_ns() const noexcept { return window_ns_; }

 private:
  InputClockParams params_;
  bool started_ = false;
  std::uint64_t last_index_ = 0;
  std::int64_t last_t_ns_ = 0;
  std::int64_t last_dt_ns_ = 0;
  std::int64_t last_mono_ns_ = 0;
  std::int64_t window_ns_ = kMinWindow_ns;
  double rate_ = 1.0;
};

}  // namespace sblimp::core
