#pragma once
/// @file
/// The swarm file checked against its world: the one check sblimp-sim and
/// sblimp-launch make wherever both files are loaded, before anything flies.
///
/// Inputs: a loaded swarm (config::SwarmConfig, each vehicle's start and
/// where it is written) and a loaded world (WorldConfig). Output: every
/// problem, one line each, "SWARM:LINE:COLUMN: vehicles[i].start.p_W_m: why",
/// pointing at the vehicle's start in the swarm file. No state.
///
/// Each vehicle's start (its COM, p_W_m) must be
///   - inside the world's room box (`room:` of the world file, when given),
///   - inside the swarm's geofence,
///   - on the free side of every floor and ceiling (above the floor, below
///     the ceiling),
/// and its collision shape, placed at the start with the start's yaw, must
/// be clear of every obstacle and of every other vehicle's shape. The shapes
/// are the World's own (physics/world.h: the balloon ellipsoid with the
/// vehicle's true semi-axes, L_b above the COM, and the gondola's cylinder),
/// built in a World made from
/// the world file exactly as Simulation makes it, and tested by Bullet's
/// collision detection (World::Overlaps): touching counts as a contact, as
/// it does in flight; a problem names the part pressed in deepest. Every vehicle of the file is checked, real ones too:
/// their starts say where they stand in the room.

#include <string>
#include <vector>

#include "sblimp/config/swarm_config.h"
#include "sblimp/physics/world_config.h"

namespace sblimp::physics {

/// Every way the swarm's starts do not fit the world, in vehicle order;
/// empty when they fit.
std::vector<std::string> SwarmWorldProblems(const config::SwarmConfig& swarm,
                                            const WorldConfig& world);

/// Throws ConfigError whose text is every problem of SwarmWorldProblems,
/// one a line, the first first; returns when there is none.
void CheckSwarmAgainstWorld(const config::SwarmConfig& swarm, const WorldConfig& world);

}  // namespace sblimp::physics
