// sblimp-bridge: real (or software-in-the-loop) Crazyflies on the swarm's
// DDS topics.
//
//   sblimp-bridge --swarm deploy/swarms/NAME.yaml [--vehicles 3,4]
//                 [--domain D] [--duration S] [--summary FILE]
//                 [--radio-model pa|2.0] [--radio-capacity PKT_S]
//                 [--setpoint-hz HZ] [--mocap-hz HZ]
//
// Every vehicle of the swarm file with a `hardware` uri (or those listed)
// gets a link: radio://DONGLE/CHANNEL/RATE/ADDRESS or udp://HOST:PORT.
// Before any radio is opened, each dongle's packets per second (setpoints,
// poses, polls for the log blocks) are checked against its capacity; a
// config that does not fit is refused with the arithmetic.
// Exit codes: 0 stopped (SIGINT/SIGTERM or --duration), 1 runtime failure,
// 2 bad arguments, a bad swarm file or a radio over its budget.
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
  app.add_option("--log-stall-ms", options.connection.log_stall_ms,
                 "reconnect a Crazyflie whose log records stop this long (a reboot), ms; 0 = off")
      ->check(CLI::Range(0, 600000));
  bridge::RadioBudgetOptions budget;
  std::string radio_model = "pa";
  app.add_option("--radio-model", radio_model, "Crazyradio model for the budget: pa or 2.0")
      ->check(CLI::IsMember({"pa", "2.0"}));
  app.add_option("--radio-capacity", budget.capacity_pkt_s,
                 "packets/s one radio carries (default: 450 PA, 1000 2.0)")
      ->check(CLI::Range(1.0, 100000.0));
  app.add_option("--setpoint-hz", budget.setpoint_hz, "the agents' setpoint rate, Hz (budget)")
      ->check(CLI::Range(1.0, 1000.0));
  app.add_option("--mocap-hz", budget.mocap_hz, "the motion-capture frame rate, Hz (budget)")
      ->check(CLI::Range(1.0, 1000.0));
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  try {
    const config::SwarmConfig swarm = config::LoadSwarmConfig(swarm_path);
    options.vehicles = bridge::HardwareVehicles(swarm, only);
    options.Validate();
    budget.model = radio_model == "2.0" ? link::RadioModel::kCrazyradio2 : link::RadioModel::kCrazyradioPA;
    const link::BudgetReport report = bridge::CheckBridgeBudget(options, budget);
    if (!report.radios.empty()) std::cerr << "sblimp-bridge: radio budget\n" << report.explanation << "\n";
    if (!report.ok) {
      std::cerr << "sblimp-bridge: the requested rates exceed a radio's budget: lower "
                   "--setpoint-hz / --mocap-hz / the log periods, use packed poses, or spread "
                   "the vehicles over more dongles\n";
      return 2;
    }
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
