#pragma once
/// @file
/// Virtual Crazyflies as OnboardFirmware: for every vehicle of the swarm
/// file that is a config::VirtualCrazyflie, a VirtualCrazyflieServer
/// (bridge/virtual) on its udp:// address flies that blimp in the world (its
/// on-board SBlimp controller sets the rotors). The bridge talks to it
/// exactly as to a real Crazyflie; the world's IMU feeds the firmware, the
/// world's motion capture is the vehicle's mocap source.
///
/// Per physics step it hands the step's IMU samples to the firmware; it
/// runs the firmware only at control ticks (VirtualCrazyflie steps at the
/// control rate) and answers "none yet" in between.

#include <cstdint>
#include <memory>
#include <vector>

#include "sblimp/config/swarm_config.h"
#include "sblimp/firmware/onboard_firmware.h"
#include "sblimp/physics/world_config.h"

namespace sblimp::firmware {

struct HostedFirmware {
  std::uint16_t vehicle_id = 0;
  std::shared_ptr<OnboardFirmware> firmware;
};

/// Binds a server per virtual vehicle. The firmware believes the vehicle's
/// `believed` parameters and the world's sensor noise. Throws
/// std::runtime_error naming the vehicle and address when a port cannot be
/// bound.
std::vector<HostedFirmware> VirtualCrazyflies(const config::SwarmConfig& swarm,
                                              const physics::WorldConfig& world);

/// True when the swarm file has a virtual Crazyflie (sblimp-sim then
/// requires real-time mode: the bridge and the agent run on the wall clock).
bool HasVirtualCrazyflies(const config::SwarmConfig& swarm);

}  // namespace sblimp::firmware
