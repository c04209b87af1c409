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
///     sensors:                     # the agent's only: what its estimator believes
///       mocap: {position_noise_m: 0.0005, attitude_noise_deg: 0.1}  # of its sensors
///       imu: {gyro_noise_radps: 0.003, accel_noise_mps2: 0.03,      # (1 sigma);
///             gyro_bias_walk_radps_per_sqrts: 0.0001}              # the world file
///                                  # says what they really are. Defaults shown.
///     restart: never               # never | on-failure (sblimp-launch)
///   types:                         # optional named types, same keys as `all`
///     heavy: {params: {body.mass_kg: 0.065}}
///   recorder: {restart: on-failure}  # optional: never | on-failure (default)
///   verdict:                       # optional: what a clean run may still show
///     missed_ticks_max: 0          # lockstep vehicle-ticks stepped on the timeout
///     lost_samples_max: 0          # samples missing from the recording (seq gaps)
///     recorder_restarts_max: 0     # recorder restarts (each an outage in the recording)
///   expect:                        # optional: what the run must show, every vehicle
///     recovered_within_s: 30       # [s] [0, 1e6] each contact episode recovered within
///     max_excursion_m: 0.6         # [m] [0, 100] no excursion after a contact beyond
///     contacts_min: 1              # [ContactEvent rows] [0, 1e9] at least this many
///     contacts_max: 10             # [ContactEvent rows] [0, 1e9] at most this many
///     mean_error_m: 0.05           # [m] [0, 100] mean |p - p_ref| after settle at most
///     tolerance_m: 0.05            # [m] [1e-4, 10] recovered: back within this (default 0.05)
///     hold_s: 5                    # [s] [0, 3600] and staying there this long (default 5)
///   vehicles:                      # required, one or more
///     - id: 1                      # required, 0..65535, unique
///       type: heavy                # optional, a key of `types`
///       start: {p_W_m: [0, 0, 1], yaw_deg: 0}        # required
///       mission: {circle: {center_W_m: [0, 0, 1], radius_m: 1, speed_mps: 0.1}}
///       hardware:                  # absent: simulated, flown by RotorCommand
///         uri: radio://0/80/2M/E7E7E7E701   # or udp://127.0.0.1:19850 (SIL)
///         virtual: false           # udp only: sblimp-sim hosts a virtual
///                                  # Crazyflie there, flying this blimp;
///                                  # `firmware` (the real firmware in the
///                                  # loop) is refused: not yet supported
///         setpoint: velocity_world # velocity_world | full_state (bridge)
///         controller: -1           # stabilizer.controller set at connect, -1 keep
///         mocap: extpose           # extpose | packed (broadcast, many vehicles)
///         rigid_body: 1            # NatNet rigid body id (sblimp-mocap), default id
///       lift_loss: {at_s: 30, mass_g: 2}  # sim only: the balloon loses 2 g of lift at 30 s
///       expect: {contacts_min: 0}  # this vehicle's: overrides the top level's key by key
///       params / true / believed / sensors / restart: as in `all`
/// Parameter names are VehicleParamTable's (`sblimp-sweep --list` style,
/// e.g. body.mass_kg, rotor.tau_motor_s), dotted or nested. Precedence:
/// defaults < all < type < vehicle, and within each, `params` then `true` or
/// `believed`; `sensors` keys likewise (defaults < all < type < vehicle). Missions (default: hover at the start): hover {p_W_m,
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
#include <variant>
#include <vector>

#include "sblimp/address/address.h"
#include "sblimp/config/strict_yaml.h"
#include "sblimp/core/estimator.h"
#include "sblimp/core/params.h"
#include "sblimp/core/trajectory.h"

