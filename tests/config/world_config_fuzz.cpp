// libFuzzer target for the world file loader (physics::ParseWorldConfig).
//
// Input: the bytes of a world file. Properties beyond "no crash, no hang,
// no out-of-bounds read" (ASan/UBSan catch those):
//   - the loader either returns or throws ConfigError naming the source
//     ("fuzz.yaml:..."); nothing else escapes;
//   - a loaded world holds the loader's own promises: rates in range that
//     divide, every obstacle, sensor, watchdog and wind spec valid, finite
//     numbers, a place in the file for every obstacle;
//   - the simulation accepts it: Simulation builds its Bullet world,
//     sensors and wind from it without throwing.
// Built with libFuzzer by tests/config/fuzz (CI runs it for a bounded time)
// and, with a replay main, as the config_world_fuzz_replay unit test.

#include <cstddef>
#include <cstdint>
#include <string>

#include "config_fuzz.h"
#include "sblimp/physics/simulation.h"
#include "sblimp/physics/world_config.h"

namespace {

using namespace sblimp;
using fuzz::FiniteIn;
using fuzz::Require;

void CheckLoaded(const physics::WorldConfig& c) {
  Require(FiniteIn(c.physics_hz, 100, 10000), "physics_hz in range");
  Require(FiniteIn(c.control_hz, 1, c.physics_hz), "control_hz in range");
  Require(c.physics_step_ns() > 0 && c.steps_per_tick() >= 1, "step and ticks");
  Require(std::abs(static_cast<double>(c.steps_per_tick()) * c.control_hz - c.physics_hz) <
              1e-6 * c.physics_hz,
          "control_hz divides physics_hz");
  for (const auto& p : c.planes) Require(static_cast<bool>(p.Validate()), "plane valid");
  for (const auto& b : c.boxes) {
    Require(static_cast<bool>(b.Validate()), "box valid");
    Require(FiniteIn(b.half_extents_m, 1e-3, 1e4), "half extents positive");
  }
  for (const auto& cy : c.cylinders) Require(static_cast<bool>(cy.Validate()), "cylinder valid");
  for (const auto& w : c.windows) Require(static_cast<bool>(w.Validate()), "window valid");
  Require(c.obstacle_where.size() ==
              c.planes.size() + c.boxes.size() + c.cylinders.size() + c.windows.size(),
          "a place for every obstacle");
  for (const auto& at : c.obstacle_where)
    Require(at.rfind("fuzz.yaml:", 0) == 0, "place names the file");
  if (c.has_room)
    Require(FiniteIn(c.room_min_W_m, -1e4, 1e4) && FiniteIn(c.room_max_W_m, -1e4, 1e4) &&
                (c.room_min_W_m.array() < c.room_max_W_m.array()).all(),
            "room finite, min < max");
  Require(static_cast<bool>(c.wind.Validate()), "wind valid");
  Require(FiniteIn(c.wind.gust_sigma_W_mps, 0, 20), "gust spread never negative");
  Require(static_cast<bool>(c.mocap.Validate()), "mocap valid");
  Require(static_cast<bool>(c.imu.Validate()), "imu valid");
  Require(static_cast<bool>(c.watchdog.Validate()), "watchdog valid");
  Require(c.mocap.position_noise_m >= 0 && c.imu.gyro_noise_radps >= 0 &&
              c.imu.accel_noise_mps2 >= 0 && c.imu.gyro_bias_walk_radps_per_sqrts >= 0,
          "noise densities never negative");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  const int loaded = fuzz::LoadOrRefuse("fuzz.yaml", [&] {
    const physics::WorldConfig c = physics::ParseWorldConfig(text, "fuzz.yaml");
    CheckLoaded(c);
    try {
      const physics::Simulation sim(c, {}, c.seed);
      Require(sim.num_vehicles() == 0, "an empty simulation");
    } catch (const std::exception& e) {
      fuzz::Fail("the simulation refuses a world the loader accepted:", e.what());
    }
  });
  (loaded ? fuzz::counts().accepted : fuzz::counts().refused)++;
  return 0;
}
