#include "cpu_share.h"

#include <pthread.h>
#include <time.h>

#include <atomic>
#include <cstdlib>
#include <thread>
#include <vector>

namespace sblimp::testing {
namespace {

double ThreadCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + static_cast<double>(ts.tv_nsec) * 1e-9;
}

// A share from the environment variable `name`, or `fallback` when unset or
// not a number in [0, 1].
double ShareFromEnv(const char* name, double fallback) {
  const char* text = std::getenv(name);
  if (text != nullptr) {
    char* end = nullptr;
    const double v = std::strtod(text, &end);
    if (end != text && v >= 0 && v <= 1) return v;
  }
  return fallback;
}

}  // namespace

double MachineCpuShare(std::chrono::milliseconds probe) {
  const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
  std::vector<double> cpu_s(cores, 0.0);
  std::vector<std::thread> spinners;
  const auto start = std::chrono::steady_clock::now();
  const auto until = start + probe;
  for (unsigned i = 0; i < cores; ++i)
    spinners.emplace_back([&, i] {
      const double begin = ThreadCpuSeconds();
      volatile unsigned long sink = 0;
      while (std::chrono::steady_clock::now() < until) sink = sink + 1;
      cpu_s[i] = ThreadCpuSeconds() - begin;
    });
  for (std::thread& t : spinners) t.join();
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  double total = 0;
  for (double s : cpu_s) total += s;
  return wall_s > 0 ? total / (static_cast<double>(cores) * wall_s) : 0.0;
}

double RealtimeMinCpuShare() { return ShareFromEnv("SBLIMP_REALTIME_MIN_CPU", 0.2); }

double FirmwareMinCpuShare() { return ShareFromEnv("SBLIMP_FIRMWARE_MIN_CPU", 0.6); }

}  // namespace sblimp::testing
