// Simulation: the world, sensors, watchdog and wind stepped per control tick.
#include "sblimp/physics/simulation.h"

#include <gtest/gtest.h>

#include <cstring>
#include <string>

namespace sblimp::physics {
namespace {

WorldConfig OpenAir() {
  WorldConfig c;
  c.name = "open";
  return c;  // 1 kHz physics, 100 Hz control, default sensors, no obstacles
}

std::vector<SimBlimpSpec> Blimps(int n) {
  std::vector<SimBlimpSpec> out;
  for (int i = 0; i < n; ++i) {
    SimBlimpSpec b;
    b.id = static_cast<BlimpId>(i + 1);
    b.init.p_W_m = Eigen::Vector3d(2.0 * i, 0, 1);
    out.push_back(b);
  }
  return out;
}

TEST(Simulation, TickProducesTheSensorRatesAndTheTruthAtItsEnd) {
  Simulation sim(OpenAir(), Blimps(2), 5);
  EXPECT_EQ(sim.tick(), 0u);
  EXPECT_EQ(sim.tick_ns(), 10'000'000);
  std::int64_t imu = 0, mocap = 0;
  for (int k = 0; k < 100; ++k) {  // 1 s
    ASSERT_TRUE(sim.AdvanceTick());
    imu += static_cast<std::int64_t>(sim.outputs(0).imu.size());
    mocap += static_cast<std::int64_t>(sim.outputs(0).mocap.size());
    for (const ImuSample& s : sim.outputs(0).imu) {
      EXPECT_GT(s.deliver_ns, sim.time_ns() - sim.tick_ns());
      EXPECT_LE(s.deliver_ns, sim.time_ns());
    }
  }
  EXPECT_EQ(sim.tick(), 100u);
  EXPECT_EQ(sim.time_ns(), 1'000'000'000);
  EXPECT_EQ(imu, 500);  // 500 Hz; the t = 0 capture was tick 0's
  EXPECT_GE(mocap, 119);  // 120 Hz, 8 ms latency: the last capture may still be in flight
  EXPECT_LE(mocap, 120);
  core::RigidBodyState truth;
  ASSERT_TRUE(sim.world().GetState(1, &truth));
  EXPECT_EQ(truth.p_W_m, sim.outputs(0).truth.p_W_m);
}

// The firmware's watchdog, in sim time: a command holds for 500 ms, then
// level hover until 2 s, then the rotors lock off and stay off.
TEST(Simulation, WatchdogStagesInSimTime) {
  Simulation sim(OpenAir(), Blimps(1), 5);
  ASSERT_TRUE(sim.Command(1, Eigen::Vector4d::Constant(0.05), true));
  const double hover_N = core::LevelHoverThrust_N(sim.true_params(0));
  auto advance_to_ms = [&](std::int64_t ms) {
    while (sim.time_ns() < ms * 1'000'000) ASSERT_TRUE(sim.AdvanceTick());
  };
  advance_to_ms(490);
  EXPECT_EQ(sim.outputs(0).watchdog, core::WatchdogStage::kCommanded);
  EXPECT_NEAR(sim.outputs(0).truth.thrust_N(0), 0.05, 0.005);  // motor lag settled
  advance_to_ms(510);
  EXPECT_EQ(sim.outputs(0).watchdog, core::WatchdogStage::kLevelHover);
  advance_to_ms(1990);
  EXPECT_EQ(sim.outputs(0).watchdog, core::WatchdogStage::kLevelHover);
  EXPECT_NEAR(sim.outputs(0).truth.thrust_N(0), hover_N, 1e-4);
  advance_to_ms(2010);
  EXPECT_EQ(sim.outputs(0).watchdog, core::WatchdogStage::kLocked);
  ASSERT_TRUE(sim.Command(1, Eigen::Vector4d::Constant(0.05), true));  // refused: locked
  advance_to_ms(2500);
  EXPECT_EQ(sim.outputs(0).watchdog, core::WatchdogStage::kLocked);
  EXPECT_LT(sim.outputs(0).truth.thrust_N.maxCoeff(), 1e-6);
  EXPECT_EQ(sim.counters(0).refused_while_locked, 1);
}

TEST(Simulation, RejectsBadCommandsAndCountsThem) {
  Simulation sim(OpenAir(), Blimps(1), 5);
  EXPECT_EQ(std::string(sim.Command(9, Eigen::Vector4d::Zero(), true).field()), "vehicle_id");
  EXPECT_EQ(std::string(sim.Command(1, Eigen::Vector4d::Constant(NAN), true).field()), "thrust_N");
  EXPECT_EQ(sim.counters(0).rejected_commands, 1);
  EXPECT_EQ(sim.counters(0).commands, 0);
}

TEST(Simulation, DuplicateVehicleIsAnError) {
  auto blimps = Blimps(2);
  blimps[1].id = blimps[0].id;
  EXPECT_THROW(Simulation(OpenAir(), blimps, 1), std::invalid_argument);
}

// Same configs, seed and commands: bit-identical truth and samples, with
// gusts, noise and a collision in the run. Another seed: different noise.
TEST(Simulation, SameSeedGivesBitIdenticalRuns) {
  WorldConfig world = OpenAir();
  world.wind.gust_sigma_W_mps = Eigen::Vector3d(0.05, 0.05, 0.01);
  world.planes.push_back(PlaneSpec{});  // a floor at z = 0
  auto run = [&](std::uint64_t seed) {
    auto blimps = Blimps(2);
    blimps[0].init.v_W_mps = Eigen::Vector3d(0.5, 0, 0);  // into vehicle 2,
    blimps[1].init.p_W_m = Eigen::Vector3d(1.0, 0, 1);     // 0.2 m apart
    Simulation sim(world, blimps, seed);
    std::vector<double> trace;
    for (int k = 0; k < 600; ++k) {
      const double u = 0.01 * (k % 7);
      EXPECT_TRUE(sim.Command(1, Eigen::Vector4d(u, u, 0, 0), true));
      EXPECT_TRUE(sim.Command(2, Eigen::Vector4d(0, u, u, 0), k % 50 != 0));
      EXPECT_TRUE(sim.AdvanceTick());
      for (std::size_t i = 0; i < 2; ++i) {
        const auto& o = sim.outputs(i);
        for (int j = 0; j < 3; ++j) trace.push_back(o.truth.p_W_m(j));
        for (const auto& m : o.mocap) trace.push_back(m.p_W_m.x());
        for (const auto& s : o.imu) trace.push_back(s.accel_B_mps2.z());
      }
    }
    EXPECT_GT(sim.counters(0).contacts, 0);
    return trace;
  };
  const auto a = run(11), b = run(11), c = run(12);
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(std::memcmp(a.data(), b.data(), a.size() * sizeof(double)), 0);
  EXPECT_NE(a, c);
}

// A helium leak: the true buoyancy drops at its time, not before, and the
// blimp (rotors held) starts to sink faster.
TEST(Simulation, LiftLossChangesTheTrueBuoyancyAtItsTime) {
  auto blimps = Blimps(1);
  blimps[0].lift_loss_at_ns = 500'000'000;
  blimps[0].lift_loss_N = 0.002 * 9.81;
  Simulation sim(OpenAir(), blimps, 5);
  const double f_b = sim.true_params(0).buoyancy.f_b_N;
  while (sim.time_ns() < 500'000'000) ASSERT_TRUE(sim.AdvanceTick());
  EXPECT_EQ(sim.true_params(0).buoyancy.f_b_N, f_b);
  ASSERT_TRUE(sim.AdvanceTick());
  EXPECT_NEAR(sim.true_params(0).buoyancy.f_b_N, f_b - 0.002 * 9.81, 1e-15);
  EXPECT_EQ(sim.world().Model(1)->params().buoyancy.f_b_N, sim.true_params(0).buoyancy.f_b_N);
}

TEST(Simulation, SwarmFileGivesTheSimulatedVehicles) {
  config::SwarmConfig swarm;
  config::VehicleEntry sim_one;
  sim_one.id = 4;
  sim_one.start_p_W_m = Eigen::Vector3d(1, 2, 1.5);
  sim_one.start_yaw_rad = 0.5;
  sim_one.true_params.body.mass_kg = 0.062;
  sim_one.lift_loss_at_s = 30;
  sim_one.lift_loss_g = 2;
  config::VehicleEntry real_one;
  real_one.id = 5;
  real_one.hardware_uri = "radio://0/80/2M/E7E7E7E705";
  config::VehicleEntry virtual_one;  // software in the loop: its blimp flies in the world
  virtual_one.id = 6;
  virtual_one.hardware_uri = "udp://127.0.0.1:19850";
  virtual_one.hardware.virtual_crazyflie = true;
  config::VehicleEntry external_sil = virtual_one;  // an external CrazySim: not ours
  external_sil.id = 7;
  external_sil.hardware.virtual_crazyflie = false;
  swarm.vehicles = {sim_one, real_one, virtual_one, external_sil};
  const auto blimps = SimulatedBlimps(swarm);
  ASSERT_EQ(blimps.size(), 2u);
  EXPECT_EQ(blimps[1].id, 6u);
  EXPECT_EQ(blimps[0].id, 4u);
  EXPECT_EQ(blimps[0].true_params.body.mass_kg, 0.062);
  EXPECT_EQ(blimps[0].init.p_W_m, Eigen::Vector3d(1, 2, 1.5));
  EXPECT_NEAR(Eigen::AngleAxisd(blimps[0].init.q_WB).angle(), 0.5, 1e-12);
  EXPECT_EQ(blimps[0].lift_loss_at_ns, 30'000'000'000);
  EXPECT_NEAR(blimps[0].lift_loss_N, 0.002 * 9.81, 1e-15);
}

}  // namespace
}  // namespace sblimp::physics
