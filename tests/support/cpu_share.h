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

/// The share a test against the real Crazyflie firmware (SITL) needs: 0.6
/// by default. The firmware's POSIX port runs its stabilizer on a 1 kHz
/// IMU and answers CRTP from FreeRTOS threads switched by signals; with a
/// share of 0.5 (every core also running one busy loop) its CRTP answers
/// fell 200 ms behind, so that a connect lost the link mid-TOC again and
/// again for 60 s while its motor loop ran on. Overridable with
/// SBLIMP_FIRMWARE_MIN_CPU (0..1).
double FirmwareMinCpuShare();

}  // namespace sblimp::testing

/// In a gtest: skips the test, with the measured figure, when the machine
/// gives this process less than `needed` (a share, 0..1) of its CPU.
#define SBLIMP_SKIP_WHEN_CPU_SHARE_BELOW(needed, what)                                   \
  do {                                                                                    \
    const double sblimp_share = ::sblimp::testing::MachineCpuShare();                     \
    const double sblimp_needed = (needed);                                                \
    if (sblimp_share < sblimp_needed)                                                     \
      GTEST_SKIP() << "machine too busy for " << (what) << ": got " << sblimp_share * 100 \
                   << "% of its CPU, needs " << sblimp_needed * 100 << "%";               \
  } while (false)

/// In a gtest: skips the test when the machine is too busy for real time.
#define SBLIMP_SKIP_WHEN_TOO_BUSY_FOR_REALTIME() \
  SBLIMP_SKIP_WHEN_CPU_SHARE_BELOW(::sblimp::testing::RealtimeMinCpuShare(), "a real-time test")
