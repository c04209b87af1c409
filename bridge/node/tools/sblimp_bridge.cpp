// sblimp-bridge: real (or software-in-the-loop) Crazyflies on the swarm's
// DDS topics.
//
//   sblimp-bridge --swarm deploy/swarms/NAME.yaml [--vehicles 3,4]
//                 [--domain D] [--duration S] [--summary FILE]
//
// Every vehicle of the swarm file with a `hardware` uri (or those listed)
// gets a link: radio://DONGLE/CHANNEL/RATE/ADDRESS or udp://HOST:PORT.
// Exit codes: 0 stopped (SIGINT/SIGTERM or --duration), 1 runtime failure,
// 2 bad arguments or a bad swarm file.
#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

#include <atomic>
#include <csignal>
#include <fstream>
#include <iostream>

#include "sblimp/bridge/bridge_node.h"
#include "sblimp/config/strict_yaml.h"

namespace {
std::atomic<bool> g_stop{false};
extern "C" void OnSignal(int) { g_stop.store(true); }
}  // namespace

int main(int argc, char** argv) {
  using namespace sblimp;
  CLI::App app{"sblimp-bridge: Crazyflies over a Crazyradio (or UDP) on the swarm's DDS topics"};
  std::string swarm_path, summary_path;
  std::vector<int> only;
  int domain = dds::DefaultDomain();
  double duration_s = -1;
  bridge::BridgeOptions options;
  app.add_option("--swarm", swarm_path, "swarm file")->required()->check(CLI::ExistingFile);
  app.add_option("--vehicles", only, "only these vehicle ids (default: every hardware vehicle)")
      ->delimiter(',');
  app.add_option("--domain", domain, "DDS domain id (default $SBLIMP_DOMAIN or 0)")
      ->check(CLI::Range(0, 232));
  app.add_option("--duration", duration_s, "stop after S seconds of wall time (default: never)")
      ->check(CLI::Range(0.0, 1e6));
  app.add_option("--summary", summary_path, "also write the summary as JSON to FILE");
  app.add_option("--setpoint-valid-ms", options.setpoint_valid_ms,
                 "re-send an agent's setpoint for this long without a newer one, ms")
      ->check(CLI::Range(10, 450));
  app.add_option("--imu-period-ms", options.connection.imu_period_ms, "IMU log block period, ms")
      ->check(CLI::Range(10, 2550));
  app.add_option("--estimate-period-ms", options.connection.estimate_period_ms,
                 "onboard-estimate log block period, ms")->check(CLI::Range(10, 2550));
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  try {
    const config::SwarmConfig swarm = config::LoadSwarmConfig(swarm_path);
    options.vehicles = bridge::HardwareVehicles(swarm, only);
    options.Validate();
  } catch (const config::ConfigError& e) {
    std::cerr << "sblimp-bridge: " << e.what() << "\n";
    return 2;
  } catch (const std::invalid_argument& e) {
    std::cerr << "sblimp-bridge: " << e.what() << "\n";
    return 2;
  }
  std::signal(SIGINT, OnSignal);
  std::signal(SIGTERM, OnSignal);
  try {
    dds::Participant participant(static_cast<dds_domainid_t>(domain));
    bridge::BridgeNode node(participant, options);
    spdlog::info("sblimp-bridge: {} vehicles, domain {}", options.vehicles.size(), domain);
    const bridge::BridgeRunSummary summary = node.Run(g_stop, duration_s);
    std::cout << summary.Text() << std::flush;
    if (!summary_path.empty()) {
      std::ofstream out(summary_path);
      out << summary.Json();
      if (!out) {
        std::cerr << "sblimp-bridge: cannot write " << summary_path << "\n";
        return 1;
      }
    }
  } catch (const std::exception& e) {
    std::cerr << "sblimp-bridge: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
