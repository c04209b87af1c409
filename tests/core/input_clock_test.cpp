// InputClock: the agent's clock comes from its world's ticks, and no tick or
// sample stamped outside the window moves it.
#include "sblimp/core/input_clock.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <limits>
#include <stdexcept>

namespace sblimp::core {
namespace {

constexpr std::int64_t kPeriod_ns = 10'000'000;  // 100 Hz, the worlds' control rate
constexpr std::int64_t kFarFuture_ns = 590'000'000'000'000'000;  // the 5.9e17

InputClockParams Lockstep() { return InputClockParams{}; }
InputClockParams Realtime() {
  InputClockParams p;
  p.lockstep = false;
  return p;
}

TEST(InputClock, LockstepFollowsTheTicks) {
  InputClock clock(Lockstep());
  EXPECT_FALSE(clock.started());
  for (std::uint64_t k = 0; k < 5; ++k)
    EXPECT_EQ(clock.AcceptTick(k, static_cast<std::int64_t>(k) * kPeriod_ns, kPeriod_ns, 0),
              TimeCheck::kOk);
  EXPECT_EQ(clock.Now(123456789), 4 * kPeriod_ns);  // the monotonic clock plays no part
  EXPECT_EQ(clock.window_ns(), kPeriod_ns);
}

TEST(InputClock, AFarFutureTickIsRefusedAndTheNextGoodTickFlies) {
  InputClock clock(Lockstep());
  ASSERT_EQ(clock.AcceptTick(0, 0, kPeriod_ns, 0), TimeCheck::kOk);
  ASSERT_EQ(clock.AcceptTick(1, kPeriod_ns, kPeriod_ns, 0), TimeCheck::kOk);
  // The tick: the next index, stamped 5.9e17 ns.
  EXPECT_EQ(clock.AcceptTick(2, kFarFuture_ns, kPeriod_ns, 0), TimeCheck::kOutOfWindow);
  // A far index with a consistent time is the world's own; a far index
  // with the next tick's time is not.
  EXPECT_EQ(clock.AcceptTick(1'000'000'000, 2 * kPeriod_ns, kPeriod_ns, 0),
            TimeCheck::kOutOfWindow);
  EXPECT_EQ(clock.Now(0), kPeriod_ns);
  EXPECT_EQ(clock.AcceptTick(2, 2 * kPeriod_ns, kPeriod_ns, 0), TimeCheck::kOk);
  EXPECT_EQ(clock.Now(0), 2 * kPeriod_ns);
}

TEST(InputClock, DuplicatesAndReversalsAreRefused) {
  InputClock clock(Lockstep());
  ASSERT_EQ(clock.AcceptTick(5, 5 * kPeriod_ns, kPeriod_ns, 0), TimeCheck::kOk);
  EXPECT_EQ(clock.AcceptTick(5, 5 * kPeriod_ns, kPeriod_ns, 0), TimeCheck::kDuplicate);
  EXPECT_EQ(clock.AcceptTick(4, 4 * kPeriod_ns, kPeriod_ns, 0), TimeCheck::kOutOfOrder);
  EXPECT_EQ(clock.AcceptTick(6, 5 * kPeriod_ns, kPeriod_ns, 0), TimeCheck::kOutOfOrder);
  EXPECT_EQ(clock.AcceptTick(6, 6 * kPeriod_ns, kPeriod_ns, 0), TimeCheck::kOk);
}

TEST(InputClock, SkippedTicksAreFineWhenTheirTimeIsConsistent) {
  InputClock clock(Lockstep());
  ASSERT_EQ(clock.AcceptTick(0, 0, kPeriod_ns, 0), TimeCheck::kOk);
  EXPECT_EQ(clock.AcceptTick(7, 7 * kPeriod_ns, kPeriod_ns, 0), TimeCheck::kOk);
  EXPECT_EQ(clock.AcceptTick(9, 9 * kPeriod_ns + kPeriod_ns / 2, kPeriod_ns, 0), TimeCheck::kOk);
}

TEST(InputClock, LockstepSamplesMustBeWithinOnePeriodOfTheTick) {
  InputClock clock(Lockstep());
  EXPECT_EQ(clock.CheckSample(0, 0), TimeCheck::kNoClock);
  ASSERT_EQ(clock.AcceptTick(100, 100 * kPeriod_ns, kPeriod_ns, 0), TimeCheck::kOk);
  const std::int64_t t = 100 * kPeriod_ns;
  EXPECT_EQ(clock.CheckSample(t, 0), TimeCheck::kOk);
  EXPECT_EQ(clock.CheckSample(t - kPeriod_ns, 0), TimeCheck::kOk);
  EXPECT_EQ(clock.CheckSample(t + kPeriod_ns, 0), TimeCheck::kOk);
  EXPECT_EQ(clock.CheckSample(t + kPeriod_ns + 1, 0), TimeCheck::kOutOfWindow);
  EXPECT_EQ(clock.CheckSample(t - kPeriod_ns - 1, 0), TimeCheck::kOutOfWindow);
  EXPECT_EQ(clock.CheckSample(kFarFuture_ns, 0), TimeCheck::kOutOfWindow);
  EXPECT_EQ(clock.CheckSample(std::numeric_limits<std::int64_t>::max(), 0),
            TimeCheck::kOutOfWindow);
  EXPECT_EQ(clock.CheckSample(std::numeric_limits<std::int64_t>::min(), 0),
            TimeCheck::kOutOfWindow);
}

TEST(InputClock, NoTickWidensTheGatePastOneSecond) {
  InputClock clock(Lockstep());
  ASSERT_EQ(clock.AcceptTick(0, 0, std::numeric_limits<std::int64_t>::max(), 0), TimeCheck::kOk);
  EXPECT_EQ(clock.window_ns(), kMaxWindow_ns);
  EXPECT_EQ(clock.CheckSample(kFarFuture_ns, 0), TimeCheck::kOutOfWindow);
  InputClock narrow(Lockstep());
  ASSERT_EQ(narrow.AcceptTick(0, 0, -5, 0), TimeCheck::kOk);
  EXPECT_EQ(narrow.window_ns(), kMinWindow_ns);
}

TEST(InputClock, RealtimeEstimatesWorldTimeFromTheMonotonicClock) {
  InputClock clock(Realtime());
  const std::int64_t t0 = 1'700'000'000'000'000'000;  // wall clock, ns since the epoch
  const std::int64_t m0 = 5'000'000'000;
  ASSERT_EQ(clock.AcceptTick(1, t0, kPeriod_ns, m0), TimeCheck::kOk);
  EXPECT_EQ(clock.Now(m0 + 30'000'000), t0 + 30'000'000);
  clock.SetRate(2.0);  // a world running at twice the wall clock
  EXPECT_EQ(clock.Now(m0 + 30'000'000), t0 + 60'000'000);
  clock.SetRate(std::numeric_limits<double>::quiet_NaN());  // ignored
  clock.SetRate(-1.0);
  EXPECT_EQ(clock.Now(m0 + 30'000'000), t0 + 60'000'000);
}

TEST(InputClock, RealtimeRefusesTicksAheadOfTheClockButTakesLateOnes) {
  InputClock clock(Realtime());
  const std::int64_t t0 = 1'000'000'000'000;
  ASSERT_EQ(clock.AcceptTick(1, t0, kPeriod_ns, 0), TimeCheck::kOk);
  // 10 ms of wall time later: up to 10 ms * 1.25 + one period ahead is fine.
  EXPECT_EQ(clock.AcceptTick(2, t0 + kFarFuture_ns, kPeriod_ns, 10'000'000),
            TimeCheck::kOutOfWindow);
  EXPECT_EQ(clock.AcceptTick(2, t0 + 23'000'000, kPeriod_ns, 10'000'000), TimeCheck::kOutOfWindow);
  EXPECT_EQ(clock.AcceptTick(2, t0 + 22'000'000, kPeriod_ns, 10'000'000), TimeCheck::kOk);
  // A world stalled for 2 s (a busy machine) resumes where it was: accepted.
  EXPECT_EQ(clock.AcceptTick(3, t0 + 32'000'000, kPeriod_ns, 2'010'000'000), TimeCheck::kOk);
}

TEST(InputClock, RealtimeSamplesMayBeLateByTheTransportsLatency) {
  InputClock clock(Realtime());
  const std::int64_t t0 = 1'000'000'000'000;
  ASSERT_EQ(clock.AcceptTick(1, t0, kPeriod_ns, 0), TimeCheck::kOk);
  const std::int64_t now = t0 + 5'000'000;  // 5 ms after the tick
  EXPECT_EQ(clock.CheckSample(now - 200'000'000, 5'000'000), TimeCheck::kOk);
  EXPECT_EQ(clock.CheckSample(now - 261'000'000, 5'000'000), TimeCheck::kOutOfWindow);
  EXPECT_EQ(clock.CheckSample(now + kPeriod_ns, 5'000'000), TimeCheck::kOk);
  EXPECT_EQ(clock.CheckSample(now + kPeriod_ns + 1, 5'000'000), TimeCheck::kOutOfWindow);
}

TEST(InputClock, ResetTakesANewWorld) {
  InputClock clock(Lockstep());
  ASSERT_EQ(clock.AcceptTick(500, 500 * kPeriod_ns, kPeriod_ns, 0), TimeCheck::kOk);
  EXPECT_EQ(clock.AcceptTick(0, 0, kPeriod_ns, 0), TimeCheck::kOutOfOrder);
  clock.Reset();
  EXPECT_EQ(clock.AcceptTick(0, 0, kPeriod_ns, 0), TimeCheck::kOk);
}

TEST(InputClock, ParamsAreValidated) {
  InputClockParams p;
  p.rate_slack = 0.5;
  EXPECT_FALSE(p.Validate());
  EXPECT_THROW(InputClock{p}, std::invalid_argument);
  p = InputClockParams{};
  p.past_window_realtime_ns = -1;
  EXPECT_STREQ(p.Validate().field(), "input_clock.past_window_realtime_ns");
  EXPECT_TRUE(InputClockParams{}.Validate());
}

}  // namespace
}  // namespace sblimp::core
