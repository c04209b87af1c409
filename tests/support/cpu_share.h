#pragma once
/// @file
/// Whether a test that runs on the wall clock (real time, firmware in the
/// loop) gets the CPU it needs: such a test measures it first and, on a
/// machine too busy for real time, skips saying so, instead of failing on
/// a missed deadline or passing on a margin it did not really have.

#include <chrono>

namespace sblimp::testing {

/// The share of the machine this process gets right now, 0..1: one
/// spinning thread per core for `probe` of wall time, their CPU time over
/// (cores x probe). About 1 on an idle machine, about 0.5 when every core
/// also runs one other busy process.
double MachineCpuShare(std::chrono::milliseconds probe = std::chrono::milliseconds(300));

/// The share a real-time test needs: 0.2 by default (the real-time
/// scenario and SIL runs passed on this 2-core machine with a share of
/// 0.26, every core also running a busy loop). Overridable with
/// SBLIMP_REALTIME_MIN_CPU (0..1).
double RealtimeMinCpuShare();

}  // namespace sblimp::testing

/// In a gtest: skips the test, with the measured figure, when the machine
/// is too busy for real time.
#define SBLIMP_SKIP_WHEN_TOO_BUSY_FOR_REALTIME()                                          \
  do {                                                                                    \
    const double sblimp_share = ::sblimp::testing::MachineCpuShare();                     \
    const double sblimp_needed = ::sblimp::testing::RealtimeMinCpuShare();                \
    if (sblimp_share < sblimp_needed)                                                     \
      GTEST_SKIP() << "machine too busy for a real-time test: got " << sblimp_share * 100 \
                   << "% of its CPU, needs " << sblimp_needed * 100 << "%";               \
  } while (false)
