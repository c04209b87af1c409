#pragma once
/// @file
/// SimNode: sblimp-sim's DDS shell around physics::Simulation. It speaks
/// only topics, so agents (and later the hardware bridge) cannot tell it
/// from real vehicles.
///
/// Writes, per simulated vehicle in its partition "v<id>": MocapPose, Imu,
/// GroundTruth, ContactEvent and Tick; swarm-wide in "swarm": SimStatus.
/// Reads from every partition: RotorCommand (the answers) and
/// VehicleStatus (who is ready: the latched `ready` flag; a status whose
/// writer is gone, e.g. a dead agent after its lease, is not ready).
///
/// One tick k, at sim time t_k (README, "Lockstep"):
///   1. for every vehicle, first SensorTick{k, the MocapPose and Imu
///      samples delivered in (t_k-1, t_k] inline}, flushed at once: what a
///      lockstep agent reads, one delivery per tick instead of one per
///      sensor reading, so its answer is under way while the rest is
///      written; then per vehicle the same samples on their own topics
///      (same Header.seq), the ground truth at t_k, Tick{k, t_k, dt,
///      samples} listing the MocapPose, Imu and GroundTruth samples by
///      Header.seq, and the contacts that began (not listed: no agent
///      waits for them);
///   2. lockstep: wait until every ready vehicle has answered
///      RotorCommand{tick = k}, or until tick_timeout of wall-clock time,
///      counted as a miss per vehicle that did not answer (its last command
///      stands and the firmware watchdog ages it); the answers are taken,
///      checked and timed on Cyclone's receive thread as they arrive (a
///      listener), and the tick's last one wakes the main thread;
///      real time / free run: the newest command per vehicle that has
///      arrived;
///   3. hand the commands to the simulation at t_k and step it to t_k+1;
///      real time then sleeps until the wall clock reaches t_k+1 / factor.
/// In lockstep every topic is reliable; at the start the node waits up to
/// ready_timeout for every simulated vehicle's agent to be ready, so every
/// agent sees tick 0 (a vehicle ready later joins at the next tick, and
/// is counted as a late join, which breaks determinism).
///
/// Rejections are counted per vehicle, never fatal: a command for an
/// unknown vehicle, non-finite or out-of-range thrusts, a command for a
/// tick not yet published ("wrong tick"), and late answers (for a tick the
/// world already left).

#include <atomic>
#include <chrono>
#include <memory>
#include <cstdint>
#include <string>
#include <vector>

#include "sblimp/dds/dds.h"
#include "sblimp/physics/simulation.h"

