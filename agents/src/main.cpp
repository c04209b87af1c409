// sblimp-agent: one blimp's estimator and controller, one DDS participant.
//
//   sblimp-agent --vehicle N --swarm deploy/swarms/NAME.yaml
//                [--mode lockstep|realtime] [--domain D]
//
// Exit codes: 0 stopped (SIGINT/SIGTERM, or --idle-exit), 1 runtime
// failure, 2 bad arguments, a bad swarm file or an unknown vehicle. Ticks
// from a writer that is not the agent's world are refused and counted
// (VehicleStatus.rejections.foreign_writer), never fatal.
#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

#include <atomic>
#include <csignal>
#include <cstdlib>
#include <iostream>

#include "sblimp/agents/agent_node.h"
#include "sblimp/config/strict_yaml.h"
#include "sblimp/dds/domain_claim.h"

namespace {
std::atomic<bool> g_stop{false};
extern "C" void OnSignal(int) { g_stop.store(true); }
}  // namespace

int main(int argc, char** argv) {
  using namespace sblimp;
  CLI::App app{"sblimp-agent: one blimp's state estimation and control over DDS"};
  int vehicle = -1;
  std::string swarm_path, mode_name = "lockstep";
  int domain = dds::DefaultDomain();
  int telemetry_every = 1;
  double idle_exit_s = 0;
  app.add_option("--vehicle", vehicle, "vehicle id in the swarm file")->required()
      ->check(CLI::Range(0, 65535));
  app.add_option("--swarm", swarm_path, "swarm file")->required()->check(CLI::ExistingFile);
  app.add_option("--mode", mode_name, "lockstep (answer every tick) or realtime")
      ->check(CLI::IsMember({"lockstep", "realtime"}));
  app.add_option("--domain", domain, "DDS domain id (default $SBLIMP_DOMAIN or 0)")
      ->check(CLI::Range(0, 232));
  app.add_option("--telemetry-every", telemetry_every,
                 "write estimate and setpoints every N ticks")->check(CLI::Range(1, 1000));
  app.add_option("--idle-exit", idle_exit_s, "exit when no tick came for S seconds (0: never)")
      ->check(CLI::Range(0.0, 3600.0));
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  agents::AgentOptions options;
  try {
    options = agents::AgentOptionsFromFiles(swarm_path, static_cast<std::uint16_t>(vehicle));
    options.mode = mode_name == "lockstep" ? dds::RunMode::kLockstep : dds::RunMode::kRealtime;
    options.telemetry_every_ticks = telemetry_every;
    options.idle_exit_s = idle_exit_s;
    options.Validate();
  } catch (const config::ConfigError& e) {
    std::cerr << "sblimp-agent: " << e.what() << "\n";
    return 2;
  } catch (const std::invalid_argument& e) {
    std::cerr << "sblimp-agent: vehicle " << vehicle << ": " << e.what() << "\n";
    return 2;
  }
  std::signal(SIGINT, OnSignal);
  std::signal(SIGTERM, OnSignal);
  try {
    dds::Participant participant(static_cast<dds_domainid_t>(domain));
    agents::AgentNode node(participant, options);
    spdlog::info("sblimp-agent {}: {} mode, domain {}", vehicle, mode_name, domain);
    const agents::AgentRunSummary summary = node.Run(g_stop);
    std::cout << summary.Text(static_cast<std::uint16_t>(vehicle)) << std::flush;
  } catch (const dds::DomainConflict& e) {
    std::cerr << "sblimp-agent " << vehicle << ": " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "sblimp-agent " << vehicle << ": " << e.what() << "\n";
    return 1;
  }
  return 0;
}
