// The swarm file: the examples load, layers merge in order, true and
// believed parameters stay apart, and every mistake names file, line, key.
#include "sblimp/config/swarm_config.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>

#include <filesystem>
#include <variant>

namespace sblimp::config {
namespace {

const std::string kDeploy = SBLIMP_DEPLOY_DIR;

TEST(SwarmConfig, ExampleSwarmsLoadAndNameExistingWorlds) {
  for (const char* file : {"empty_one.yaml", "room_demo.yaml", "window_one.yaml", "pillars_ten.yaml"}) {
    SCOPED_TRACE(file);
    const SwarmConfig c = LoadSwarmConfig(kDeploy + "/swarms/" + file);
    EXPECT_FALSE(c.vehicles.empty());
    EXPECT_TRUE(std::filesystem::exists(c.world_path)) << c.world_path;
    for (const auto& v : c.vehicles) {
      EXPECT_TRUE(core::Validate(v.true_params).empty());
      EXPECT_TRUE(v.mission.has_value() || v.land);
    }
  }
  const SwarmConfig demo = LoadSwarmConfig(kDeploy + "/swarms/room_demo.yaml");
  EXPECT_EQ(demo.vehicles.size(), 6u);
}

TEST(SwarmConfig, LayersMergeAndTrueAndBelievedStayApart) {
  const SwarmConfig c = ParseSwarmConfig(
      "world: w.yaml\n"
      "geofence: {min_W_m: [-1, -1, 0], max_W_m: [1, 1, 2]}\n"
      "all: {params: {body.mass_kg: 0.061}, restart: on-failure}\n"
      "types:\n"
      "  laden: {params: {body: {L_b_m: 0.4}}, true: {body.mass_kg: 0.063}}\n"
      "vehicles:\n"
      "  - id: 7\n"
      "    type: laden\n"
      "    believed: {gains.k_vz_Nspm: 0.5}\n"
      "    start: {p_W_m: [0, 0, 1], yaw_deg: 90}\n"
      "    lift_loss: {at_s: 30, mass_g: 2}\n"
      "  - id: 8\n"
      "    restart: never\n"
      "    start: {p_W_m: [0.5, 0, 1]}\n"
      "    mission: {land: {}}\n"
      "    hardware: {uri: radio://0/80/2M/E7E7E7E708}\n",
      "s.yaml", "/deploy/swarms");
  EXPECT_EQ(c.world_path, "/deploy/swarms/w.yaml");
  ASSERT_EQ(c.vehicles.size(), 2u);
  const VehicleEntry& a = *c.Find(7);
  EXPECT_DOUBLE_EQ(a.true_params.body.mass_kg, 0.063);     // type's true beats all's params
  EXPECT_DOUBLE_EQ(a.believed_params.body.mass_kg, 0.061);  // the agent does not know
  EXPECT_DOUBLE_EQ(a.true_params.body.L_b_m, 0.4);
  EXPECT_DOUBLE_EQ(a.believed_params.body.L_b_m, 0.4);
  EXPECT_DOUBLE_EQ(a.believed_params.gains.k_vz_Nspm, 0.5);
  EXPECT_DOUBLE_EQ(a.true_params.gains.k_vz_Nspm, core::VehicleGains{}.k_vz_Nspm);
  EXPECT_TRUE(a.restart_on_failure);
  EXPECT_NEAR(a.start_yaw_rad, core::kPi / 2, 1e-12);
  EXPECT_EQ(a.lift_loss_at_s, 30);
  EXPECT_EQ(a.lift_loss_g, 2);
  ASSERT_TRUE(a.mission);  // default: hover at the start
  EXPECT_TRUE(std::holds_alternative<core::HoverSpec>(*a.mission));
  const VehicleEntry& b = *c.Find(8);
  EXPECT_FALSE(b.restart_on_failure);
  EXPECT_TRUE(b.land);
  EXPECT_LT(b.lift_loss_at_s, 0);  // no leak
  ASSERT_TRUE(b.IsRealCrazyflie());
  EXPECT_EQ(address::ToString(*b.LinkAddress()), "radio://0/80/2M/E7E7E7E708");
  EXPECT_EQ(c.Find(9), nullptr);
}

TEST(SwarmConfig, EachMistakeNamesFileLineAndKey) {
  const std::string head = "world: w.yaml\ngeofence: {min_W_m: [-1, -1, 0], max_W_m: [1, 1, 2]}\n";
  const std::string one_vehicle = "vehicles:\n  - {id: 1, start: {p_W_m: [0, 0, 1]}}\n";
  const struct {
    const char* what;
    std::string yaml;
    const char* expect;
  } cases[] = {
      {"no world", "vehicles: []\n", "s.yaml:1:1: world: is required"},
      {"no vehicles", head, "vehicles: is required"},
      {"empty vehicles", head + "vehicles: []\n", "vehicles: must be a list of one or more"},
      {"unknown top key", head + "pilots: 3\nvehicles:\n  - {id: 1, start: {p_W_m: [0, 0, 1]}}\n",
       "s.yaml:3:1: pilots: is not a known key"},
      {"inverted fence", "world: w\ngeofence: {min_W_m: [1, 1, 1], max_W_m: [0, 2, 2]}\nvehicles: [{id: 1}]\n",
       "geofence.max_W_m: must be above min_W_m"},
      {"missing id", head + "vehicles:\n  - {start: {p_W_m: [0, 0, 1]}}\n", "vehicles[0].id: is required"},
      {"duplicate id", head + "vehicles:\n  - {id: 1, start: {p_W_m: [0, 0, 1]}}\n  - {id: 1, start: {p_W_m: [1, 0, 1]}}\n",
       "s.yaml:5:10: vehicles[1].id: is used by another vehicle"},
      {"fractional id", head + "vehicles:\n  - {id: 1.5, start: {p_W_m: [0, 0, 1]}}\n", "whole number"},
      {"unknown type", head + "vehicles:\n  - {id: 1, type: zeppelin, start: {p_W_m: [0, 0, 1]}}\n",
       "vehicles[0].type: unknown type 'zeppelin'"},
      {"unknown parameter", head + "vehicles:\n  - {id: 1, params: {body.weight: 1}, start: {p_W_m: [0, 0, 1]}}\n",
       "vehicles[0].params.body.weight: is not a vehicle parameter"},
      {"parameter out of range", head + "all: {true: {rotor.tau_motor_s: 5}}\nvehicles:\n  - {id: 1, start: {p_W_m: [0, 0, 1]}}\n",
       "all.true.rotor.tau_motor_s: = 5 is outside"},
      {"limits crossed after merging", head + "vehicles:\n  - {id: 1, params: {rotor.u_min_N: 0.2}, start: {p_W_m: [0, 0, 1]}}\n",
       "vehicles[0].true: rotor.u_max_N"},
      {"bad restart", head + "all: {restart: sometimes}\nvehicles:\n  - {id: 1, start: {p_W_m: [0, 0, 1]}}\n",
       "all.restart: must be never or on-failure"},
      {"missing start", head + "vehicles:\n  - {id: 1}\n", "vehicles[0].start: is required"},
      {"negative tolerance", head + "verdict: {missed_ticks_max: -1}\nvehicles:\n  - {id: 1, start: {p_W_m: [0, 0, 1]}}\n",
       "verdict.missed_ticks_max: = -1 is outside"},
      {"fractional tolerance", head + "verdict: {lost_samples_max: 2.5}\nvehicles:\n  - {id: 1, start: {p_W_m: [0, 0, 1]}}\n",
       "verdict.lost_samples_max: must be a whole number"},
      {"unknown tolerance", head + "verdict: {contacts_max: 1}\nvehicles:\n  - {id: 1, start: {p_W_m: [0, 0, 1]}}\n",
       "verdict.contacts_max"},
      {"bad recorder restart", head + "recorder: {restart: always}\nvehicles:\n  - {id: 1, start: {p_W_m: [0, 0, 1]}}\n",
       "recorder.restart: must be never or on-failure"},
      {"unknown mission", head + "vehicles:\n  - {id: 1, start: {p_W_m: [0, 0, 1]}, mission: {loop: {}}}\n",
       "vehicles[0].mission.loop: unknown mission"},
      {"bad mission value", head + "vehicles:\n  - {id: 1, start: {p_W_m: [0, 0, 1]}, mission: {circle: {center_W_m: [0, 0, 1], radius_m: -1, speed_mps: 0.1}}}\n",
       "vehicles[0].mission.circle.radius_m: = -1 is outside"},
      {"bad circle plane", head + "vehicles:\n  - {id: 1, start: {p_W_m: [0, 0, 1]}, mission: {circle: {center_W_m: [0, 0, 1], radius_m: 1, speed_mps: 0.1, plane: xw}}}\n",
       "mission.circle.plane: must be xy, xz or yz"},
      {"duplicate waypoints", head + "vehicles:\n  - {id: 1, start: {p_W_m: [0, 0, 1]}, mission: {waypoints: {points_W_m: [[0, 0, 1], [0, 0, 1]], cruise_speed_mps: 0.1}}}\n",
       "vehicles[0].mission.waypoints"},
      {"bad hardware uri", head + "vehicles:\n  - {id: 1, start: {p_W_m: [0, 0, 1]}, hardware: {uri: usb://0}}\n",
       "vehicles[0].hardware.uri: must be a radio:// or udp:// URI"},
      {"bad radio channel", head + "vehicles:\n  - {id: 1, start: {p_W_m: [0, 0, 1]}, hardware: {uri: radio://0/126/2M}}\n",
       "vehicles[0].hardware.uri: "},
      {"virtual radio", head + "vehicles:\n  - {id: 1, start: {p_W_m: [0, 0, 1]}, hardware: {uri: radio://0/80/2M, virtual: true}}\n",
       "vehicles[0].hardware.virtual: a virtual Crazyflie needs a udp:// uri"},
      {"firmware in the loop", head + "vehicles:\n  - {id: 1, start: {p_W_m: [0, 0, 1]}, hardware: {uri: udp://127.0.0.1:19850, virtual: firmware}}\n",
       "vehicles[0].hardware.virtual: the real firmware in the loop (virtual: firmware) is not yet supported"},
      {"bad setpoint kind", head + "vehicles:\n  - {id: 1, start: {p_W_m: [0, 0, 1]}, hardware: {uri: udp://127.0.0.1:19850, setpoint: rpyt}}\n",
       "vehicles[0].hardware.setpoint: must be velocity_world or full_state"},
      {"fractional controller", head + "vehicles:\n  - {id: 1, start: {p_W_m: [0, 0, 1]}, hardware: {uri: udp://127.0.0.1:19850, controller: 1.5}}\n",
       "vehicles[0].hardware.controller: must be a whole number"},
      {"unknown hardware key", head + "vehicles:\n  - {id: 1, start: {p_W_m: [0, 0, 1]}, hardware: {uri: udp://127.0.0.1:19850, rate_hz: 5}}\n",
       "vehicles[0].hardware.rate_hz"},
      // Strict: a key given twice is refused, not the first or last kept.
      {"world twice", head + "world: other.yaml\n" + one_vehicle,
       "s.yaml:3:1: world: is given twice (first on line 1)"},
      {"id twice", head + "vehicles:\n  - {id: 1, id: 2, start: {p_W_m: [0, 0, 1]}}\n",
       "s.yaml:4:13: vehicles[0].id: is given twice (first on line 4)"},
      {"parameter twice", head + "all: {params: {body.mass_kg: 0.06, body.mass_kg: 0.07}}\n" + one_vehicle,
       "all.params.body.mass_kg: is given twice"},
      {"negative leak", head + "vehicles:\n  - {id: 1, start: {p_W_m: [0, 0, 1]}, lift_loss: {at_s: 1, mass_g: -100}}\n",
       "vehicles[0].lift_loss.mass_g: = -100 is outside"},
      // Physical quantities that cannot be negative, refused with their range.
      {"negative mass", head + "all: {params: {body.mass_kg: -0.06}}\n" + one_vehicle,
       "s.yaml:3:30: all.params.body.mass_kg: = -0.06 is outside [0.001, 10]"},
      {"negative balloon", head + "vehicles:\n  - {id: 1, start: {p_W_m: [0, 0, 1]}, true: {balloon: {semi_axis_z_m: -0.2}}}\n",
       "vehicles[0].true.balloon.semi_axis_z_m: = -0.2 is outside [0.01, 10]"},
      {"negative motor lag", head + "vehicles:\n  - {id: 1, start: {p_W_m: [0, 0, 1]}, params: {rotor.tau_motor_s: -0.01}}\n",
       "vehicles[0].params.rotor.tau_motor_s: = -0.01 is outside [0, 1]"},
      {"negative radius", head + "vehicles:\n  - {id: 1, start: {p_W_m: [0, 0, 1]}, mission: {circle: {center_W_m: [0, 0, 1], radius_m: -1, speed_mps: 0.1}}}\n",
       "vehicles[0].mission.circle.radius_m: = -1 is outside [0.001, 100]"},
      {"negative speed", head + "vehicles:\n  - {id: 1, start: {p_W_m: [0, 0, 1]}, mission: {waypoints: {points_W_m: [[0, 0, 1]], cruise_speed_mps: -0.1}}}\n",
       "vehicles[0].mission.waypoints.cruise_speed_mps: = -0.1 is outside [0.0001, 5]"},
      {"negative leak time", head + "vehicles:\n  - {id: 1, start: {p_W_m: [0, 0, 1]}, lift_loss: {at_s: -1, mass_g: 2}}\n",
       "vehicles[0].lift_loss.at_s: = -1 is outside [0, 1e+06]"},
      {"tolerance twice", head + "verdict: {missed_ticks_max: 1, missed_ticks_max: 2}\n" + one_vehicle,
       "verdict.missed_ticks_max: is given twice"},
      // Aliases: one inside its own anchor is a cycle; aliases of aliases
      // expand exponentially. Both are refused before any loader walks them.
      {"alias inside its own anchor", head + "all: &layer {params: {body.mass_kg: *layer}}\n" + one_vehicle,
       "nests deeper than 64 levels (an alias used inside its own anchor?)"},
      {"alias bomb", head + [] {
         std::string bomb = "bomb:\n  a: &a [x, x, x, x, x, x, x, x, x, x]\n";
         for (char c = 'b'; c <= 'f'; ++c) {
           bomb += std::string("  ") + c + ": &" + c + " [";
           for (int i = 0; i < 10; ++i) bomb += std::string(i ? ", *" : "*") + char(c - 1);
           bomb += "]\n";
         }
         return bomb;
       }() + one_vehicle,
       "the file expands to more than 200000 values"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.what);
    try {
      ParseSwarmConfig(c.yaml, "s.yaml", "/d");
      ADD_FAILURE() << "accepted";
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(c.expect), std::string::npos) << e.what();
    }
  }
}

// A file that is no config (a device, a folder, a huge file) is refused
// before it is read.
TEST(StrictFiles, FilesThatAreNoConfigAreRefused) {
  const std::string head = "world: w.yaml\ngeofence: {min_W_m: [-1, -1, 0], max_W_m: [1, 1, 2]}\n";
  const std::string one = "vehicles:\n  - {id: 1, start: {p_W_m: [0, 0, 1]}}\n";
  auto refused = [](const std::string& path, const std::string& expect) {
    try {
      LoadSwarmConfig(path);
      ADD_FAILURE() << path << " accepted";
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(expect), std::string::npos) << e.what();
    }
  };
  refused("/dev/zero", "/dev/zero: is not a regular file");
  refused(::testing::TempDir(), "is not a regular file");
  refused("/no/such/swarm.yaml", "/no/such/swarm.yaml: cannot be read");
  const std::string big = ::testing::TempDir() + "sblimp_big_swarm.yaml";
  {
    std::ofstream out(big);
    out << head << one << "# " << std::string(kMaxConfigBytes, 'x') << "\n";
  }
  refused(big, "more than the 1048576 a config file may have");
  std::remove(big.c_str());
}

