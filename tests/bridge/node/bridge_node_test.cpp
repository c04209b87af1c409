// BridgeNode in one process against a VirtualCrazyflieServer on loopback:
// what each topic sample makes the firmware do. Each case has its own DDS
// domain (SBLIMP_TEST_DOMAIN + offset) and its own UDP port (0: free).
#include "sblimp/bridge/bridge_node.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <functional>
#include <thread>

#include "sblimp/virtual_cf/server.h"

namespace sblimp::bridge {
namespace {

using namespace std::chrono_literals;

int Domain(int offset) {
  const char* base = std::getenv("SBLIMP_TEST_DOMAIN");
  return (base != nullptr ? std::atoi(base) : 155) + offset;
}

bool Eventually(const std::function<bool()>& done, std::chrono::milliseconds limit = 5000ms) {
  const auto end = std::chrono::steady_clock::now() + limit;
  while (std::chrono::steady_clock::now() < end) {
    if (done()) return true;
    std::this_thread::sleep_for(5ms);
  }
  return done();
}

// One vehicle (id 1) behind the bridge, a virtual Crazyflie whose sim time
// the test advances, and writers for what an agent and the operator send.
struct Rig {
  explicit Rig(int domain_offset)
      : participant(static_cast<dds_domainid_t>(Domain(domain_offset))),
        firmware(link::UdpUri{"127.0.0.1", 0}),
        setpoint_topic(participant),
        status_topic(participant),
        estop_topic(participant),
        vehicle_pub(participant, dds::VehiclePartition(1)),
        swarm_pub(participant, dds::kSwarmPartition),
        setpoints(vehicle_pub, setpoint_topic,
                  dds::TopicQos<sblimp_VelocitySetpoint>(dds::RunMode::kRealtime)),
        statuses(vehicle_pub, status_topic, dds::TopicQos<sblimp_VehicleStatus>(dds::RunMode::kRealtime)),
        estops(swarm_pub, estop_topic, dds::TopicQos<sblimp_EmergencyStop>(dds::RunMode::kRealtime)) {
    BridgeOptions o;
    BridgeVehicle v;
    v.id = 1;
    v.uri = link::UdpUri{"127.0.0.1", firmware.port()};
    o.vehicles = {v};
    o.connection.toc_cache = false;
    node = std::make_unique<BridgeNode>(participant, o);
    runner = std::thread([this] { summary = node->Run(stop); });
    clock = std::thread([this] {  // the firmware's world: 100 Hz steps in wall time
      while (!stop.load()) {
        firmware.Step(sim_ns += 10'000'000);
        std::this_thread::sleep_for(10ms);
      }
    });
  }
  ~Rig() { Finish(); }
  BridgeRunSummary Finish() {
    if (runner.joinable()) {
      stop.store(true);
      runner.join();
      clock.join();
    }
    return summary;
  }
  // Connected, and the test's participant announced as the vehicle's agent
  // (the bridge takes setpoints only from its agent's participant).
  bool Connected() {
    const bool up =
        Eventually([&] { return node->VehicleStatus(0).state == connection::State::kConnected; });
    Supervisor(sblimp_SUPERVISOR_STATE_FLYING);
    return up;
  }
  void Setpoint(double vx) {
    sblimp_VelocitySetpoint s{};
    s.vehicle_id = 1;
    s.v_WB_W.x = vx;
    setpoints.write(s);
  }
  void Supervisor(sblimp_SupervisorState state) {
    sblimp_VehicleStatus s{};
    s.vehicle_id = 1;
    s.state = state;
    statuses.write(s);
  }
  virtual_cf::Stage Stage() {
    virtual_cf::Stage stage = virtual_cf::Stage::kIdle;
    firmware.With([&](const virtual_cf::VirtualCrazyflie& v) { stage = v.stage(); });
    return stage;
  }

