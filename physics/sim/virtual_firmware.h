#pragma once
/// @file
/// Virtual Crazyflies inside sblimp-sim: for every vehicle of the swarm file
/// whose hardware is `virtual: true`, a VirtualCrazyflieServer on its udp://
/// address flies that blimp in the world (its on-board SBlimp controller
/// sets the rotors). The bridge talks to it exactly as to a real Crazyflie;
/// the world's IMU feeds the firmware, the world's motion capture is the
/// vehicle's mocap source.

#include <memory>
#include <vector>

#include "sblimp/config/swarm_config.h"
#include "sblimp/physics/world_config.h"
#include "sim_node.h"

namespace sblimp::sim {

/// Binds a server per virtual vehicle and attaches it to `node`. The
/// firmware believes the vehicle's `believed` parameters and the world's
/// sensor noise. Throws std::runtime_error naming the vehicle and address
/// when a port cannot be bound.
std::vector<std::shared_ptr<OnboardFirmware>> AttachVirtualCrazyflies(
    const config::SwarmConfig& swarm, const physics::WorldConfig& world, SimNode* node);

/// True when the swarm file has a virtual Crazyflie (sblimp-sim then
/// requires real-time mode: the bridge and the agent run on the wall clock).
bool HasVirtualCrazyflies(const config::SwarmConfig& swarm);

}  // namespace sblimp::sim
