#pragma once
/// @file
/// The swarm file (deploy/swarms/NAME.yaml): the vehicles, in the all /
/// types / per-vehicle shape of Crazyswarm's crazyflies.yaml, loaded
/// strictly (errors "FILE:LINE:COLUMN: KEY: why", see strict_yaml.h).
///
///   world: ../worlds/room.yaml     # required, relative to this file
///   geofence: {min_W_m: [x, y, z], max_W_m: [x, y, z]}   # required box
///   all:                           # optional, every vehicle
///     params: {body.mass_kg: 0.06} # both the world's true and the agent's believed
///     true: {}                     # the world's only (what the vehicle really is)
///     believed: {}                 # the agent's only (what its controller assumes)
///     restart: never               # never | on-failure (sblimp-launch)
///   types:                         # optional named types, same keys as `all`
///     heavy: {params: {body.mass_kg: 0.065}}
///   recorder: {restart: on-failure}  # optional: never | on-failure (default)
///   verdict:                       # optional: what a clean run may still show
///     missed_ticks_max: 0          # lockstep vehicle-ticks stepped on the timeout
///     lost_samples_max: 0          # samples missing from the recording (seq gaps)
///     recorder_restarts_max: 0     # recorder restarts (each an outage in the recording)
///   vehicles:                      # required, one or more
///     - id: 1                      # required, 0..65535, unique
///       type: heavy                # optional, a key of `types`
///       start: {p_W_m: [0, 0, 1], yaw_deg: 0}        # required
///       mission: {circle: {center_W_m: [0, 0, 1], radius_m: 1, speed_mps: 0.1}}
///       hardware:                  # absent: simulated, flown by RotorCommand
///         uri: radio://0/80/2M/E7E7E7E701   # or udp://127.0.0.1:19850 (SIL)
///         virtual: false           # udp only: sblimp-sim hosts a virtual
///                                  # Crazyflie there, flying this blimp
///         setpoint: velocity_world # velocity_world | full_state (bridge)
///         controller: -1           # stabilizer.controller set at connect, -1 keep
///         mocap: extpose           # extpose | packed (broadcast, many vehicles)
///         rigid_body: 1            # NatNet rigid body id (sblimp-mocap), default id
///       lift_loss: {at_s: 30, mass_g: 2}  # sim only: the balloon loses 2 g of lift at 30 s
///       params / true / believed / restart: as in `all`
/// Parameter names are VehicleParamTable's (`sblimp-sweep --list` style,
/// e.g. body.mass_kg, rotor.tau_motor_s), dotted or nested. Precedence:
/// defaults < all < type < vehicle, and within each, `params` then `true` or
/// `believed`. Missions (default: hover at the start): hover {p_W_m,
/// yaw_deg}, circle {center_W_m, radius_m, speed_mps, plane xy|xz|yz,
/// start_phase_deg, direction ccw|cw, yaw_deg}, helix {center_xy_W_m,
/// radius_m, z_start_m, z_end_m, speed_start_mps, speed_end_mps,
/// duration_s, yaw_deg}, figure_eight {center_W_m, half_width_m,
/// half_height_m, period_s, yaw_deg}, waypoints {points_W_m: [[x, y, z],
/// ...], cruise_speed_mps, yaw_deg}, land {}.

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "sblimp/config/strict_yaml.h"
#include "sblimp/core/params.h"
#include "sblimp/core/trajectory.h"

namespace sblimp::config {

/// How the bridge reaches a real (or software-in-the-loop) Crazyflie.
struct HardwareLink {
  enum class Setpoint : std::uint8_t { kVelocityWorld, kFullState };
  enum class MocapRoute : std::uint8_t { kExtPose, kPacked };
  /// udp:// only: sblimp-sim hosts a virtual Crazyflie at this address and
  /// flies this blimp in its world with it (software in the loop).
  bool virtual_crazyflie = false;
  Setpoint setpoint = Setpoint::kVelocityWorld;
  /// stabilizer.controller written at connect (0 auto .. 5 Lee, or an
  /// SBlimp firmware's own number up to 255); -1 leaves it as it is.
  int controller = -1;
  MocapRoute mocap = MocapRoute::kExtPose;
  /// NatNet rigid body id sblimp-mocap maps to this vehicle, 1..65535
  /// (default: the vehicle id, or 1 for vehicle 0).
  int rigid_body = 0;
};

struct VehicleEntry {
  std::uint16_t id = 0;
  std::string type;                  ///< "" when none
  core::VehicleParams true_params;   ///< the world simulates this vehicle
  core::VehicleParams believed_params;  ///< the agent flies with these
  Eigen::Vector3d start_p_W_m = Eigen::Vector3d::Zero();
  double start_yaw_rad = 0;
  std::optional<core::TrajectorySpec> mission;  ///< none when `land`
  bool land = false;
  std::string hardware_uri;          ///< "" for a simulated vehicle
  HardwareLink hardware;             ///< meaningful when hardware_uri is set
  bool restart_on_failure = false;
  /// A helium leak in sim: at lift_loss_at_s the world's true buoyancy
  /// drops by lift_loss_g grams of lift (g * 1e-3 * g0 newtons). The agent
  /// is not told. lift_loss_at_s < 0: none.
  double lift_loss_at_s = -1;
  double lift_loss_g = 0;  ///< [g] [0, 100]: a leak never adds lift
  int line = 0;                      ///< where the entry starts, for later errors
  /// Where start.p_W_m is written (1-based line and column), so a check
  /// made later against the world (physics::CheckSwarmAgainstWorld) points
  /// at it: "FILE:LINE:COLUMN: vehicles[i].start.p_W_m: why".
  int start_line = 0;
  int start_column = 0;
};

/// What a run may show and still be called clean by sblimp-launch's
/// verdict (tools/report/verdict.h). Defaults: nothing.
struct VerdictTolerance {
  std::int64_t missed_ticks_max = 0;    ///< [vehicle-ticks] [0, 1e9]
  std::int64_t lost_samples_max = 0;    ///< [samples] [0, 1e9], over every topic
  std::int64_t recorder_restarts_max = 0;  ///< [restarts] [0, 100]
};

struct SwarmConfig {
  std::string source;                ///< the file it came from
  std::string world_path;            ///< resolved against the swarm file's folder
  Eigen::Vector3d geofence_min_W_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d geofence_max_W_m = Eigen::Vector3d::Zero();
  std::vector<VehicleEntry> vehicles;
  /// sblimp-launch restarts a recorder that died (the recording keeps the
  /// outage, and the verdict names it).
  bool recorder_restart_on_failure = true;
  VerdictTolerance verdict;
  const VehicleEntry* Find(std::uint16_t id) const;
};

/// `base_dir` resolves the relative world path. Throws ConfigError.
SwarmConfig ParseSwarmConfig(const std::string& yaml_text, const std::string& source,
                             const std::string& base_dir);
SwarmConfig LoadSwarmConfig(const std::string& path);

}  // namespace sblimp::config
