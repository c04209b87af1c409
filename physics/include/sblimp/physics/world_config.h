#pragma once
/// @file
/// The world file (deploy/worlds/NAME.yaml): the environment a swarm flies
/// in, loaded strictly. Unknown keys, missing required keys, wrong types
/// and out-of-range values are ConfigErrors whose text starts with
/// "FILE:LINE:COLUMN: KEY:" so a user can go straight to the mistake.
///
/// Schema (units in the key names; see deploy/worlds/*.yaml):
///   name: room                      # required, a label for summaries
///   seed: 42                        # optional uint, default 1: every random stream
///   rates: {physics_hz: 1000, control_hz: 100}   # optional, defaults shown
///   room: {min_W_m: [-5, -4, 0], max_W_m: [5, 4, 3]}  # optional: the space inside
///                                   # the walls; every vehicle must start in it
///   wind_W_mps: [0, 0, 0]           # optional constant wind
///   materials:                      # optional named materials
///     concrete: {restitution: 0.5, friction: 0.6}
///   obstacles:                      # optional list of one-key maps
///     - floor:    {z_m: 0, material: concrete}
///     - ceiling:  {z_m: 3, material: concrete}
///     - box:      {center_W_m: [x, y, z], half_extents_m: [a, b, c], yaw_deg: 0, material: ...}
///     - wall:     (same keys as box: a thin box)
///     - cylinder: {center_W_m: [...], radius_m: 0.1, half_height_m: 1.5, material: ...}
///     - window:   {center_W_m: [...], yaw_deg: 0, width_m, height_m, thickness_m,
///                  opening_width_m, opening_height_m, opening_center_y_m: 0,
///                  opening_center_z_m: 0, material: ...}
///   gusts: {sigma_W_mps: [0.05, 0.05, 0.01], correlation_s: 2, step_ms: 10}  # optional
///   sensors:                        # optional, every key optional (defaults: sensors.h)
///     mocap: {rate_hz: 120, position_noise_m: 0.0005, attitude_noise_deg: 0.1,
///             latency_ms: 8, dropout_probability: 0, position_bias_W_m: [0, 0, 0]}
///     imu:   {profile: onboard | radio, rate_hz, gyro_noise_radps, accel_noise_mps2,
///             gyro_bias_walk_radps_per_sqrts, initial_gyro_bias_B_radps: [..],
///             accel_bias_B_mps2: [..], latency_ms, dropout_probability}
///   watchdog: {level_after_ms: 500, stop_after_ms: 2000}   # optional, the firmware's
/// `material` is a name from `materials` or an inline {restitution, friction}.
/// Bullet multiplies the two bodies' restitutions and frictions per contact.

#include <Eigen/Core>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "sblimp/config/strict_yaml.h"
#include "sblimp/core/estimator.h"
#include "sblimp/physics/obstacles.h"
#include "sblimp/physics/sensors.h"
#include "sblimp/core/onboard.h"
#include "sblimp/physics/wind.h"
#include "sblimp/physics/world.h"

namespace sblimp::physics {

using config::ConfigError;

struct WorldConfig {
  std::string name;
  std::uint64_t seed = 1;
  double physics_hz = 1000;  ///< [100, 10000]
  double control_hz = 100;   ///< [1, physics_hz], divides physics_hz
  std::vector<PlaneSpec> planes;  ///< floors, ceilings
  std::vector<BoxSpec> boxes;     ///< boxes and walls
  std::vector<CylinderSpec> cylinders;
  std::vector<WindowFrameSpec> windows;
  /// The room's box (the space inside its walls, [m] in W) when the file
  /// gives one: every vehicle must start inside it. Without one a room is
  /// bounded only by its floors and ceilings.
  bool has_room = false;
  Eigen::Vector3d room_min_W_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d room_max_W_m = Eigen::Vector3d::Zero();
  /// "FILE:LINE:COLUMN: obstacles[i].KIND" of each obstacle, in the order
  /// Populate adds them (planes, boxes, cylinders, windows: the World's
  /// ObstacleId), so a later check can say which obstacle it means.
  std::vector<std::string> obstacle_where;
  WindParams wind;          ///< mean_W_mps from the file's wind_W_mps, plus the gusts
  MocapParams mocap;        ///< every blimp's motion capture
  ImuParams imu;            ///< every blimp's IMU
  core::WatchdogParams watchdog;  ///< every blimp's firmware command watchdog
  /// [ns] the physics step, 1e9 / physics_hz rounded (exact for the
  /// rates that divide 1e9, e.g. 1 kHz).
  std::int64_t physics_step_ns() const;
  /// Physics steps per control tick (physics_hz / control_hz, an integer).
  std::int64_t steps_per_tick() const;
};

/// Parses YAML text; `source` names it in errors (a file path). Throws ConfigError.
WorldConfig ParseWorldConfig(const std::string& yaml_text, const std::string& source);
/// Reads and parses a world file. Throws ConfigError (also for an unreadable file).
WorldConfig LoadWorldConfig(const std::string& path);

/// The Bullet world's parameters for this world file (its physics step;
/// contact tuning at WorldParams' defaults). Simulation and the swarm check
/// build their World from it, so both see the same shapes.
WorldParams WorldParamsFor(const WorldConfig& config);

/// Adds every obstacle and the wind to `world`.
core::Status Populate(const WorldConfig& config, World* world);

/// `base` with the world's sensor noise as an estimator flying in it should
/// believe it (mocap position/attitude, gyro, accel, gyro bias walk), each
/// floored at a small positive value so a noiseless world still gives a
/// valid filter. For agents and on-board firmware in the sim.
core::EstimatorParams EstimatorNoiseFor(const WorldConfig& config, core::EstimatorParams base);

}  // namespace sblimp::physics