  dds::Participant participant;
  virtual_cf::VirtualCrazyflieServer firmware;
  dds::Topic<sblimp_VelocitySetpoint> setpoint_topic;
  dds::Topic<sblimp_VehicleStatus> status_topic;
  dds::Topic<sblimp_EmergencyStop> estop_topic;
  dds::Publisher vehicle_pub, swarm_pub;
  dds::Writer<sblimp_VelocitySetpoint> setpoints;
  dds::Writer<sblimp_VehicleStatus> statuses;
  dds::Writer<sblimp_EmergencyStop> estops;
  std::unique_ptr<BridgeNode> node;
  std::atomic<bool> stop{false};
  std::atomic<std::int64_t> sim_ns{0};  // the firmware's time, advanced by the clock thread
  BridgeRunSummary summary;
  std::thread runner, clock;
};

TEST(BridgeNode, ForwardsSetpointsAndRefusesNonFiniteOnes) {
  Rig rig(0);
  ASSERT_TRUE(rig.firmware.ok()) << rig.firmware.error();
  ASSERT_TRUE(rig.Connected());
  std::this_thread::sleep_for(300ms);  // discovery of the test's writers
  for (int i = 0; i < 20; ++i) {
    rig.Setpoint(0.05);
    std::this_thread::sleep_for(10ms);
  }
  EXPECT_TRUE(Eventually([&] { return rig.Stage() == virtual_cf::Stage::kFlying; }));
  rig.Setpoint(NAN);
  std::this_thread::sleep_for(50ms);
  const BridgeRunSummary s = rig.Finish();
  ASSERT_EQ(s.vehicles.size(), 1u);
  EXPECT_GE(s.vehicles[0].setpoints_forwarded, 15u);
  EXPECT_EQ(s.vehicles[0].setpoints_rejected, 1u);
  EXPECT_EQ(s.vehicles[0].protocol_version, 12);
  EXPECT_GT(s.vehicles[0].imu, 0u) << "no IMU log records came back";
  EXPECT_GT(s.latency_count, 0u);
}

TEST(BridgeNode, AnIdleAgentGetsStopNotItsSetpoints) {
  Rig rig(1);
  ASSERT_TRUE(rig.Connected());
  std::this_thread::sleep_for(300ms);
  rig.Supervisor(sblimp_SUPERVISOR_STATE_IDLE);
  std::this_thread::sleep_for(50ms);
  for (int i = 0; i < 10; ++i) {
    rig.Setpoint(0.05);
    std::this_thread::sleep_for(10ms);
  }
  EXPECT_TRUE(Eventually([&] { return rig.Stage() == virtual_cf::Stage::kStopped; }));
  rig.Supervisor(sblimp_SUPERVISOR_STATE_FLYING);
  std::this_thread::sleep_for(50ms);
  for (int i = 0; i < 10; ++i) {
    rig.Setpoint(0.05);
    std::this_thread::sleep_for(10ms);
  }
  EXPECT_TRUE(Eventually([&] { return rig.Stage() == virtual_cf::Stage::kFlying; }));
  const BridgeRunSummary s = rig.Finish();
  EXPECT_GE(s.vehicles[0].stops, 5u);
}

TEST(BridgeNode, SwarmEmergencyStopLatchesTheFirmware) {
  Rig rig(2);
  ASSERT_TRUE(rig.Connected());
  std::this_thread::sleep_for(300ms);
  rig.Setpoint(0.05);
  EXPECT_TRUE(Eventually([&] { return rig.Stage() == virtual_cf::Stage::kFlying; }));
  sblimp_EmergencyStop e{};
  e.engaged = true;
  rig.estops.write(e);
  EXPECT_TRUE(Eventually([&] { return rig.Stage() == virtual_cf::Stage::kEmergencyStop; }));
  for (int i = 0; i < 10; ++i) {  // setpoints are not forwarded while engaged
    rig.Setpoint(0.05);
    std::this_thread::sleep_for(10ms);
  }
  EXPECT_EQ(rig.Stage(), virtual_cf::Stage::kEmergencyStop);
  const BridgeRunSummary s = rig.Finish();
  EXPECT_GE(s.vehicles[0].emergency_stops, 1u);
  EXPECT_LE(s.vehicles[0].setpoints_forwarded, 1u);
}

// Another participant's setpoints and statuses for the vehicle are refused
// while its agent lives: they never fly it and never stop it.
TEST(BridgeNode, OnlyTheVehiclesAgentFliesIt) {
  constexpr int kOffset = -44;  // domain 111: 150..169 are taken
  Rig rig(kOffset);
  ASSERT_TRUE(rig.Connected());
  std::this_thread::sleep_for(300ms);
  dds::Participant stranger(static_cast<dds_domainid_t>(Domain(kOffset)));
  dds::Topic<sblimp_VelocitySetpoint> setpoint_topic(stranger);
  dds::Topic<sblimp_VehicleStatus> status_topic(stranger);
  dds::Publisher pub(stranger, dds::VehiclePartition(1));
  dds::Writer<sblimp_VelocitySetpoint> setpoints(
      pub, setpoint_topic, dds::TopicQos<sblimp_VelocitySetpoint>(dds::RunMode::kRealtime));
  dds::Writer<sblimp_VehicleStatus> statuses(
      pub, status_topic, dds::TopicQos<sblimp_VehicleStatus>(dds::RunMode::kRealtime));
  ASSERT_TRUE(Eventually([&] { return setpoints.matched_readers() > 0 && statuses.matched_readers() > 0; }));
  std::this_thread::sleep_for(300ms);
  for (int i = 0; i < 20; ++i) {
    sblimp_VelocitySetpoint s{};
    s.vehicle_id = 1;
    s.v_WB_W.x = 0.05;
    setpoints.write(s);
    sblimp_VehicleStatus st{};
    st.vehicle_id = 1;
    st.state = sblimp_SUPERVISOR_STATE_FLYING;
    statuses.write(st);
    std::this_thread::sleep_for(10ms);
  }
  std::this_thread::sleep_for(200ms);
  EXPECT_NE(rig.Stage(), virtual_cf::Stage::kFlying) << "a stranger's setpoints flew it";
  // Out of range from its own agent: refused too (10 m/s is the most).
  rig.Setpoint(50.0);
  std::this_thread::sleep_for(100ms);
  EXPECT_NE(rig.Stage(), virtual_cf::Stage::kFlying) << "a 50 m/s setpoint flew it";
  rig.Setpoint(0.05);
  EXPECT_TRUE(Eventually([&] { return rig.Stage() == virtual_cf::Stage::kFlying; }));
  const BridgeRunSummary s = rig.Finish();
  EXPECT_GE(s.vehicles[0].foreign_inputs, 40u);
  EXPECT_GE(s.vehicles[0].setpoints_rejected, 1u);
}

// cflib's close_link sends a stop setpoint before it closes; so does the
// bridge when its run ends (SIGINT and SIGTERM end it the same way).
TEST(BridgeNode, TheEndOfARunStopsTheMotors) {
  Rig rig(5);
  ASSERT_TRUE(rig.Connected());
  std::this_thread::sleep_for(300ms);
  bool flying = false;
  for (int i = 0; i < 200 && !flying; ++i) {  // keep the agent alive until it flies
    rig.Setpoint(0.05);
    std::this_thread::sleep_for(10ms);
    flying = rig.Stage() == virtual_cf::Stage::kFlying;
  }
  ASSERT_TRUE(flying);
  rig.Setpoint(0.05);
  const BridgeRunSummary s = rig.Finish();
  EXPECT_EQ(s.vehicles[0].exit_stops, 1u);
  // The clock thread is gone: step the firmware here, 10 ms at a time, for
  // less than its 500 ms setpoint watchdog, so only the stop can stop it.
  bool stopped = false;
  for (int i = 0; i < 20 && !stopped; ++i) {
    rig.firmware.Step(rig.sim_ns += 10'000'000);
    stopped = rig.Stage() == virtual_cf::Stage::kStopped;
  }
  EXPECT_TRUE(stopped);
}

// The agent gone: its last setpoint is re-sent for setpoint_valid_ms, then
// a stop goes out at once instead of waiting for the firmware's watchdog.
TEST(BridgeNode, AnAgentGoneSilentGetsAStop) {
  Rig rig(6);
  ASSERT_TRUE(rig.Connected());
  std::this_thread::sleep_for(300ms);
  bool flying = false;
  for (int i = 0; i < 200 && !flying; ++i) {
    rig.Setpoint(0.05);
    std::this_thread::sleep_for(10ms);
    flying = rig.Stage() == virtual_cf::Stage::kFlying;
  }
  ASSERT_TRUE(flying);
  EXPECT_TRUE(Eventually([&] { return rig.Stage() == virtual_cf::Stage::kStopped; }));
  const BridgeRunSummary s = rig.Finish();
  // One at connect (no agent yet), one when it fell silent.
  EXPECT_GE(s.vehicles[0].silence_stops, 2u);
}

TEST(BridgeNode, ReconnectsWhenTheCrazyflieComesBack) {
  dds::Participant participant(static_cast<dds_domainid_t>(Domain(3)));
  auto firmware = std::make_unique<virtual_cf::VirtualCrazyflieServer>(link::UdpUri{"127.0.0.1", 0});
  ASSERT_TRUE(firmware->ok()) << firmware->error();
  const std::uint16_t port = firmware->port();
  BridgeOptions o;
  BridgeVehicle v;
  v.id = 1;
  v.uri = link::UdpUri{"127.0.0.1", port};
  o.vehicles = {v};
  o.connection.toc_cache = false;
  o.connection.reconnect_backoff_ms = 100;
  BridgeNode node(participant, o);
  std::atomic<bool> stop{false};
  BridgeRunSummary summary;
  std::thread runner([&] { summary = node.Run(stop); });
  auto state = [&] { return node.VehicleStatus(0).state; };
  EXPECT_TRUE(Eventually([&] { return state() == connection::State::kConnected; }));
  firmware.reset();  // the Crazyflie goes silent (power off, out of range)
  EXPECT_TRUE(Eventually([&] { return state() != connection::State::kConnected; }, 5000ms));
  firmware = std::make_unique<virtual_cf::VirtualCrazyflieServer>(link::UdpUri{"127.0.0.1", port});
  ASSERT_TRUE(firmware->ok()) << firmware->error();
  EXPECT_TRUE(Eventually([&] { return state() == connection::State::kConnected; }, 10000ms));
  stop.store(true);
  runner.join();
  ASSERT_EQ(summary.vehicles.size(), 1u);
  EXPECT_EQ(summary.vehicles[0].connects, 2u);
  EXPECT_EQ(summary.vehicles[0].reconnects, 1u);
  // No agent at all: each link (the first, the regained one) got a stop at once.
  EXPECT_GE(summary.vehicles[0].silence_stops, 2u);
}

TEST(BridgeNode, HardwareVehiclesComeFromTheSwarmFile) {
  const config::SwarmConfig swarm = config::ParseSwarmConfig(
      "world: w.yaml\ngeofence: {min_W_m: [-1, -1, 0], max_W_m: [1, 1, 2]}\nvehicles:\n"
      "  - {id: 1, start: {p_W_m: [0, 0, 1]}}\n"
      "  - {id: 2, start: {p_W_m: [0, 0, 1]}, hardware: {uri: radio://0/80/2M/E7E7E7E702}}\n"
      "  - {id: 3, start: {p_W_m: [0, 0, 1]}, hardware: {uri: udp://127.0.0.1:19853, setpoint: full_state}}\n",
      "s.yaml", "/d");
  const auto all = HardwareVehicles(swarm, {});
  ASSERT_EQ(all.size(), 2u);
  EXPECT_EQ(all[0].id, 2);
  EXPECT_TRUE(std::holds_alternative<link::RadioUri>(all[0].uri));
  EXPECT_EQ(all[1].hardware.setpoint, config::HardwareLink::Setpoint::kFullState);
  EXPECT_EQ(HardwareVehicles(swarm, {3}).size(), 1u);
  EXPECT_THROW(HardwareVehicles(swarm, {1}), config::ConfigError);  // simulated, not hardware
  EXPECT_THROW(HardwareVehicles(swarm, {9}), config::ConfigError);
  BridgeOptions o;
  EXPECT_THROW(o.Validate(), std::invalid_argument);  // no vehicles
  o.vehicles = all;
  o.setpoint_valid_ms = 600;  // past the firmware's 500 ms watchdog
  EXPECT_THROW(o.Validate(), std::invalid_argument);
}

}  // namespace
}  // namespace sblimp::bridge