namespace sblimp::config {

/// What a vehicle is, decided once when the swarm file is read: every
/// process switches on this (std::visit, or VehicleEntry's Is...() helpers)
/// and none looks at the URI text again. Each kind carries its address,
/// parsed (sblimp/address/address.h).
///
/// A vehicle simulated in sblimp-sim's world and flown by its agent's
/// RotorCommand (no `hardware` block).
struct Simulated {};
/// A vehicle in sblimp-sim's world flown by a virtual Crazyflie that
/// sblimp-sim serves on `address` (`hardware: {uri: udp://..., virtual:
/// true}`); the bridge talks to it as to a real one (software in the loop).
struct VirtualCrazyflie {
  address::UdpUri address;
};
/// A Crazyflie outside this framework's world: over the radio, or a udp://
/// one some other program serves (CrazySim). Flown through the bridge.
struct RealCrazyflie {
  address::LinkUri address;
};
/// The real Crazyflie firmware in the loop, with sblimp-sim's world playing
/// CrazySim's plugin for it (`virtual: firmware`). Declared so processes
/// switch over every kind; the loader refuses it until a backend exists.
struct FirmwareInTheLoop {
  address::UdpUri address;
};
using VehicleKind = std::variant<Simulated, VirtualCrazyflie, RealCrazyflie, FirmwareInTheLoop>;

/// How the bridge reaches a real (or software-in-the-loop) Crazyflie.
struct HardwareLink {
  enum class Setpoint : std::uint8_t { kVelocityWorld, kFullState };
  enum class MocapRoute : std::uint8_t { kExtPose, kPacked };
  Setpoint setpoint = Setpoint::kVelocityWorld;
  /// stabilizer.controller written at connect (0 auto .. 5 Lee, or an
  /// SBlimp firmware's own number up to 255); -1 leaves it as it is.
  int controller = -1;
  MocapRoute mocap = MocapRoute::kExtPose;
  /// NatNet rigid body id sblimp-mocap maps to this vehicle, 1..65535
  /// (default: the vehicle id, or 1 for vehicle 0).
  int rigid_body = 0;
};

/// What a vehicle's agent believes of its sensors (the `sensors:` blocks):
/// the noise its estimator is tuned to. The agent reads only its swarm
/// file, never the world's, so this is the agent's side of what the world
/// file's `sensors:` says the sensors really are. Defaults are core's
/// EstimatorParams defaults (the model.md sensors the default world
/// simulates); ranges as loaded, floored above zero so the filter stays valid.
struct BelievedSensors {
  /// [m] mocap position, 1 sigma per axis, [1e-5, 1]
  double mocap_position_noise_m = core::EstimatorParams{}.mocap_position_noise_m;
  /// [deg] mocap attitude, 1 sigma per axis, [1e-3, 10]
  double mocap_attitude_noise_deg = core::EstimatorParams{}.mocap_attitude_noise_deg;
  /// [rad/s] gyro, 1 sigma per axis per sample, [1e-5, 1]
  double gyro_noise_radps = core::EstimatorParams{}.gyro_noise_radps;
  /// [m/s^2] accelerometer, 1 sigma per axis per sample, [1e-4, 10]
  double accel_noise_mps2 = core::EstimatorParams{}.accel_noise_mps2;
  /// [rad/s/sqrt(s)] gyro bias random walk, [0, 0.1]
  double gyro_bias_walk_radps_per_sqrts = core::EstimatorParams{}.gyro_bias_walk_radps_per_sqrts;

