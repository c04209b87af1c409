#include "virtual_firmware.h"

#include <stdexcept>
#include <variant>

#include "sblimp/link/uri.h"
#include "sblimp/virtual_cf/server.h"

namespace sblimp::sim {
namespace {

class VirtualCrazyflieFirmware final : public OnboardFirmware {
 public:
  VirtualCrazyflieFirmware(const link::UdpUri& uri, const virtual_cf::VirtualCrazyflieParams& p)
      : server_(uri, p) {}
  bool ok() const { return server_.ok(); }
  const std::string& error() const { return server_.error(); }

  void OnImu(const physics::ImuSample& s) override {
    server_.OnImu(s.gyro_B_radps, s.accel_B_mps2, s.stamp_ns);
  }
  void Step(std::int64_t now_ns, Eigen::Vector4d* thrust_N, bool* armed) override {
    const virtual_cf::Actuation a = server_.Step(now_ns);
    *thrust_N = a.thrust_N;
    *armed = a.armed;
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

std::vector<std::shared_ptr<OnboardFirmware>> AttachVirtualCrazyflies(
    const config::SwarmConfig& swarm, const physics::WorldConfig& world, SimNode* node) {
  std::vector<std::shared_ptr<OnboardFirmware>> out;
  for (const config::VehicleEntry& v : swarm.vehicles) {
    const auto* kind = std::get_if<config::VirtualCrazyflie>(&v.kind);
    if (kind == nullptr) continue;
    const address::UdpUri& udp = kind->address;
    virtual_cf::VirtualCrazyflieParams p;
    p.believed = v.believed_params;
    p.estimator = physics::EstimatorNoiseFor(world, p.estimator);
    p.radio_address_low_byte = v.id & 0xFF;
    auto firmware = std::make_shared<VirtualCrazyflieFirmware>(udp, p);
    if (!firmware->ok())
      throw std::runtime_error("vehicle " + std::to_string(v.id) + ": virtual Crazyflie at " +
                               address::ToString(udp) + ": " + firmware->error());
    node->AttachFirmware(v.id, firmware);
    out.push_back(std::move(firmware));
  }
  return out;
}

}  // namespace sblimp::sim
