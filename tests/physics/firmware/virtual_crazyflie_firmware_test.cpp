// The firmware seam's virtual-Crazyflie backend: one per virtual vehicle of
// the swarm, called per physics step, it answers only on control ticks.
#include "sblimp/firmware/virtual_crazyflie_firmware.h"

#include <gtest/gtest.h>

#include <vector>

namespace sblimp::firmware {
namespace {

config::SwarmConfig SwarmOfEachKind() {
  config::SwarmConfig swarm;
  config::VehicleEntry simulated;
  simulated.id = 1;
  config::VehicleEntry real;
  real.id = 2;
  real.kind = config::RealCrazyflie{address::UdpUri{"127.0.0.1", 19999}};
  config::VehicleEntry hosted;
  hosted.id = 3;
  hosted.kind = config::VirtualCrazyflie{address::UdpUri{"127.0.0.1", 0}};  // any free port
  swarm.vehicles = {simulated, real, hosted};
  return swarm;
}

TEST(VirtualCrazyflieFirmware, OneForEachVirtualVehicleOnly) {
  config::SwarmConfig swarm = SwarmOfEachKind();
  EXPECT_TRUE(HasVirtualCrazyflies(swarm));
  const std::vector<HostedFirmware> hosted = VirtualCrazyflies(swarm, physics::WorldConfig{});
  ASSERT_EQ(hosted.size(), 1u);
  EXPECT_EQ(hosted[0].vehicle_id, 3);
  swarm.vehicles.pop_back();
  EXPECT_FALSE(HasVirtualCrazyflies(swarm));
  EXPECT_TRUE(VirtualCrazyflies(swarm, physics::WorldConfig{}).empty());
}

TEST(VirtualCrazyflieFirmware, AnswersOnlyOnControlTicks) {
  const std::vector<HostedFirmware> hosted =
      VirtualCrazyflies(SwarmOfEachKind(), physics::WorldConfig{});
  ASSERT_EQ(hosted.size(), 1u);
  OnboardFirmware& firmware = *hosted[0].firmware;
  physics::ImuSample sample;
  sample.accel_B_mps2 = Eigen::Vector3d(0, 0, 9.81);
  PhysicsStep step;
  for (int j = 1; j < 10; ++j) {  // the physics steps inside a 10 ms tick
    sample.stamp_ns = sample.deliver_ns = j * 1'000'000;
    step.t_ns = sample.stamp_ns;
    step.imu = &sample;
    step.imu_count = 1;
    EXPECT_FALSE(firmware.Step(step).has_value()) << "step " << j;
  }
  step.t_ns = 10'000'000;
  step.imu_count = 0;
  step.control_tick = true;
  const std::optional<RotorActuation> a = firmware.Step(step);
  ASSERT_TRUE(a.has_value());
  EXPECT_FALSE(a->armed);  // nobody connected, nothing commanded: rotors off
  EXPECT_EQ(a->thrust_N, Eigen::Vector4d::Zero());
  EXPECT_FALSE(firmware.stage().empty());
}

}  // namespace
}  // namespace sblimp::firmware
