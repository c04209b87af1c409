#pragma once
/// @file
/// Simulation: the world of one sblimp-sim run, stepped one control tick at
/// a time. It owns the Bullet World, each blimp's sensors (MocapModel,
/// ImuModel) and firmware watchdog (core::CommandWatchdog), and the wind
/// (WindField), and wires them together in sim time. No DDS, no clock:
/// sblimp-sim's node (physics/sim/) is the shell that publishes what a tick
/// produced and feeds back the rotor commands.
///
/// Time: tick k starts at t_k = k * tick_ns (tick_ns = steps_per_tick *
/// physics_step_ns, from the world file's rates). After construction the
/// simulation is at tick 0 (t = 0) and holds tick 0's outputs.
///
/// One tick (AdvanceTick), for each of the steps_per_tick physics steps:
///   1. each blimp's watchdog gives the thrust to apply now (the last
///      command while fresh, level hover after 500 ms, locked off after 2 s)
///      and the wind field the wind now;
///   2. World::Step;
///   3. each blimp's sensors see the new truth (acceleration over the step:
///      (v(t+dt) - v(t)) / dt, exactly what Bullet applied), and samples due
///      are collected.
/// Afterwards outputs(i) hold what vehicle i produced in (t_k, t_{k+1}]: the
/// sensor samples delivered, the contacts that began, and the truth at
/// t_{k+1}; tick() is k + 1.
///
/// Commands: Command(id, thrust, armed) is a fresh rotor command arriving
/// now (at t_k, between ticks); the watchdog ages it from t_k. armed =
/// false means "rotors off" (zero thrust, still a sign of life).
///
/// Determinism: the same configs, seed and sequence of Command calls give
/// bit-identical results (vehicles in the order given, per-vehicle random
/// streams). Errors: the constructor throws std::invalid_argument naming
/// the bad field; Command rejects an unknown id or non-finite thrust
/// (counted per vehicle, the previous command stands). Nothing allocates
/// in AdvanceTick once every buffer has grown to its steady size.

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <unordered_map>
#include <vector>

#include "sblimp/config/swarm_config.h"
#include "sblimp/core/params.h"
#include "sblimp/core/rigid_body_model.h"
#include "sblimp/core/status.h"
#include "sblimp/physics/sensors.h"
#include "sblimp/core/onboard.h"
#include "sblimp/physics/wind.h"
#include "sblimp/physics/world.h"
#include "sblimp/physics/world_config.h"

namespace sblimp::physics {

/// One blimp as the world sees it: its true parameters and start.
struct SimBlimpSpec {
  BlimpId id = 0;
  core::VehicleParams true_params;
  BlimpInit init;
  /// A helium leak: from lift_loss_at_ns on, the true buoyancy is f_b -
  /// lift_loss_N. lift_loss_at_ns < 0: none.
  std::int64_t lift_loss_at_ns = -1;
  double lift_loss_N = 0;
};

/// What one vehicle produced during the last tick.
struct VehicleTickOutputs {
  std::vector<MocapSample> mocap;  ///< delivered in (t_k, t_k+1], in order
  std::vector<ImuSample> imu;      ///< delivered in (t_k, t_k+1], in order
  std::vector<ContactEvent> contacts;  ///< began in the tick, this blimp a or b
  core::RigidBodyState truth;                          ///< at t_k+1
  Eigen::Vector3d accel_W_mps2 = Eigen::Vector3d::Zero();  ///< over the last step
  Eigen::Vector3d wind_W_mps = Eigen::Vector3d::Zero();    ///< at t_k+1
  core::WatchdogStage watchdog = core::WatchdogStage::kIdle;           ///< at t_k+1
};

/// Counters of one vehicle over the whole run.
struct VehicleCounters {
  std::int64_t contacts = 0;          ///< contacts this blimp took part in
  std::int64_t commands = 0;          ///< accepted fresh commands
  std::int64_t rejected_commands = 0; ///< non-finite thrust
  std::int64_t refused_while_locked = 0;
  std::int64_t mocap_samples = 0;
  std::int64_t imu_samples = 0;
};

class Simulation {
 public:
  /// Builds the world from `world` (obstacles, wind, sensors, watchdog,
  /// rates) and `blimps`; `seed` drives every random stream (sblimp-sim
  /// passes --seed, or the world file's seed). Throws std::invalid_argument.
  Simulation(const WorldConfig& world, const std::vector<SimBlimpSpec>& blimps,
             std::uint64_t seed);

  /// A fresh rotor command for `id`, arriving at time_ns().
  core::Status Command(BlimpId id, const Eigen::Vector4d& thrust_N, bool armed);
  /// Steps the world to the next tick; see the file comment.
  core::Status AdvanceTick();

  std::uint64_t tick() const { return tick_; }
  std::int64_t time_ns() const { return world_.time_ns(); }
  std::int64_t tick_ns() const { return tick_ns_; }
  std::int64_t steps_per_tick() const { return steps_per_tick_; }
  std::uint64_t seed() const { return seed_; }
  double mocap_rate_hz() const { return mocap_rate_hz_; }
  double imu_rate_hz() const { return imu_rate_hz_; }

  std::size_t num_vehicles() const { return vehicles_.size(); }
  BlimpId id(std::size_t index) const { return vehicles_[index].id; }
  /// Index of `id` in the order given, or -1 when unknown.
  int index_of(BlimpId id) const;
  const VehicleTickOutputs& outputs(std::size_t index) const { return vehicles_[index].out; }
  const VehicleCounters& counters(std::size_t index) const { return vehicles_[index].counters; }
  const core::VehicleParams& true_params(std::size_t index) const { return vehicles_[index].params; }
  /// Contacts that began during the last tick, each once.
  const std::vector<ContactEvent>& contacts() const { return contacts_; }
  const World& world() const { return world_; }

 private:
  struct Vehicle {
    Vehicle(const SimBlimpSpec& spec, const WorldConfig& world, std::uint64_t seed);
    BlimpId id;
    core::VehicleParams params;
    MocapModel mocap;
    ImuModel imu;
    core::CommandWatchdog watchdog;
    std::int64_t lift_loss_at_ns;
    double lift_loss_N;
    VehicleTickOutputs out;
    VehicleCounters counters;
  };
  core::Status Sense(Vehicle* v, const Eigen::Vector3d& v_before_W_mps);

  World world_;
  WindField wind_;
  std::vector<Vehicle> vehicles_;
  std::unordered_map<BlimpId, int> index_;
  std::vector<ContactEvent> contacts_;
  std::vector<ContactEvent> step_contacts_;
  std::vector<Eigen::Vector3d> v_before_;
  std::int64_t tick_ns_;
  std::int64_t steps_per_tick_;
  std::uint64_t seed_;
  double mocap_rate_hz_;
  double imu_rate_hz_;
  std::uint64_t tick_ = 0;
};

/// The swarm file's simulated vehicles (those without a hardware URI, and
/// those whose hardware is a virtual Crazyflie), as
/// the world sees them: true parameters, and the start pose level at the
/// start yaw, at rest.
std::vector<SimBlimpSpec> SimulatedBlimps(const config::SwarmConfig& swarm);

}  // namespace sblimp::physics