TEST(SwarmConfig, VerdictTolerancesAndRecorderRestart) {
  const std::string head = "world: w.yaml\ngeofence: {min_W_m: [-1, -1, 0], max_W_m: [1, 1, 2]}\n";
  const std::string one = "vehicles:\n  - {id: 1, start: {p_W_m: [0, 0, 1]}}\n";
  const SwarmConfig plain = ParseSwarmConfig(head + one, "s.yaml", "/d");
  EXPECT_EQ(plain.verdict.missed_ticks_max, 0);  // nothing tolerated by default
  EXPECT_EQ(plain.verdict.lost_samples_max, 0);
  EXPECT_EQ(plain.verdict.recorder_restarts_max, 0);
  EXPECT_TRUE(plain.recorder_restart_on_failure);
  const SwarmConfig set = ParseSwarmConfig(
      head + "recorder: {restart: never}\nverdict: {missed_ticks_max: 40, lost_samples_max: 7, "
             "recorder_restarts_max: 1}\n" + one,
      "s.yaml", "/d");
  EXPECT_EQ(set.verdict.missed_ticks_max, 40);
  EXPECT_EQ(set.verdict.lost_samples_max, 7);
  EXPECT_EQ(set.verdict.recorder_restarts_max, 1);
  EXPECT_FALSE(set.recorder_restart_on_failure);
}

