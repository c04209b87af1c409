// sblimp-cpu-share: prints the share of the machine's CPU this process
// gets right now (cpu_share.h), for shell tests that run on the wall clock.
//   sblimp-cpu-share [PROBE_MS]      prints e.g. "0.97"; exit 0
//   sblimp-cpu-share --check         exit 0 when enough for real time, 77
//                                    (ctest's skip) with the figure when not
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "cpu_share.h"

int main(int argc, char** argv) {
  using sblimp::testing::MachineCpuShare;
  if (argc > 1 && std::strcmp(argv[1], "--check") == 0) {
    const double share = MachineCpuShare();
    const double needed = sblimp::testing::RealtimeMinCpuShare();
    if (share >= needed) return 0;
    std::printf("SKIP: machine too busy for a real-time test: got %.0f%% of its CPU, needs %.0f%%\n",
                share * 100, needed * 100);
    return 77;
  }
  const int probe_ms = argc > 1 ? std::atoi(argv[1]) : 300;
  std::printf("%.3f\n", MachineCpuShare(std::chrono::milliseconds(probe_ms > 0 ? probe_ms : 300)));
  return 0;
}
