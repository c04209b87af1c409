#include "sblimp/firmware/virtual_crazyflie_firmware.h"

#include <stdexcept>
#include <variant>

#include "sblimp/virtual_cf/server.h"

namespace sblimp::firmware {
namespace {

class VirtualCrazyflieFirmware final : public OnboardFirmware {
 public:
  VirtualCrazyflieFirmware(const address::UdpUri& uri, const virtual_cf::VirtualCrazyflieParams& p)
      : server_(uri, p) {}
  bool ok() const { return server_.ok(); }
  const std::string& error() const { return server_.error(); }

  std::optional<RotorActuation> Step(const PhysicsStep& step) override {
    for (std::size_t i = 0; i < step.imu_count; ++i)
      server_.OnImu(step.imu[i].gyro_B_radps, step.imu[i].accel_B_mps2, step.imu[i].stamp_ns);
    if (!step.control_tick) return std::nullopt;  // the firmware steps at the control rate
    const virtual_cf::Actuation a = server_.Step(step.t_ns);
    return RotorActuation{a.thrust_N, a.armed};
  }
  std::string stage() const override {
    std::string name;
    server_.With([&](const virtual_cf::VirtualCrazyflie& v) { name = virtual_cf::ToString(v.stage()); });
    return name;
  }

 private:
  virtual_cf::VirtualCrazyflieServer server_;
};

}  // namespace

bool HasVirtualCrazyflies(const config::SwarmConfig& swarm) {
  for (const config::VehicleEntry& v : swarm.vehicles)
    if (v.IsVirtualCrazyflie()) return true;
  return false;
}

std::vector<HostedFirmware> VirtualCrazyflies(const config::SwarmConfig& swarm,
                                              const physics::WorldConfig& world) {
  std::vector<HostedFirmware> out;
  for (const config::VehicleEntry& v : swarm.vehicles) {
    const auto* kind = std::get_if<config::VirtualCrazyflie>(&v.kind);
    if (kind == nullptr) continue;
    virtual_cf::VirtualCrazyflieParams p;
    p.believed = v.believed_params;
    p.estimator = physics::EstimatorNoiseFor(world, p.estimator);
    p.radio_address_low_byte = v.id & 0xFF;
    auto firmware = std::make_shared<VirtualCrazyflieFirmware>(kind->address, p);
    if (!firmware->ok())
      throw std::runtime_error("vehicle " + std::to_string(v.id) + ": virtual Crazyflie at " +
                               address::ToString(kind->address) + ": " + firmware->error());
    out.push_back(HostedFirmware{v.id, std::move(firmware)});
  }
  return out;
}

}  // namespace sblimp::firmware