TEST(SwarmConfig, BelievedSensorsDefaultToCoreAndLayerInOrder) {
  const core::EstimatorParams core_defaults;
  const BelievedSensors defaults;
  EXPECT_EQ(defaults.mocap_position_noise_m, core_defaults.mocap_position_noise_m);
  EXPECT_EQ(defaults.mocap_attitude_noise_deg, core_defaults.mocap_attitude_noise_deg);
  EXPECT_EQ(defaults.gyro_noise_radps, core_defaults.gyro_noise_radps);
  EXPECT_EQ(defaults.accel_noise_mps2, core_defaults.accel_noise_mps2);
  EXPECT_EQ(defaults.gyro_bias_walk_radps_per_sqrts, core_defaults.gyro_bias_walk_radps_per_sqrts);
  const SwarmConfig c = ParseSwarmConfig(
      "world: w.yaml\ngeofence: {min_W_m: [-1, -1, 0], max_W_m: [1, 1, 2]}\n"
      "all: {sensors: {mocap: {position_noise_m: 0.002}, imu: {gyro_noise_radps: 0.01}}}\n"
      "types: {noisy: {sensors: {imu: {gyro_noise_radps: 0.02, accel_noise_mps2: 0.1}}}}\n"
      "vehicles:\n"
      "  - {id: 1, start: {p_W_m: [0, 0, 1]}}\n"
      "  - {id: 2, type: noisy, start: {p_W_m: [0, 0, 1]},\n"
      "     sensors: {imu: {accel_noise_mps2: 0.2, gyro_bias_walk_radps_per_sqrts: 0}}}\n",
      "s.yaml", "/d");
  const BelievedSensors& one = c.Find(1)->believed_sensors;
  EXPECT_EQ(one.mocap_position_noise_m, 0.002);
  EXPECT_EQ(one.gyro_noise_radps, 0.01);
  EXPECT_EQ(one.accel_noise_mps2, defaults.accel_noise_mps2);
  const BelievedSensors& two = c.Find(2)->believed_sensors;
  EXPECT_EQ(two.mocap_position_noise_m, 0.002);  // all's
  EXPECT_EQ(two.gyro_noise_radps, 0.02);         // the type's beats all's
  EXPECT_EQ(two.accel_noise_mps2, 0.2);          // the vehicle's beats the type's
  EXPECT_EQ(two.gyro_bias_walk_radps_per_sqrts, 0.0);
  EXPECT_EQ(c.Find(2)->true_params.body.mass_kg, core::VehicleParams{}.body.mass_kg);  // sensors are believed only
  const core::EstimatorParams applied = two.ApplyTo(core_defaults);
  EXPECT_EQ(applied.accel_noise_mps2, 0.2);
  EXPECT_EQ(applied.gate_chi2, core_defaults.gate_chi2);  // the rest of the filter kept
  const std::string head = "world: w.yaml\ngeofence: {min_W_m: [-1, -1, 0], max_W_m: [1, 1, 2]}\n";
  for (const auto& [yaml, error] : std::vector<std::pair<std::string, std::string>>{
           {"all: {sensors: {imu: {gyro_noise_radps: 0}}}\n", "all.sensors.imu.gyro_noise_radps"},
           {"all: {sensors: {mocap: {position_noise_m: 2}}}\n", "all.sensors.mocap.position_noise_m"},
           {"all: {sensors: {mocap: {rate_hz: 120}}}\n", "all.sensors.mocap.rate_hz"},
           {"all: {sensors: {baro: {}}}\n", "all.sensors.baro"}}) {
    SCOPED_TRACE(yaml);
    try {
      ParseSwarmConfig(head + yaml + "vehicles:\n  - {id: 1, start: {p_W_m: [0, 0, 1]}}\n", "s.yaml", "/d");
      ADD_FAILURE() << "accepted";
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(error), std::string::npos) << e.what();
    }
  }
}

