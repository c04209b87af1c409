// The swarm checked against its world: every shipped swarm fits its world,
// and each way a start can be wrong (outside the room, outside the
// geofence, below the floor, inside a box or a pillar, overlapping another
// blimp) is refused at the vehicle's start, "FILE:LINE:COLUMN: key: why".
#include "sblimp/physics/swarm_check.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

namespace sblimp::physics {
namespace {

namespace fs = std::filesystem;
const std::string kSource = SBLIMP_SOURCE_DIR;

// A room 10 m x 8 m x 3 m with a box and a pillar in it.
const char* kWorld =
    "name: t\n"
    "room: {min_W_m: [-5, -4, 0], max_W_m: [5, 4, 3]}\n"
    "obstacles:\n"
    "  - floor: {z_m: 0, material: {restitution: 0.5, friction: 0.5}}\n"
    "  - ceiling: {z_m: 3, material: {restitution: 0.5, friction: 0.5}}\n"
    "  - box: {center_W_m: [2, 2, 1], half_extents_m: [0.5, 0.5, 1],\n"
    "          material: {restitution: 0.5, friction: 0.5}}\n"
    "  - cylinder: {center_W_m: [-2, -2, 1.5], radius_m: 0.1, half_height_m: 1.5,\n"
    "               material: {restitution: 0.5, friction: 0.5}}\n";

// Two vehicles: vehicle 1 at a good start, vehicle 2 at `start` (line 6).
config::SwarmConfig Swarm(const std::string& start) {
  return config::ParseSwarmConfig(
      "world: w.yaml\n"
      "geofence: {min_W_m: [-4.5, -3.5, 0.3], max_W_m: [4.5, 3.5, 2.7]}\n"
      "vehicles:\n"
      "  - id: 1\n"
      "    start: {p_W_m: [0, 0, 1.2]}\n"
      "  - {id: 2, start: {p_W_m: " +
          start + "}}\n",
      "s.yaml", ".");
}

std::string Problems(const std::string& start) {
  const WorldConfig world = ParseWorldConfig(kWorld, "w.yaml");
  std::string text;
  for (const std::string& p : SwarmWorldProblems(Swarm(start), world)) text += p + "\n";
  return text;
}

TEST(SwarmCheck, EveryShippedSwarmFitsItsWorld) {
  int checked = 0;
  for (const char* dir :
       {"deploy/swarms", "tests/scenarios", "tests/bridge/node", "tests/bridge/natnet/swarms"}) {
    for (const auto& entry : fs::directory_iterator(kSource + "/" + dir)) {
      if (entry.path().extension() != ".yaml") continue;
      config::SwarmConfig swarm;
      try {
        swarm = config::LoadSwarmConfig(entry.path().string());
      } catch (const config::ConfigError& e) {
        // The one deliberately broken file (tests/bridge/node/broken.yaml).
        EXPECT_EQ(entry.path().filename().string(), "broken.yaml") << e.what();
        continue;
      }
      SCOPED_TRACE(entry.path().string());
      EXPECT_NO_THROW(CheckSwarmAgainstWorld(swarm, LoadWorldConfig(swarm.world_path)));
      ++checked;
    }
  }
  EXPECT_GE(checked, 15);
}

TEST(SwarmCheck, AGoodStartHasNoProblem) { EXPECT_EQ(Problems("[1, -1, 1.5]"), ""); }

TEST(SwarmCheck, AStartOutsideTheRoomIsRefused) {
  const std::string p = Problems("[9999, 0, 1]");
  EXPECT_NE(p.find("s.yaml:6:28: vehicles[1].start.p_W_m: x = 9999 m is outside [-5, 5] m: "
                   "outside the room of world t"),
            std::string::npos)
      << p;
}

TEST(SwarmCheck, AStartOutsideTheGeofenceIsRefused) {
  // Inside the room, outside the fence.
  const std::string p = Problems("[4.8, 0, 1]");
  EXPECT_NE(p.find("s.yaml:6:28: vehicles[1].start.p_W_m: x = 4.8 m is outside [-4.5, 4.5] m: "
                   "outside the geofence"),
            std::string::npos)
      << p;
  EXPECT_EQ(p.find("room"), std::string::npos) << p;
}

TEST(SwarmCheck, AStartBelowTheFloorIsRefused) {
  const std::string p = Problems("[1, 0, -0.5]");
  EXPECT_NE(p.find("vehicles[1].start.p_W_m: z = -0.5 m is at or below the floor at z = 0 m "
                   "(w.yaml:4:5: obstacles[0].floor)"),
            std::string::npos)
      << p;
}

TEST(SwarmCheck, AGondolaInTheFloorIsRefused) {
  // The COM 0.02 m above the floor (below the geofence too): the point is
  // clear of the floor, the Crazyflie hanging 0.0275 m below it is not.
  const std::string p = Problems("[1, 0, 0.02]");
  EXPECT_NE(p.find("vehicles[1].start.p_W_m: its gondola (0.13 m across, 0.035 m tall, centred "
                   "-0.01 m above the start) is not clear of w.yaml:4:5: obstacles[0].floor"),
            std::string::npos)
      << p;
  EXPECT_EQ(p.find("at or below the floor"), std::string::npos) << p;
}

TEST(SwarmCheck, AStartInsideABoxIsRefused) {
  const std::string p = Problems("[2, 2, 1]");
  EXPECT_NE(p.find("s.yaml:6:28: vehicles[1].start.p_W_m: its balloon (semi-axes 0.4 x 0.4 x "
                   "0.19 m, 0.35 m above the start) is not clear of w.yaml:6:5: obstacles[2].box"),
            std::string::npos)
      << p;
}

TEST(SwarmCheck, AStartInsideAPillarIsRefused) {
  const std::string p = Problems("[-2, -2, 1]");
  EXPECT_NE(p.find("is not clear of w.yaml:8:5: obstacles[3].cylinder"), std::string::npos) << p;
}

TEST(SwarmCheck, ShapesNotPointsAreChecked) {
  // The balloon (0.4 m semi-axis) reaches the pillar (0.1 m radius) from
  // 0.45 m away, though the start point is clear of it...
  EXPECT_NE(Problems("[-1.55, -2, 1]").find("obstacles[3].cylinder"), std::string::npos);
  // ...and not from 0.6 m.
  EXPECT_EQ(Problems("[-1.4, -2, 1]"), "");
}

TEST(SwarmCheck, TwoBlimpsOverlappingAreRefusedAtTheSecond) {
  const std::string same = Problems("[0, 0, 1.2]");
  EXPECT_NE(same.find("s.yaml:6:28: vehicles[1].start.p_W_m: its balloon (semi-axes 0.4 x 0.4 x "
                      "0.19 m, 0.35 m above the start) is not clear of vehicle 1's balloon "
                      "(vehicles[0].start.p_W_m, line 5)"),
            std::string::npos)
      << same;
  // 0.7 m apart: the balloons' 0.4 m semi-axes still overlap; 0.9 m apart they do not.
  EXPECT_NE(Problems("[0.7, 0, 1.2]").find("vehicle 1's"), std::string::npos);
  EXPECT_EQ(Problems("[0.9, 0, 1.2]"), "");
  // Stacked: 0.19 m semi-axes overlap at 0.3 m. The upper one's gondola
  // (its bottom 0.0275 m below its COM) hangs into the lower one's balloon
  // (its top 0.54 m above its COM) until 0.5675 m apart.
  EXPECT_NE(Problems("[0, 0, 1.5]").find("vehicle 1's"), std::string::npos);
  const std::string stacked = Problems("[0, 0, 1.65]");
  EXPECT_NE(stacked.find("vehicles[1].start.p_W_m: its gondola (0.13 m across, 0.035 m tall, "
                         "centred -0.01 m above the start) is not clear of vehicle 1's balloon"),
            std::string::npos)
      << stacked;
  EXPECT_EQ(Problems("[0, 0, 1.78]"), "");
}

TEST(SwarmCheck, TheShapeIsTheVehiclesOwn) {
  // A bigger balloon (1 m semi-axes) on vehicle 2 reaches vehicle 1 from 1.3 m.
  const WorldConfig world = ParseWorldConfig(kWorld, "w.yaml");
  const config::SwarmConfig swarm = config::ParseSwarmConfig(
      "world: w.yaml\n"
      "geofence: {min_W_m: [-4.5, -3.5, 0.3], max_W_m: [4.5, 3.5, 2.7]}\n"
      "vehicles:\n"
      "  - {id: 1, start: {p_W_m: [0, 0, 1.2]}}\n"
      "  - id: 2\n"
      "    params: {balloon: {semi_axis_x_m: 1, semi_axis_y_m: 1}}\n"
      "    start: {p_W_m: [1.3, 0, 1.2]}\n",
      "s.yaml", ".");
  const auto problems = SwarmWorldProblems(swarm, world);
  ASSERT_EQ(problems.size(), 1u);
  EXPECT_NE(problems[0].find("s.yaml:7:20: vehicles[1].start.p_W_m: its balloon (semi-axes 1 x 1"),
            std::string::npos)
      << problems[0];
}

TEST(SwarmCheck, CheckThrowsEveryProblemFirstFirst) {
  const WorldConfig world = ParseWorldConfig(kWorld, "w.yaml");
  try {
    CheckSwarmAgainstWorld(Swarm("[9999, 0, -1]"), world);
    FAIL() << "accepted";
  } catch (const config::ConfigError& e) {
    const std::string text = e.what();
    EXPECT_EQ(text.rfind("s.yaml:6:28: vehicles[1].start.p_W_m: x = 9999 m is outside", 0), 0u)
        << text;
    EXPECT_NE(text.find("\ns.yaml:6:28: vehicles[1].start.p_W_m: x = 9999 m is outside [-4.5"),
              std::string::npos)
        << text;
    EXPECT_NE(text.find("below the floor"), std::string::npos) << text;
  }
}

}  // namespace
}  // namespace sblimp::physics