  /// `base` with these sensor noises (every other filter parameter kept).
  core::EstimatorParams ApplyTo(core::EstimatorParams base) const;
};

/// What a run must show (an `expect:` block), checked by sblimp-launch at
/// the end of the run (tools/report/expectations.h: a failed one fails the
/// run's verdict). Every key is optional: unset, it is not checked. The
/// top-level block holds for every vehicle; a vehicle's own block
/// overrides it key by key. ContactEvent rows are the simulated world's.
struct Expectations {
  /// [s] [0, 1e6]: every recovery episode (contacts grouped, see
  /// tools/report/recovery.h) recovered within this long of its first
  /// contact. Fails when the vehicle had no contact.
  std::optional<double> recovered_within_s;
  /// [m] [0, 100]: no episode's largest |p_truth - p_ref| beyond this.
  /// Fails when the vehicle had no contact.
  std::optional<double> max_excursion_m;
  /// [ContactEvent rows] [0, 1e9], whole numbers: at least / at most this
  /// many contacts of the vehicle over the whole run; min <= max.
  std::optional<std::int64_t> contacts_min;
  std::optional<std::int64_t> contacts_max;
  /// [m] [0, 100]: the mean |p_truth - p_ref| after settle (sblimp-report's
  /// pos err mean) at most this.
  std::optional<double> mean_error_m;
  /// [m] [1e-4, 10], default (unset) 0.05: how recovery is measured for the
  /// vehicle, checks or not: back within this of the reference...
  std::optional<double> tolerance_m;
  /// [s] [0, 3600], default (unset) 5: ...and staying there this long.
  std::optional<double> hold_s;

  /// No key set.
  bool empty() const;
  /// This block with every key that `over` sets taken from `over`.
  Expectations OverriddenBy(const Expectations& over) const;
};

struct VehicleEntry {
  std::uint16_t id = 0;
  std::string type;                  ///< "" when none
  core::VehicleParams true_params;   ///< the world simulates this vehicle
  core::VehicleParams believed_params;  ///< the agent flies with these
  BelievedSensors believed_sensors;     ///< the agent's estimator assumes these
  Eigen::Vector3d start_p_W_m = Eigen::Vector3d::Zero();
  double start_yaw_rad = 0;
  std::optional<core::TrajectorySpec> mission;  ///< none when `land`
  bool land = false;
  VehicleKind kind;                  ///< simulated unless a `hardware` block says otherwise
  HardwareLink hardware;             ///< meaningful when the vehicle has a link (HasLink)
  bool restart_on_failure = false;
  /// A helium leak in sim: at lift_loss_at_s the world's true buoyancy
  /// drops by lift_loss_g grams of lift (g * 1e-3 * g0 newtons). The agent
  /// is not told. lift_loss_at_s < 0: none.
  double lift_loss_at_s = -1;
  double lift_loss_g = 0;  ///< [g] [0, 100]: a leak never adds lift
  Expectations expect;     ///< the top level's, overridden by its own
  int line = 0;                      ///< where the entry starts, for later errors
  /// Where start.p_W_m is written (1-based line and column), so a check
  /// made later against the world (physics::CheckSwarmAgainstWorld) points
  /// at it: "FILE:LINE:COLUMN: vehicles[i].start.p_W_m: why".
  int start_line = 0;
  int start_column = 0;

  bool IsSimulated() const { return std::holds_alternative<Simulated>(kind); }
  bool IsVirtualCrazyflie() const { return std::holds_alternative<VirtualCrazyflie>(kind); }
  bool IsRealCrazyflie() const { return std::holds_alternative<RealCrazyflie>(kind); }
  /// sblimp-sim's world steps its body (simulated, or flown by firmware the
  /// sim hosts).
  bool InSimWorld() const { return !IsRealCrazyflie(); }
  /// Flown through the bridge over a Crazyflie link (every kind but Simulated).
  bool HasLink() const { return !IsSimulated(); }
  /// The link's address; nullptr for a simulated vehicle.
  std::optional<address::LinkUri> LinkAddress() const;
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
  Expectations expect;  ///< the top-level block as written (each vehicle's is resolved)
  const VehicleEntry* Find(std::uint16_t id) const;
};

/// `base_dir` resolves the relative world path. Throws ConfigError.
SwarmConfig ParseSwarmConfig(const std::string& yaml_text, const std::string& source,
                             const std::string& base_dir);
SwarmConfig LoadSwarmConfig(const std::string& path);

}  // namespace sblimp::config