TEST(SwarmConfig, HardwareLinkDefaultsAndOverrides) {
  const std::string text =
      "world: w.yaml\ngeofence: {min_W_m: [-1, -1, 0], max_W_m: [1, 1, 2]}\nvehicles:\n"
      "  - {id: 3, start: {p_W_m: [0, 0, 1]}, hardware: {uri: radio://0/80/2M/E7E7E7E703}}\n"
      "  - id: 4\n    start: {p_W_m: [0, 0, 1]}\n"
      "    hardware: {uri: udp://127.0.0.1:19851, virtual: true, setpoint: full_state,\n"
      "               controller: 7, mocap: packed, rigid_body: 12}\n";
  const SwarmConfig c = ParseSwarmConfig(text, "s.yaml", "/d");
  const HardwareLink& radio = c.vehicles[0].hardware;
  EXPECT_FALSE(c.vehicles[0].IsVirtualCrazyflie());
  EXPECT_TRUE(c.vehicles[0].IsRealCrazyflie());
  EXPECT_EQ(radio.setpoint, HardwareLink::Setpoint::kVelocityWorld);
  EXPECT_EQ(radio.controller, -1);
  EXPECT_EQ(radio.mocap, HardwareLink::MocapRoute::kExtPose);
  EXPECT_EQ(radio.rigid_body, 3);
  const HardwareLink& sil = c.vehicles[1].hardware;
  ASSERT_TRUE(c.vehicles[1].IsVirtualCrazyflie());
  EXPECT_EQ(std::get<VirtualCrazyflie>(c.vehicles[1].kind).address.port, 19851);
  EXPECT_EQ(sil.setpoint, HardwareLink::Setpoint::kFullState);
  EXPECT_EQ(sil.controller, 7);
  EXPECT_EQ(sil.mocap, HardwareLink::MocapRoute::kPacked);
  EXPECT_EQ(sil.rigid_body, 12);
}

}  // namespace
}  // namespace sblimp::config

