// sblimp-fly-planar: the paper's planar blimp flying the 1 m circle in the
// x-z plane (paper, Simulation section; docs/model.md's reproduction set), with
// the controller every step and explicit Euler. Prints the velocity and
// pitch errors as the flight goes on and a summary at the end. It flies
// with the same engine and metrics as sblimp-sweep (core::FlyCircle), so
// its figures are the sweep's at the same settings.
//
//   sblimp-fly-planar [--speed 0.1] [--radius 1] [--duration 100] [--dt 0.001]
//
// Exit code 2 on bad arguments.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "sblimp/core/allocation.h"
#include "sblimp/core/planar_sweep.h"

namespace core = sblimp::core;

namespace {

struct FlightOptions {
  double speed_mps = 0.1;
  double radius_m = 1.0;
  double duration_s = 100.0;
  double dt_s = 1e-3;
  double report_every_s = 10.0;
};

int Fly(const FlightOptions& o) {
  core::SweepPoint point;  // docs/model.md's planar reproduction set
  point.protocol = {o.radius_m, o.speed_mps, o.duration_s, o.dt_s};
  if (const auto errors = core::Validate(point); !errors.empty()) {
    std::fprintf(stderr, "error: %s\n", core::Describe(errors).c_str());
    return 2;
  }
  const auto& p = point.vehicle;
  const auto alloc = core::MakePlanarAllocation(p.geometry);
  std::printf("SBlimp planar flight: circle R = %.2f m in the x-z plane at %.3f m/s for %.0f s, dt = %g s\n",
              o.radius_m, o.speed_mps, o.duration_s, o.dt_s);
  std::printf("  m = %.3f kg, f_b = %.3f N, L_b = %.2f m, eta = %.0f deg, c = %.4f m, cond(A_f) = %.2f\n\n",
              p.body.mass_kg, p.buoyancy.f_b_N, p.body.L_b_m, p.geometry.eta_deg,
              alloc.coupling_c_m, alloc.condition_number);
  std::printf("  %8s  %16s  %16s  %14s  %14s\n", "t [s]", "max |e| m/s", "mean |e| m/s",
              "max |pitch| deg", "mean |pitch| deg");

  // The errors so far at each report time: the first t seconds of a flight
  // are the same steps whatever its length, so each line flies [0, t].
  core::RunMetrics m;
  for (double t = std::min(o.report_every_s, o.duration_s);; t = std::min(t + o.report_every_s, o.duration_s)) {
    core::SweepPoint upto = point;
    upto.protocol.duration_s = t;
    if (const auto s = core::FlyCircle(upto, &m); !s) {
      std::fprintf(stderr, "error: %s %s\n", s.field(), s.reason());
      return 1;
    }
    std::printf("  %8.1f  %16.3e  %16.3e  %14.4f  %14.4f\n", t, m.max_velocity_error_mps,
                m.mean_velocity_error_mps, m.max_pitch_deg, m.mean_pitch_deg);
    if (t >= o.duration_s) break;
  }

  std::printf("\nSummary\n");
  std::printf("  velocity error  max %.3e m/s   mean %.3e m/s   (paper: max below 0.01 m/s)\n",
              m.max_velocity_error_mps, m.mean_velocity_error_mps);
  std::printf("  pitch |theta|   max %.4f deg   mean %.4f deg   (paper: max below 0.02 deg for L_b >= 0.3 m)\n",
              m.max_pitch_deg, m.mean_pitch_deg);
  std::printf("  rotor demand    min %.4f N  max %.4f N   limits [%.2f, %.2f] N; steps asking below"
              " u_min %.2f%%, above u_max %.2f%%\n",
              m.min_rotor_demand_N, m.max_rotor_demand_N, p.rotor_limits.u_min_N,
              p.rotor_limits.u_max_N, 100.0 * m.below_min_share, 100.0 * m.above_max_share);
  // Only velocity is controlled, so height drifts by the integral of the
  // velocity error: the paper's controller has no position loop.
  std::printf("  final height against the path  %+.3e m\n", m.height_change_m);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  FlightOptions o;
  CLI::App app{"The paper's planar SBlimp flying a circle in the x-z plane"};
  app.add_option("--speed", o.speed_mps, "speed along the circle [m/s]")->check(CLI::Range(1e-4, 5.0));
  app.add_option("--radius", o.radius_m, "circle radius [m]")->check(CLI::Range(1e-3, 100.0));
  app.add_option("--duration", o.duration_s, "flight time [s]")->check(CLI::Range(1e-3, 1e5));
  app.add_option("--dt", o.dt_s, "integration and control step [s]")->check(CLI::Range(1e-6, 0.1));
  app.add_option("--report-every", o.report_every_s, "seconds between progress lines")
      ->check(CLI::Range(1e-3, 1e5));
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : 2;
  }
  return Fly(o);
}