namespace sblimp::sim {

enum class SimMode { kLockstep, kRealtime, kFreerun };
const char* ToString(SimMode mode);

struct SimNodeOptions {
  SimMode mode = SimMode::kLockstep;
  /// [ms] lockstep: wall-clock wait for a tick's answers before a miss, > 0.
  std::chrono::milliseconds tick_timeout{1000};
  /// [ms] lockstep: wall-clock wait at the start for every vehicle's agent
  /// to be ready, >= 0 (0: start at once).
  std::chrono::milliseconds ready_timeout{10000};
  /// Wait at the start (within ready_timeout) until a recorder (a reader
  /// of every partition, "*") is matched to each of the world's writers,
  /// so the recording starts at tick 0 however slow discovery is (packet
  /// loss); sblimp-launch asks for it.
  bool await_recorder = false;
  /// [-] real time: sim seconds per wall second, (0, 1000].
  double realtime_factor = 1.0;
  /// [ticks] SimStatus is written every this many ticks, >= 1.
  std::int64_t status_every_ticks = 10;
  std::string world_name;  ///< for SimStatus and the summary
  /// Send each vehicle's samples of a tick in as few packets as DDS can
  /// (dds::SetWriteBatching, process-wide); every writer is flushed after
  /// its vehicle's round.
  bool write_batching = true;
  /// Throws std::invalid_argument naming the bad field.
  void Validate() const;
};

/// What happened to one vehicle during the run.
/// Something that changed for one vehicle during a run, in sim time: its
/// agent ("agent ready", "agent not ready", "agent gone", "new agent") or
/// the firmware watchdog's stage ("watchdog commanded", "watchdog
/// level_hover", "watchdog locked"). sblimp-report's verdict reads them.
struct VehicleEvent {
  double t_s = 0;  ///< [s] sim time since the run's start
  std::string what;
};

/// Events kept per vehicle; later ones are counted in events_dropped.
inline constexpr std::size_t kMaxVehicleEvents = 256;

struct VehicleRunSummary {
  std::uint16_t id = 0;
  std::int64_t contacts = 0;
  std::int64_t commands = 0;          ///< accepted and applied
  std::int64_t missed_ticks = 0;      ///< lockstep: ticks it did not answer in time
  std::int64_t late_commands = 0;     ///< answers for a tick already left
  std::int64_t rejected_commands = 0; ///< non-finite, out of range, wrong tick
  /// RotorCommands for it from a participant that is not its agent's (the
  /// one whose VehicleStatus announces it): refused, never flown.
  std::int64_t foreign_commands = 0;
  /// VehicleStatus samples for it from another participant while its
  /// agent's writer lives: ignored.
  std::int64_t foreign_statuses = 0;
  bool ready_at_end = false;
  bool late_join = false;             ///< lockstep: ready after tick 0, or a new agent process (restart)
  std::string watchdog;               ///< the firmware watchdog's stage at the end
  bool onboard_firmware = false;      ///< flown by a virtual Crazyflie in the sim process
  std::string firmware_stage;         ///< its commander stage at the end ("" when none)
  std::vector<VehicleEvent> events;   ///< in order, at most kMaxVehicleEvents
  std::int64_t events_dropped = 0;
};

struct SimRunSummary {
  SimMode mode = SimMode::kLockstep;
  std::string world;
  std::uint64_t seed = 0;
  std::uint64_t ticks = 0;
  std::int64_t physics_steps = 0;
  double sim_time_s = 0;
  double wall_time_s = 0;
  double real_time_factor = 0;
  std::int64_t missed_ticks = 0;       ///< vehicle-ticks, summed over vehicles
  std::int64_t unknown_vehicle_commands = 0;
  std::int64_t contacts = 0;           ///< contacts that began (each once)
  bool interrupted = false;            ///< stopped by a signal before the end
  /// FNV-1a of every published ground truth (position, attitude, velocity,
  /// rates, bit for bit): equal digests, identical runs.
  std::uint64_t truth_digest = 0;
  /// [us] lockstep: wall time from writing a vehicle's tick (its sensor
  /// samples first) to holding its RotorCommand, over every answer: the
  /// round trip world -> agent (estimate + control) -> world.
  double answer_latency_p50_us = 0;
  double answer_latency_p99_us = 0;
  std::vector<VehicleRunSummary> vehicles;
  /// A table for people.
  std::string Text() const;
  /// The same as JSON (summary.json).
  std::string Json() const;
};

/// A vehicle flown by firmware inside this process (a virtual Crazyflie
/// served over UDP, which the bridge talks to), not by RotorCommand. Per
/// tick the node hands it the vehicle's IMU samples instead of publishing
/// them (the bridge publishes the firmware's own IMU log, as for a real
/// Crazyflie) and applies its actuation; RotorCommands for the vehicle are
/// rejected and its VehicleStatus does not make the world wait. Calls come
/// from the node's thread only.
class OnboardFirmware {
 public:
  virtual ~OnboardFirmware() = default;
  /// One IMU sample of the tick just published, in order.
  virtual void OnImu(const physics::ImuSample& sample) = 0;
  /// Runs the firmware at sim time now_ns; its rotor thrusts (N) and armed flag.
  virtual void Step(std::int64_t now_ns, Eigen::Vector4d* thrust_N, bool* armed) = 0;
  /// The firmware's commander stage ("flying", "locked", ...), for the summary.
  virtual std::string stage() const = 0;
};

class SimNode {
 public:
  /// Creates the node's readers and writers on `participant`. The
  /// simulation must outlive the node. Throws std::invalid_argument for bad
  /// options or a sensor setup whose samples per tick exceed what a Tick
  /// can list (MAX_SAMPLES_PER_TICK), and dds::Error for DDS failures.
  SimNode(const dds::Participant& participant, physics::Simulation& sim,
          const SimNodeOptions& options);
  ~SimNode();
  SimNode(const SimNode&) = delete;
  SimNode& operator=(const SimNode&) = delete;

  /// Flies vehicle `vehicle_id` with `firmware` (before Run). Throws
  /// std::invalid_argument for a vehicle the simulation does not have.
  void AttachFirmware(std::uint16_t vehicle_id, std::shared_ptr<OnboardFirmware> firmware);

  /// Runs until sim time reaches end_ns (< 0: no end) or `stop` becomes
  /// true (checked at least every 20 ms of wall time).
  SimRunSummary Run(std::int64_t end_ns, const std::atomic<bool>& stop);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace sblimp::sim
