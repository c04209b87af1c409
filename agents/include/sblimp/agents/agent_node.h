#pragma once
/// @file
/// AgentNode: sblimp-agent's DDS shell around core::FlightComputer, one per
/// blimp, one DDS participant per process.
///
/// Reads, in its vehicle's partition "v<id>": SensorTick (lockstep) or
/// Tick, MocapPose and Imu (real time), and Mission; in "swarm":
/// EmergencyStop and SimStatus. Writes, in "v<id>": CommandAck, RotorCommand (the answer to each
/// tick; none for a vehicle behind the bridge), VelocitySetpoint and
/// FullStateSetpoint (what hardware with the SBlimp controller on board
/// takes, and the reference a recorder scores against), StateEstimate and
/// VehicleStatus (latched; its `ready` flag is the lockstep announcement).
///
/// One tick k (the per-tick function is core::FlightComputer's tick, run
/// as TickCommand then CompleteEstimate; this shell only moves samples):
///   lockstep: the world's SensorTick carries tick k with exactly its
///   MocapPose and Imu samples; they are fed to the estimator (IMU first,
///   in order; poses are rewound to their capture time inside), a mission
///   or e-stop that arrived is applied, TickCommand(t_k), RotorCommand{tick
///   = k}, then CompleteEstimate (the covariance the command did not need)
///   and the telemetry. Gaps in the samples' Header.seq are counted.
///   real time (sblimp-sim in real time, or sblimp-mocap's Tick for a real
///   vehicle): samples are fed as they arrive and every Tick is computed
///   at once from what is there.
/// Missions: the swarm file's mission starts at t = 0; a live Mission
/// replaces it from the tick it is applied at. Land descends at 0.1 m/s to the fence floor above (x, y)
/// and then stops the motors; stop holds where the blimp is for 2 s, then
/// stops them. A mission after an e-stop was released resets the
/// supervisor and flies.
/// Threads: ticks and samples arrive on listeners (Cyclone's receive
/// thread); a tick is computed and answered right there, with no hand-off
/// to another thread. The main loop (20 ms) takes missions and e-stops.
/// One mutex guards the flight computer and the bookkeeping.
/// Time and order come from the world only: ticks are taken from the one
/// writer whose participant hears this agent's answers (WorldLock; a tick
/// from any other writer is refused and counted as foreign_writer), and
/// pass core::InputClock's gate (in order, and in lockstep consistent with
/// their index; in real time not ahead of the agent's estimate of world
/// time, which SimStatus's real_time_factor advances). Samples are judged
/// per writer (core::WriterSequences: duplicates and reversals refused,
/// gaps counted) and must be stamped within one control period of the
/// clock. A refused tick or sample changes nothing; the next good one flies.
/// Live missions must be in core's mission table, inside the geofence and
/// above their own sender's last mission_id; every one addressed to this
/// vehicle is answered on CommandAck (applied, or refused and why), as is
/// every e-stop.
/// Rejections at the seam are counted in VehicleStatus.rejections (and the
/// run summary), never fatal. Neither the flight computer nor this shell
/// allocates per tick.

#include <atomic>
#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include "sblimp/core/flight_computer.h"
#include "sblimp/core/trajectory.h"
#include "sblimp/dds/dds.h"

namespace sblimp::agents {

struct AgentOptions {
  std::uint16_t vehicle_id = 0;
  dds::RunMode mode = dds::RunMode::kLockstep;
  core::FlightComputerParams flight;
  /// The swarm file's mission (none: hover at the first pose); land_at_start
  /// means its mission is `land`.
  std::optional<core::TrajectorySpec> mission;
  bool land_at_start = false;
  /// [ticks] StateEstimate and setpoints every this many ticks, >= 1
  /// (RotorCommand is every tick).
  int telemetry_every_ticks = 1;
  /// False for a vehicle with the SBlimp controller on board (a real or
  /// virtual Crazyflie behind the bridge): no RotorCommand, and the
  /// velocity and full-state setpoints go out every tick, because they are
  /// what flies it.
  bool rotor_commands = true;
  /// [s] exit when no tick arrived for this long after the first one
  /// (the world ended); 0: never.
  double idle_exit_s = 0;
  /// Throws std::invalid_argument naming the bad field.
  void Validate() const;
};

struct AgentRunSummary {
  std::uint64_t ticks = 0;
  std::uint64_t last_tick = 0;
  std::int64_t missing_samples = 0;  ///< lost on the way: gaps in the samples' Header.seq
  std::int64_t rejected_samples = 0;
  std::int64_t missions_applied = 0;
  std::int64_t missions_rejected = 0;
  sblimp_RejectionCounters rejections{};  ///< VehicleStatus's counters at the end
  std::string final_state;  ///< supervisor state at the end
  std::string Text(std::uint16_t vehicle_id) const;
};

class AgentNode {
 public:
  /// Throws std::invalid_argument for bad options, dds::Error for DDS.
  AgentNode(const dds::Participant& participant, const AgentOptions& options);
  ~AgentNode();
  AgentNode(const AgentNode&) = delete;
  AgentNode& operator=(const AgentNode&) = delete;

  /// Serves ticks until `stop` (checked every 20 ms) or the idle exit;
  /// then announces ready = false so the world stops waiting for it.
  AgentRunSummary Run(const std::atomic<bool>& stop);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// The agent's flight parameters from the swarm file (believed parameters,
/// geofence) and the world's sensor models (the estimator's noise), for
/// vehicle `vehicle_id`. Throws config::ConfigError for an unknown vehicle
/// or a bad file.
AgentOptions AgentOptionsFromFiles(const std::string& swarm_path, std::uint16_t vehicle_id);

}  // namespace sblimp::agents