namespace sblimp::config {
namespace {

const std::string kHead = "world: w.yaml\ngeofence: {min_W_m: [-1, -1, 0], max_W_m: [1, 1, 2]}\n";

TEST(SwarmConfig, ExpectationsHoldForEveryVehicleAndAVehicleOverridesKeyByKey) {
  const SwarmConfig plain =
      ParseSwarmConfig(kHead + "vehicles:\n  - {id: 1, start: {p_W_m: [0, 0, 1]}}\n", "s.yaml", "/d");
  EXPECT_TRUE(plain.expect.empty());
  EXPECT_TRUE(plain.vehicles[0].expect.empty());  // nothing expected unless written

  const SwarmConfig c = ParseSwarmConfig(
      kHead +
          "expect: {recovered_within_s: 30, max_excursion_m: 0.6, contacts_min: 1, mean_error_m: 0.05,\n"
          "         tolerance_m: 0.08, hold_s: 4}\n"
          "vehicles:\n"
          "  - {id: 1, start: {p_W_m: [0, 0, 1]}}\n"
          "  - id: 2\n"
          "    start: {p_W_m: [0.5, 0, 1]}\n"
          "    expect: {contacts_min: 0, contacts_max: 0, hold_s: 0}\n",
      "s.yaml", "/d");
  EXPECT_EQ(c.expect.recovered_within_s, 30.0);
  const Expectations& one = c.Find(1)->expect;
  EXPECT_EQ(one.recovered_within_s, 30.0);
  EXPECT_EQ(one.max_excursion_m, 0.6);
  EXPECT_EQ(one.contacts_min, 1);
  EXPECT_FALSE(one.contacts_max.has_value());
  EXPECT_EQ(one.mean_error_m, 0.05);
  EXPECT_EQ(one.tolerance_m, 0.08);
  EXPECT_EQ(one.hold_s, 4.0);
  const Expectations& two = c.Find(2)->expect;
  EXPECT_EQ(two.recovered_within_s, 30.0);  // the top level's, kept
  EXPECT_EQ(two.contacts_min, 0);           // its own, key by key
  EXPECT_EQ(two.contacts_max, 0);
  EXPECT_EQ(two.tolerance_m, 0.08);
  EXPECT_EQ(two.hold_s, 0.0);
}

TEST(SwarmConfig, BadExpectationsNameFileLineAndKey) {
  const std::string one = "vehicles:\n  - {id: 1, start: {p_W_m: [0, 0, 1]}}\n";
  const struct {
    const char* what;
    std::string yaml;
    std::string expect;
  } cases[] = {
      {"unknown key", kHead + "expect: {recovered_in_s: 30}\n" + one,
       "s.yaml:3:10: expect.recovered_in_s: is not a known key"},
      {"wrong type", kHead + "expect: {max_excursion_m: far}\n" + one,
       "s.yaml:3:27: expect.max_excursion_m: 'far' is not a number"},
      {"not a mapping", kHead + "expect: 30\n" + one, "s.yaml:3:9: expect"},
      {"negative time", kHead + "expect: {recovered_within_s: -1}\n" + one,
       "expect.recovered_within_s: = -1 is outside [0, 1e+06]"},
      {"zero tolerance", kHead + "expect: {tolerance_m: 0}\n" + one,
       "expect.tolerance_m: = 0 is outside [0.0001, 10]"},
      {"hold too long", kHead + "expect: {hold_s: 4000}\n" + one, "expect.hold_s: = 4000 is outside [0, 3600]"},
      {"fractional count", kHead + "expect: {contacts_min: 1.5}\n" + one,
       "s.yaml:3:24: expect.contacts_min: must be a whole number"},
      {"negative count", kHead + "expect: {contacts_max: -1}\n" + one, "expect.contacts_max: = -1 is outside [0, 1e+09]"},
      {"min above max", kHead + "expect: {contacts_min: 3, contacts_max: 2}\n" + one,
       "s.yaml:3:9: expect.contacts_max: = 2 is below contacts_min = 3"},
      {"min above max after the override",
       kHead + "expect: {contacts_max: 2}\nvehicles:\n  - id: 1\n    start: {p_W_m: [0, 0, 1]}\n"
               "    expect: {contacts_min: 3}\n",
       "s.yaml:7:13: vehicles[0].expect.contacts_max: = 2 is below contacts_min = 3"},
      {"vehicle's unknown key",
       kHead + "vehicles:\n  - id: 1\n    start: {p_W_m: [0, 0, 1]}\n    expect: {mean_error: 0.1}\n",
       "s.yaml:6:14: vehicles[0].expect.mean_error: "},
      {"vehicle's out of range",
       kHead + "vehicles:\n  - id: 1\n    start: {p_W_m: [0, 0, 1]}\n    expect: {mean_error_m: 101}\n",
       "vehicles[0].expect.mean_error_m: = 101 is outside [0, 100]"},
      {"given twice", kHead + "expect: {hold_s: 1, hold_s: 2}\n" + one, "expect.hold_s: is given twice"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.what);
    try {
      ParseSwarmConfig(c.yaml, "s.yaml", "/d");
      ADD_FAILURE() << "accepted";
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(c.expect), std::string::npos) << e.what();
    }
  }
}

}  // namespace
}  // namespace sblimp::config
