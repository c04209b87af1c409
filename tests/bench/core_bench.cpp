// Core benchmarks (figures, not pass/fail; `make bench`). Targets on the
// 2-core CI machine (issue: foundation):
//   BM_VelocityControllerStep   one 3-D controller step, allocation included  <= 80 ns
//   BM_PlanarFlightStep         one planar plant + controller step             <= 20 ns
//   BM_FlightComputerTick       one agent tick at 1 kHz (no target; its share of IMU
//                               predictions and mocap rewinds per 1 ms)
//   BM_FlightComputerTick100Hz  one agent tick as agents run it: 10 ms of samples
//   BM_FlightComputerCommand100Hz  the part of it before the agent's command
//                               goes out (samples + TickCommand; the
//                               covariance work of CompleteEstimate after)
// Loops feed each step's output into the next, so nothing is hoisted.
#include <benchmark/benchmark.h>

#include <Eigen/Geometry>
#include <chrono>
#include <vector>

#include "sblimp/core/controller.h"
#include "sblimp/core/flight_computer.h"
#include "sblimp/core/planar_flight.h"

namespace sblimp::core {
namespace {

RigidBodyState SwingingState() {
  RigidBodyState x;
  x.q_WB = Eigen::AngleAxisd(0.05, Eigen::Vector3d(1, 1, 0).normalized()) *
           Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitZ());
  x.v_W_mps = {0.08, -0.02, 0.01};
  x.w_B_radps = {0.01, -0.02, 0.003};
  return x;
}

// The 3-D velocity controller: feedback linearization, yaw PD and the
// prioritized X-frame allocation. With `saturating` the demand exceeds the
// rotors every step, so the priority search runs too.
void BM_VelocityControllerStep(benchmark::State& state) {
  const bool saturating = state.range(0) != 0;
  const VelocityController controller{VehicleParams{}};
  RigidBodyState x = SwingingState();
  VelocitySetpoint sp;
  sp.v_W_mps = saturating ? Eigen::Vector3d(2.0, 1.0, 0.0) : Eigen::Vector3d(0.1, 0.0, 0.0);
  sp.yaw_rad = saturating ? 0.3 : 0.7;
  ControlOutput out;
  for (auto _ : state) {
    benchmark::DoNotOptimize(controller.Update(x, sp, &out));
    x.v_W_mps.x() += 1e-9 * out.u_N(0);  // the next step depends on this one
    benchmark::ClobberMemory();
  }
  state.counters["saturated"] = out.saturation.saturated();
}
BENCHMARK(BM_VelocityControllerStep)->Arg(0)->Arg(1)->ArgName("saturating");

// The tracking loop around it (v_d = v_ref + K_p e, bounded), saturating.
void BM_TrackingControllerStep(benchmark::State& state) {
  const TrackingController tracker{VehicleParams{}};
  RigidBodyState x = SwingingState();
  TrajectorySample ref;
  ref.p_W_m = {1, 0, 1};
  ref.v_W_mps = {0, 0.1, 0};
  ControlOutput out;
  for (auto _ : state) {
    benchmark::DoNotOptimize(tracker.Update(x, ref, &out));
    x.p_W_m.x() += 1e-9 * out.u_N(1);
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_TrackingControllerStep);

// The paper's simulation step (controller every step, explicit Euler) as
// sweeps and swarms run it: PlanarFlight on the 1 m x-z circle at 0.1 m/s.
// blimps:1 is one blimp, each step waiting on the last (a dependency
// chain); blimps:16 steps independent blimps in turn, the way a sweep
// does. ns_per_step is per blimp-step.
void BM_PlanarFlightStep(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  PlanarState x0;
  x0.v_W_mps = {0, 0.1};
  std::vector<PlanarFlight> flights(n, PlanarFlight(PlanarParams{}, x0));
  const Eigen::Vector2d v_d(0, 0.1);
  PlanarFlight::StepReport r;
  for (auto _ : state) {
    for (auto& f : flights) benchmark::DoNotOptimize(f.Step(v_d, 1e-3, &r));
    benchmark::ClobberMemory();
  }
  state.counters["ns_per_step"] =
      benchmark::Counter(static_cast<double>(state.iterations() * n),
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_PlanarFlightStep)->Arg(1)->Arg(16)->ArgName("blimps");

// For comparison: the same step through the modular units
// (PlanarVelocityController with its full saturation report, then
// PlanarPlant::Derivative and Advance), one dependency chain.
void BM_PlanarModularStep(benchmark::State& state) {
  const PlanarParams p;
  const PlanarPlant plant(p);
  const PlanarVelocityController controller(p);
  PlanarState x;
  x.v_W_mps = {0, 0.1};
  const Eigen::Vector2d v_d(0, 0.1);
  for (auto _ : state) {
    PlanarControlOutput out;
    (void)controller.Update(x, PlanarVelocitySetpoint{v_d}, &out);
    PlanarDerivative dx;
    (void)plant.Derivative(x, out.u_N, &dx);
    x = Advance(x, dx, 1e-3);
    benchmark::DoNotOptimize(x);
  }
}
BENCHMARK(BM_PlanarModularStep);

// One explicit Euler step of the 3-D rigid body (buoyancy, lag, drag).
void BM_VehicleModelEulerStep(benchmark::State& state) {
  const VehicleModel model{VehicleParams{}};
  RigidBodyState x = SwingingState();
  const Eigen::Vector4d u = Eigen::Vector4d::Constant(0.014);
  for (auto _ : state) {
    (void)model.EulerStep(x, u, Environment{}, 1e-3, &x);
    benchmark::DoNotOptimize(x);
  }
}
BENCHMARK(BM_VehicleModelEulerStep);

// A FlightComputer hovering at rest, and the samples a real agent fuses:
// IMU at 500 Hz, mocap at 125 Hz with 8 ms latency (so each pose rewinds
// the state ring). Feed(end) delivers every sample due before `end`, on a
// 1 ms grid.
struct HoveringAgent {
  explicit HoveringAgent(const FlightComputerParams& params) : fc(params) {
    HoverSpec hover;
    hover.p_W_m = p;
    (void)fc.SetMission(hover, 0);
  }
  void Feed(std::int64_t end) {
    for (; t_ns < end; t_ns += kMs) {
      if (t_ns % (2 * kMs) == 0)
        (void)fc.OnImu(ImuMeasurement{t_ns, Eigen::Vector3d::Zero(), f_B});
      if (t_ns % (8 * kMs) == 0 && t_ns >= 8 * kMs)
        (void)fc.OnMocap(PoseMeasurement{t_ns - 8 * kMs, p, Eigen::Quaterniond::Identity(), true});
    }
  }
  static constexpr std::int64_t kMs = 1'000'000;
  FlightComputer fc;
  FlightComputerOutput out;
  const Eigen::Vector3d p{0.5, 0.5, 1.0};
  const Eigen::Vector3d f_B{0, 0, 9.81};
  std::int64_t t_ns = 0;  // the next sample time
};

// Ticks every `period` ms: 2 s to converge and take off, then the
// benchmark loop. With `sensors` false no samples come after take-off.
void RunAgentTicks(benchmark::State& state, HoveringAgent& a, std::int64_t period_ms,
                   bool sensors) {
  const std::int64_t period = period_ms * HoveringAgent::kMs;
  std::int64_t tick = 0;
  for (; tick < 2000 * HoveringAgent::kMs; tick += period) {
    a.Feed(tick + 1);
    (void)a.fc.Tick(tick, &a.out);
  }
  for (auto _ : state) {
    if (sensors) a.Feed(tick + 1);
    benchmark::DoNotOptimize(a.fc.Tick(tick, &a.out));
    benchmark::ClobberMemory();
    tick += period;
  }
  state.counters["armed"] = a.out.armed;
}

// One agent's control tick (FlightComputer::Tick: estimate extrapolated to
// now, hover reference, geofence, tracking control with the lift
// feedforward, supervisor, actuation) at 1 kHz. With sensors:1 each tick
// also gets its 1 ms of samples, so ns per tick is the estimator +
// controller cost per 1 ms of data.
void BM_FlightComputerTick(benchmark::State& state) {
  const bool sensors = state.range(0) != 0;
  FlightComputerParams params;
  if (!sensors) {  // keep flying on the extrapolated estimate: the fly path, not the off one
    params.supervisor.hold_after_s = 3600;
    params.supervisor.motors_off_after_s = 7200;
  }
  HoveringAgent agent(params);
  RunAgentTicks(state, agent, 1, sensors);
}
BENCHMARK(BM_FlightComputerTick)->Arg(0)->Arg(1)->ArgName("sensors");

// The agent's real tick: 100 Hz, so each tick fuses 10 ms of samples (5 IMU
// predictions, and a mocap pose 8 ms old that rewinds the ring and
// predicts again). This is the estimate + control cost inside the
// world -> agent -> world round trip.
void BM_FlightComputerTick100Hz(benchmark::State& state) {
  HoveringAgent agent(FlightComputerParams{});
  RunAgentTicks(state, agent, 10, true);
}
BENCHMARK(BM_FlightComputerTick100Hz);

// The same tick split as sblimp-agent runs it: the clock covers feeding
// the samples and TickCommand (what the world's round trip waits for),
// not CompleteEstimate (the covariance catch-up for the telemetry).
void BM_FlightComputerCommand100Hz(benchmark::State& state) {
  using Clock = std::chrono::steady_clock;
  HoveringAgent a{FlightComputerParams{}};
  const std::int64_t period = 10 * HoveringAgent::kMs;
  std::int64_t tick = 0;
  for (; tick < 2000 * HoveringAgent::kMs; tick += period) {
    a.Feed(tick + 1);
    (void)a.fc.Tick(tick, &a.out);
  }
  for (auto _ : state) {
    const auto start = Clock::now();
    a.Feed(tick + 1);
    benchmark::DoNotOptimize(a.fc.TickCommand(tick, &a.out));
    benchmark::ClobberMemory();
    state.SetIterationTime(std::chrono::duration<double>(Clock::now() - start).count());
    a.fc.CompleteEstimate(tick, &a.out);
    tick += period;
  }
  state.counters["armed"] = a.out.armed;
}
BENCHMARK(BM_FlightComputerCommand100Hz)->UseManualTime();

}  // namespace
}  // namespace sblimp::core
