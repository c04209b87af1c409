// sblimp-sim: one Bullet world of many blimps, speaking only DDS topics.
//
//   sblimp-sim --world deploy/worlds/room.yaml --swarm deploy/swarms/room_demo.yaml
//              [--seed N] [--mode lockstep|realtime|freerun] [--duration S]
//
// Exit codes: 0 done (duration reached, or SIGINT/SIGTERM), 1 runtime
// failure, 2 bad arguments, a bad world/swarm file, or a domain that
// already has a run (one world per domain: world_guard.h).
#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

#include <atomic>
#include <csignal>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <map>
#include <vector>

#include "sblimp/config/swarm_config.h"
#include "sblimp/firmware/virtual_crazyflie_firmware.h"
#include "sblimp/physics/simulation.h"
#include "sblimp/physics/swarm_check.h"
#include "sblimp/physics/world_config.h"
#include "sim_node.h"
#include "world_guard.h"

namespace {

std::atomic<bool> g_stop{false};

extern "C" void OnSignal(int) { g_stop.store(true); }

using namespace sblimp;

// The world's run once its files are loaded: the DDS shell, its firmware,
// the summary. Returns the exit code (1 a failure, 2 bad input or a taken
// domain).
int RunWorld(const config::SwarmConfig& swarm, const physics::WorldConfig& world,
             const sim::SimNodeOptions& options, std::uint64_t seed, int domain,
             std::int64_t end_ns, const std::string& summary_path) {
  try {
    physics::Simulation simulation(world, physics::SimulatedBlimps(swarm), seed);
    dds::Participant participant(static_cast<dds_domainid_t>(domain));
    sim::WorldGuard guard(participant, g_stop);  // before any writer of the world's
    sim::SimNode node(participant, simulation, options);
    // Firmware the world hosts (virtual Crazyflies), each behind the seam.
    const std::vector<firmware::HostedFirmware> firmware = firmware::VirtualCrazyflies(swarm, world);
    for (const firmware::HostedFirmware& f : firmware) node.AttachFirmware(f.vehicle_id, f.firmware);
    spdlog::info("sblimp-sim: world {}, {} blimps ({} virtual Crazyflies), {} mode, domain {}, "
                 "seed {}", world.name, simulation.num_vehicles(), firmware.size(),
                 sim::ToString(options.mode), domain, simulation.seed());
    guard.Watch(&g_stop);
    const sim::SimRunSummary summary = node.Run(end_ns, g_stop);
    if (const std::string conflict = guard.conflict(); !conflict.empty())
      throw dds::DomainConflict(conflict);  // stopped for an older run: no summary
    std::cout << summary.Text() << std::flush;
    if (!summary_path.empty()) {
      std::ofstream out(summary_path);
      out << summary.Json();
      if (!out) {
        std::cerr << "sblimp-sim: cannot write " << summary_path << "\n";
        return 1;
      }
    }
  } catch (const std::invalid_argument& e) {
    std::cerr << "sblimp-sim: " << e.what() << "\n";
    return 2;
  } catch (const dds::DomainConflict& e) {
    std::cerr << "sblimp-sim: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "sblimp-sim: " << e.what() << "\n";
    return 1;
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace sblimp;
  CLI::App app{"sblimp-sim: a Bullet world of swing-blimps on DDS topics"};
  std::string world_path, swarm_path, summary_path;
  std::uint64_t seed = 0;
  bool seed_given = false;
  std::string mode_name = "lockstep";
  double duration_s = -1;
  int domain = dds::DefaultDomain();
  int tick_timeout_ms = 1000;
  double ready_timeout_s = 10;
  bool await_recorder = false;
  double realtime_factor = 1.0;
  app.add_option("--world", world_path, "world file (default: the one the swarm file names)")
      ->check(CLI::ExistingFile);
  app.add_option("--swarm", swarm_path, "swarm file")->required()->check(CLI::ExistingFile);
  app.add_option("--seed", seed, "seed of every random stream (default: the world file's)")
      ->each([&](const std::string&) { seed_given = true; });
  app.add_option("--mode", mode_name, "lockstep (deterministic), realtime, freerun")
      ->check(CLI::IsMember({"lockstep", "realtime", "freerun"}));
  app.add_option("--duration", duration_s, "sim seconds to run (default: until Ctrl-C)")
      ->check(CLI::Range(0.0, 1e7));
  app.add_option("--domain", domain, "DDS domain id (default $SBLIMP_DOMAIN or 0)")
      ->check(CLI::Range(0, 232));
  app.add_option("--tick-timeout-ms", tick_timeout_ms,
                 "lockstep: wall-clock wait for a tick's answers before a miss")
      ->check(CLI::Range(1, 600000));
  app.add_option("--ready-timeout", ready_timeout_s,
                 "lockstep: seconds to wait at the start for every agent")
      ->check(CLI::Range(0.0, 3600.0));
  app.add_flag("--await-recorder", await_recorder,
               "wait at the start (within --ready-timeout) for a recorder on every writer");
  app.add_option("--rtf", realtime_factor, "realtime: sim seconds per wall second")
      ->check(CLI::Range(0.001, 1000.0));
  app.add_option("--summary", summary_path, "write the run summary as JSON here");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }

  config::SwarmConfig swarm;
  physics::WorldConfig world;
  try {
    swarm = config::LoadSwarmConfig(swarm_path);
    world = physics::LoadWorldConfig(world_path.empty() ? swarm.world_path : world_path);
    physics::CheckSwarmAgainstWorld(swarm, world);  // starts in the room, clear of all
  } catch (const config::ConfigError& e) {
    std::cerr << "sblimp-sim: " << e.what() << "\n";
    return 2;
  }
  const std::map<std::string, sim::SimMode> modes = {{"lockstep", sim::SimMode::kLockstep},
                                                     {"realtime", sim::SimMode::kRealtime},
                                                     {"freerun", sim::SimMode::kFreerun}};
  sim::SimNodeOptions options;
  options.mode = modes.at(mode_name);
  if (firmware::HasVirtualCrazyflies(swarm) && options.mode != sim::SimMode::kRealtime) {
    std::cerr << "sblimp-sim: " << swarm_path
              << ": virtual Crazyflies fly through the bridge in real time: use --mode realtime\n";
    return 2;
  }
  options.tick_timeout = std::chrono::milliseconds(tick_timeout_ms);
  options.ready_timeout = std::chrono::milliseconds(static_cast<long>(ready_timeout_s * 1000));
  options.await_recorder = await_recorder;
  options.realtime_factor = realtime_factor;
  options.world_name = world.name;

  std::signal(SIGINT, OnSignal);
  std::signal(SIGTERM, OnSignal);
  const std::int64_t end_ns =
      duration_s < 0 ? -1 : static_cast<std::int64_t>(std::llround(duration_s * 1e9));
  return RunWorld(swarm, world, options, seed_given ? seed : world.seed, domain, end_ns,
                  summary_path);
}

