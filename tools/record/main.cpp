// sblimp-record: every topic of a domain, all partitions, into SQLite.
//   sblimp-record --out run.sqlite [--force | --append] [--domain N] [--duration S]
//                 [--mode lockstep|realtime]
// Stops on SIGINT/SIGTERM or after --duration, committing what it holds.

#include <CLI/CLI.hpp>

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <exception>
#include <string>

#include "sblimp/record/recorder.h"

namespace {

std::atomic<bool> g_stop{false};
static_assert(std::atomic<bool>::is_always_lock_free, "set from a signal handler");

extern "C" void OnSignal(int) { g_stop.store(true); }

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"sblimp-record: record every sblimp topic (partition \"*\") into an SQLite file"};
  sblimp::record::RecorderOptions options;
  std::string mode = "lockstep";
  double duration_s = 0.0;
  int domain = 0;
  int commit_ms = 100;
  app.add_option("--out", options.out_path, "SQLite file to create")->required();
  app.add_flag("--force", options.overwrite, "replace an existing file");
  app.add_flag("--append", options.append,
               "go on with an existing file (a restart): the time between is kept as an outage");
  app.add_option("--domain", domain, "DDS domain id")->check(CLI::Range(0, 232));
  app.add_option("--duration", duration_s, "stop after S seconds (0: until SIGINT/SIGTERM)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--mode", mode,
                 "readers' reliability: lockstep (all reliable) or realtime (sensors best "
                 "effort)")
      ->check(CLI::IsMember({"lockstep", "realtime"}));
  app.add_option("--commit-ms", commit_ms, "commit at least every N ms")
      ->check(CLI::Range(1, 60000));
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : 2;
  }
  options.domain = static_cast<dds_domainid_t>(domain);
  options.mode = mode == "realtime" ? sblimp::dds::RunMode::kRealtime
                                    : sblimp::dds::RunMode::kLockstep;
  options.commit_period = std::chrono::milliseconds(commit_ms);
  for (int i = 0; i < argc; ++i) options.argv += (i ? " " : "") + std::string(argv[i]);

  struct sigaction action {};
  action.sa_handler = OnSignal;
  sigemptyset(&action.sa_mask);
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);

  try {
    sblimp::record::Recorder recorder(options);
    std::fprintf(stderr, "sblimp-record: recording domain %d (%s) to %s\n", domain, mode.c_str(),
                 options.out_path.c_str());
    recorder.Run(g_stop, std::chrono::duration_cast<std::chrono::nanoseconds>(
                             std::chrono::duration<double>(duration_s)));
    const auto stats = recorder.stats();
    std::fprintf(stderr, "sblimp-record: %llu rows, %llu gaps, %llu commits\n",
                 static_cast<unsigned long long>(stats.rows),
                 static_cast<unsigned long long>(stats.gaps),
                 static_cast<unsigned long long>(stats.commits));
    for (const auto& [table, rows] : stats.rows_per_topic)
      if (rows > 0)
        std::fprintf(stderr, "  %-18s %llu\n", table.c_str(), static_cast<unsigned long long>(rows));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "sblimp-record: %s\n", e.what());
    return 1;
  }
  return 0;
}
