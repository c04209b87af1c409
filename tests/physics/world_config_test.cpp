// The world file: the example worlds load and build a World; every kind of
// mistake is an error that names file, line and key.
#include "sblimp/physics/world_config.h"

#include <gtest/gtest.h>

#include <string>

namespace sblimp::physics {
namespace {

const std::string kWorlds = SBLIMP_WORLDS_DIR;

TEST(WorldConfig, ExampleWorldsLoadAndBuild) {
  const struct {
    const char* file;
    std::size_t planes, boxes, cylinders, windows;
  } examples[] = {
      {"empty.yaml", 0, 0, 0, 0},
      {"room.yaml", 2, 4, 0, 0},
      {"window.yaml", 2, 0, 0, 1},
      {"pillars.yaml", 2, 4, 20, 0},
  };
  for (const auto& e : examples) {
    SCOPED_TRACE(e.file);
    const WorldConfig c = LoadWorldConfig(kWorlds + "/" + e.file);
    EXPECT_EQ(c.planes.size(), e.planes);
    EXPECT_EQ(c.boxes.size(), e.boxes);
    EXPECT_EQ(c.cylinders.size(), e.cylinders);
    EXPECT_EQ(c.windows.size(), e.windows);
    World world;
    ASSERT_TRUE(Populate(c, &world));
    EXPECT_EQ(world.NumObstacles(), e.planes + e.boxes + e.cylinders + e.windows);
  }
}

TEST(WorldConfig, ReadsValuesAndDefaults) {
  const WorldConfig c = ParseWorldConfig(
      "name: t\n"
      "wind_W_mps: [0.1, 0, 0]\n"
      "materials: {rubber: {restitution: 0.9, friction: 1.0}}\n"
      "obstacles:\n"
      "  - floor: {z_m: 0.5, material: rubber}\n"
      "  - box: {center_W_m: [1, 2, 3], half_extents_m: [0.1, 0.2, 0.3], yaw_deg: 90,\n"
      "          material: {restitution: 0.3, friction: 0.2}}\n",
      "inline.yaml");
  EXPECT_EQ(c.name, "t");
  EXPECT_EQ(c.seed, 1u);
  EXPECT_EQ(c.physics_hz, 1000);
  EXPECT_EQ(c.control_hz, 100);
  EXPECT_EQ(c.wind.mean_W_mps, Eigen::Vector3d(0.1, 0, 0));
  ASSERT_EQ(c.planes.size(), 1u);
  EXPECT_EQ(c.planes[0].offset_m, 0.5);
  EXPECT_EQ(c.planes[0].material.restitution, 0.9);
  ASSERT_EQ(c.boxes.size(), 1u);
  EXPECT_EQ(c.boxes[0].material.friction, 0.2);
  EXPECT_NEAR((c.boxes[0].pose.q_WO * Eigen::Vector3d::UnitX()).y(), 1.0, 1e-12);
}

TEST(WorldConfig, ReadsSensorsGustsAndWatchdog) {
  const WorldConfig c = ParseWorldConfig(
      "name: t\n"
      "rates: {physics_hz: 500, control_hz: 50}\n"
      "gusts: {sigma_W_mps: [0.1, 0.2, 0], correlation_s: 3, step_ms: 20}\n"
      "sensors:\n"
      "  mocap: {rate_hz: 100, latency_ms: 12.5, dropout_probability: 0.01}\n"
      "  imu: {profile: radio, gyro_noise_radps: 0.004}\n"
      "watchdog: {level_after_ms: 400, stop_after_ms: 1500}\n",
      "inline.yaml");
  EXPECT_EQ(c.physics_step_ns(), 2'000'000);
  EXPECT_EQ(c.steps_per_tick(), 10);
  EXPECT_EQ(c.wind.gust_sigma_W_mps, Eigen::Vector3d(0.1, 0.2, 0));
  EXPECT_EQ(c.wind.gust_correlation_s, 3);
  EXPECT_EQ(c.wind.step_ns, 20'000'000);
  EXPECT_EQ(c.mocap.rate_hz, 100);
  EXPECT_EQ(c.mocap.latency_ns, 12'500'000);
  EXPECT_EQ(c.mocap.position_noise_m, MocapParams{}.position_noise_m);  // default kept
  EXPECT_EQ(c.imu.rate_hz, ImuParams::Radio().rate_hz);                 // the profile
  EXPECT_EQ(c.imu.gyro_noise_radps, 0.004);                             // then the override
  EXPECT_EQ(c.watchdog.level_after_ns, 400'000'000);
  EXPECT_EQ(c.watchdog.stop_after_ns, 1'500'000'000);
  const WorldConfig d = ParseWorldConfig("name: t\n", "inline.yaml");
  EXPECT_EQ(d.imu.rate_hz, ImuParams{}.rate_hz);
  EXPECT_EQ(d.watchdog.stop_after_ns, core::WatchdogParams{}.stop_after_ns);
}

TEST(WorldConfig, EachMistakeNamesFileLineAndKey) {
  const struct {
    const char* what;
    const char* yaml;
    const char* expect;  // must appear in the message
  } cases[] = {
      {"empty file", "", "empty world file"},
      {"not a mapping", "- 1\n- 2\n", "must be a mapping"},
      {"broken syntax", "name: [t\n", "w.yaml:"},
      {"missing name", "seed: 3\n", "w.yaml:1:1: name: is required"},
      {"unknown top key", "name: t\ngravity: 9.81\n", "w.yaml:2:1: gravity: is not a known key"},
      {"wrong type", "name: t\nseed: lots\n", "w.yaml:2:7: seed: 'lots' is not a number"},
      {"out of range", "name: t\nrates: {physics_hz: 5}\n", "rates.physics_hz: = 5 is outside"},
      {"rates do not divide", "name: t\nrates: {physics_hz: 1000, control_hz: 300}\n",
       "rates.control_hz: must divide physics_hz"},
      {"bad vector", "name: t\nwind_W_mps: [1, 2]\n", "wind_W_mps: must be a list of 3 numbers"},
      {"unknown obstacle", "name: t\nobstacles:\n  - tree: {height_m: 3}\n",
       "w.yaml:3:5: obstacles[0].tree: unknown obstacle"},
      {"unknown obstacle key", "name: t\nobstacles:\n  - floor: {z_m: 0, colour: red, material: {restitution: 1, friction: 1}}\n",
       "obstacles[0].floor.colour: is not a known key"},
      {"missing obstacle key", "name: t\nobstacles:\n  - cylinder: {center_W_m: [0, 0, 1], radius_m: 0.1, material: {restitution: 1, friction: 1}}\n",
       "obstacles[0].cylinder.half_height_m: is required"},
      {"unknown material", "name: t\nobstacles:\n  - floor: {z_m: 0, material: marble}\n",
       "obstacles[0].floor.material: unknown material 'marble'"},
      {"restitution above 1", "name: t\nmaterials: {glass: {restitution: 1.5, friction: 0.1}}\n",
       "materials.glass.restitution: = 1.5 is outside [0, 1]"},
      {"opening too big", "name: t\nobstacles:\n  - window: {center_W_m: [0, 0, 1], width_m: 1, height_m: 1, thickness_m: 0.1, opening_width_m: 2, opening_height_m: 0.5, material: {restitution: 1, friction: 1}}\n",
       "obstacles[0].window"},
      {"physics step not whole ns", "name: t\nrates: {physics_hz: 240, control_hz: 120}\n",
       "rates.physics_hz: must give a whole number of ns"},
      {"unknown sensor", "name: t\nsensors: {lidar: {rate_hz: 10}}\n", "sensors.lidar: is not a known key"},
      {"unknown imu profile", "name: t\nsensors: {imu: {profile: fast}}\n", "sensors.imu.profile"},
      {"latency beyond the ring", "name: t\nsensors: {mocap: {latency_ms: 900}}\n",
       "sensors.mocap.latency_ms: latency x rate exceeds"},
      {"watchdog out of order", "name: t\nwatchdog: {level_after_ms: 500, stop_after_ms: 400}\n",
       "watchdog.stop_after_ms"},
      {"gust without sigma", "name: t\ngusts: {correlation_s: 2}\n", "gusts.sigma_W_mps: is required"},
      // Physical quantities that cannot be negative, refused with their range.
      {"negative half extent", "name: t\nobstacles:\n  - box: {center_W_m: [0, 0, 1], half_extents_m: [1, -1, 1], material: {restitution: 1, friction: 1}}\n",
       "w.yaml:3:54: obstacles[0].box.half_extents_m[1]: = -1 is outside [0.001, 10000]"},
      {"negative radius", "name: t\nobstacles:\n  - cylinder: {center_W_m: [0, 0, 1], radius_m: -0.1, half_height_m: 1, material: {restitution: 1, friction: 1}}\n",
       "obstacles[0].cylinder.radius_m: = -0.1 is outside [0.001, 100]"},
      {"negative wall thickness", "name: t\nobstacles:\n  - window: {center_W_m: [0, 0, 1], width_m: 1, height_m: 1, thickness_m: -0.1, opening_width_m: 0.5, opening_height_m: 0.5, material: {restitution: 1, friction: 1}}\n",
       "obstacles[0].window.thickness_m: = -0.1 is outside [0.001, 10]"},
      {"negative gust spread", "name: t\ngusts: {sigma_W_mps: [0.1, 0.1, -0.1]}\n",
       "w.yaml:2:33: gusts.sigma_W_mps[2]: = -0.1 is outside [0, 20]"},
      {"negative gust correlation", "name: t\ngusts: {sigma_W_mps: [0, 0, 0], correlation_s: -2}\n",
       "gusts.correlation_s: = -2 is outside [0.001, 3600]"},
      {"negative noise density", "name: t\nsensors: {imu: {gyro_noise_radps: -0.01}}\n",
       "sensors.imu.gyro_noise_radps: = -0.01 is outside [0, 1]"},
      {"negative bias walk", "name: t\nsensors: {imu: {gyro_bias_walk_radps_per_sqrts: -1e-5}}\n",
       "sensors.imu.gyro_bias_walk_radps_per_sqrts: = -1e-5 is outside [0, 0.1]"},
      {"negative rate", "name: t\nsensors: {mocap: {rate_hz: -120}}\n",
       "sensors.mocap.rate_hz: = -120 is outside [1, 10000]"},
      {"negative latency", "name: t\nsensors: {mocap: {latency_ms: -8}}\n",
       "sensors.mocap.latency_ms: = -8 is outside [0, 1000]"},
      {"negative friction", "name: t\nmaterials: {ice: {restitution: 0.5, friction: -0.1}}\n",
       "materials.ice.friction: = -0.1 is outside [0, 10]"},
      {"room upside down", "name: t\nroom: {min_W_m: [-1, -1, 3], max_W_m: [1, 1, 0]}\n",
       "room.max_W_m: must be above min_W_m on every axis"},
      {"two kinds in one entry", "name: t\nobstacles:\n  - {floor: {z_m: 0}, ceiling: {z_m: 3}}\n",
       "obstacles[0]: must be one of"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.what);
    try {
      ParseWorldConfig(c.yaml, "w.yaml");
      ADD_FAILURE() << "accepted";
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(c.expect), std::string::npos) << e.what();
    }
  }
}

TEST(WorldConfig, AnUnreadableFileIsAnError) {
  EXPECT_THROW(LoadWorldConfig(kWorlds + "/no-such-world.yaml"), ConfigError);
}

}  // namespace
}  // namespace sblimp::physics
