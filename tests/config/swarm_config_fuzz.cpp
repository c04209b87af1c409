// libFuzzer target for the swarm file loader (config::ParseSwarmConfig) and
// the swarm-against-world check (physics::CheckSwarmAgainstWorld).
//
// Input: the bytes of a swarm file. Properties beyond "no crash, no hang,
// no out-of-bounds read" (ASan/UBSan catch those):
//   - the loader either returns or throws ConfigError naming the source
//     ("fuzz.yaml:..."); nothing else escapes;
//   - a loaded swarm holds the loader's own promises: finite numbers in
//     their ranges, valid parameters and missions, unique ids, a start
//     whose line is known;
//   - loading the same bytes again gives the same swarm;
//   - checking it against a fixed room (every shape placed in a Bullet
//     world) returns or throws ConfigError, nothing else.
// Built with libFuzzer by tests/config/fuzz (CI runs it for a bounded time)
// and, with a replay main, as the config_swarm_fuzz_replay unit test.

#include <cstddef>
#include <cstdint>
#include <set>
#include <string>
#include <variant>

#include "config_fuzz.h"
#include "sblimp/config/swarm_config.h"
#include "sblimp/physics/swarm_check.h"

namespace {

using namespace sblimp;
using fuzz::FiniteIn;
using fuzz::Require;

// A room with one obstacle of each kind, placed clear of the shipped
// swarms' starts (so the seeds reach the check's end, not its first refusal).
const physics::WorldConfig& Room() {
  static const physics::WorldConfig room = physics::ParseWorldConfig(
      "name: room\n"
      "room: {min_W_m: [-5, -4, 0], max_W_m: [5, 4, 3]}\n"
      "obstacles:\n"
      "  - floor: {z_m: 0, material: {restitution: 0.6, friction: 0.7}}\n"
      "  - ceiling: {z_m: 3, material: {restitution: 0.6, friction: 0.7}}\n"
      "  - box: {center_W_m: [-4, 3, 1], half_extents_m: [0.3, 0.3, 1], material: {restitution: "
      "0.5, friction: 0.5}}\n"
      "  - cylinder: {center_W_m: [4.5, 3, 1.5], radius_m: 0.1, half_height_m: 1.5, material: "
      "{restitution: 0.5, friction: 0.5}}\n"
      "  - window: {center_W_m: [0, 3, 1.5], width_m: 3, height_m: 3, thickness_m: 0.05, "
      "opening_width_m: 1, opening_height_m: 1, material: {restitution: 0.5, friction: 0.5}}\n",
      "room.yaml");
  return room;
}

void CheckLoaded(const config::SwarmConfig& c) {
  Require(c.source == "fuzz.yaml", "source");
  Require(!c.world_path.empty(), "world path");
  Require(FiniteIn(c.geofence_min_W_m, -1e4, 1e4) && FiniteIn(c.geofence_max_W_m, -1e4, 1e4),
          "geofence finite and in range");
  Require((c.geofence_min_W_m.array() < c.geofence_max_W_m.array()).all(), "geofence min < max");
  Require(c.verdict.missed_ticks_max >= 0 && c.verdict.missed_ticks_max <= 1000000000, "verdict");
  Require(c.verdict.lost_samples_max >= 0 && c.verdict.lost_samples_max <= 1000000000, "verdict");
  Require(c.verdict.recorder_restarts_max >= 0 && c.verdict.recorder_restarts_max <= 100,
          "verdict");
  Require(!c.vehicles.empty(), "at least one vehicle");
  std::set<int> ids;
  for (const config::VehicleEntry& v : c.vehicles) {
    Require(ids.insert(v.id).second, "unique ids");
    Require(c.Find(v.id) == &v, "Find gives the entry");
    Require(FiniteIn(v.start_p_W_m, -1e4, 1e4), "start finite and in range");
    Require(FiniteIn(v.start_yaw_rad, -7, 7), "start yaw finite and in range");
    Require(v.start_line > 0 && v.start_column > 0, "start's line and column known");
    Require(sblimp::core::Validate(v.true_params).empty(), "true params valid");
    Require(sblimp::core::Validate(v.believed_params).empty(), "believed params valid");
    Require(v.land != v.mission.has_value(), "a mission or land");
    if (v.mission) Require(static_cast<bool>(sblimp::core::Validate(*v.mission)), "mission valid");
    Require(v.lift_loss_at_s == -1 || FiniteIn(v.lift_loss_at_s, 0, 1e6), "leak time");
    Require(FiniteIn(v.lift_loss_g, 0, 100), "leak mass never negative");
    const config::Expectations& x = v.expect;
    Require(!x.recovered_within_s || FiniteIn(*x.recovered_within_s, 0, 1e6), "expect time");
    Require(!x.max_excursion_m || FiniteIn(*x.max_excursion_m, 0, 100), "expect excursion");
    Require(!x.mean_error_m || FiniteIn(*x.mean_error_m, 0, 100), "expect mean error");
    Require(!x.tolerance_m || FiniteIn(*x.tolerance_m, 1e-4, 10), "expect tolerance");
    Require(!x.hold_s || FiniteIn(*x.hold_s, 0, 3600), "expect hold");
    Require(!x.contacts_min || !x.contacts_max || *x.contacts_min <= *x.contacts_max,
            "contacts_min <= contacts_max");
    const config::BelievedSensors& bs = v.believed_sensors;
    Require(FiniteIn(bs.mocap_position_noise_m, 1e-5, 1) && FiniteIn(bs.mocap_attitude_noise_deg, 1e-3, 10) &&
                FiniteIn(bs.gyro_noise_radps, 1e-5, 1) && FiniteIn(bs.accel_noise_mps2, 1e-4, 10) &&
                FiniteIn(bs.gyro_bias_walk_radps_per_sqrts, 0, 0.1),
            "believed sensors in range");
    Require(!std::holds_alternative<config::FirmwareInTheLoop>(v.kind),
            "firmware in the loop is refused at load");
    if (const auto uri = v.LinkAddress()) {
      const address::UriResult again = address::ParseUri(address::ToString(*uri));
      Require(again.ok, "hardware uri parses");
      Require(!v.IsVirtualCrazyflie() || std::holds_alternative<address::UdpUri>(*uri),
              "a virtual Crazyflie is udp");
      Require(v.hardware.controller >= -1 && v.hardware.controller <= 255, "controller");
      Require(v.hardware.rigid_body >= 1 && v.hardware.rigid_body <= 65535, "rigid body");
    }
  }
}

bool SameSwarm(const config::SwarmConfig& a, const config::SwarmConfig& b) {
  if (a.vehicles.size() != b.vehicles.size() || a.world_path != b.world_path) return false;
  for (std::size_t i = 0; i < a.vehicles.size(); ++i) {
    const auto &x = a.vehicles[i], &y = b.vehicles[i];
    if (x.id != y.id || x.start_p_W_m != y.start_p_W_m || x.start_yaw_rad != y.start_yaw_rad ||
        x.true_params.body.mass_kg != y.true_params.body.mass_kg || x.land != y.land ||
        x.kind.index() != y.kind.index() ||
        (x.LinkAddress() ? address::ToString(*x.LinkAddress()) : "") !=
            (y.LinkAddress() ? address::ToString(*y.LinkAddress()) : ""))
      return false;
  }
  return true;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  const int loaded = fuzz::LoadOrRefuse("fuzz.yaml", [&] {
    const config::SwarmConfig c = config::ParseSwarmConfig(text, "fuzz.yaml", "/fuzz");
    CheckLoaded(c);
    Require(SameSwarm(c, config::ParseSwarmConfig(text, "fuzz.yaml", "/fuzz")),
            "same bytes, same swarm");
    // The check's refusals are ConfigErrors naming the swarm file too.
    physics::CheckSwarmAgainstWorld(c, Room());
  });
  (loaded ? fuzz::counts().accepted : fuzz::counts().refused)++;
  return 0;
}
