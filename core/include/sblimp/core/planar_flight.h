#pragma once
/// @file
/// PlanarFlight: the paper's simulation loop (controller every step, then
/// explicit Euler of the planar plant) fused into one step for sweeps and
/// benchmarks, where it runs hundreds of millions of times.
///
/// It computes exactly the equations of PlanarVelocityController and
/// PlanarPlant (planar_flight_test holds the two paths together to 1e-12
/// over saturated and unsaturated flight), with the constants folded at
/// construction, the pitch's cos and sin carried from step to step by the
/// rotation through d = dt theta' (short Taylor series, exact to double
/// precision for |d| <= 1 mrad; a fresh sincos when a step turns further,
/// when the pitch wraps, and every 4096 steps), and the prioritized limits
/// in closed form for two rotors, entered only when a rotor leaves them.
/// Step is defined in this header so that sweep loops inline it.
///
/// State: the PlanarState of the blimp. Input per step: the desired
/// velocity v_d (m/s, W) and dt (s). Output: the thrusts and what the
/// limits did (StepReport). Allocates nothing.

#include <Eigen/Core>
#include <cmath>

#include "sblimp/core/allocation.h"
#include "sblimp/core/params.h"
#include "sblimp/core/planar_model.h"
#include "sblimp/core/status.h"

namespace sblimp::core {

class PlanarFlight {
 public:
  /// What one step's control did.
  struct StepReport {
    Eigen::Vector2d u_N = Eigen::Vector2d::Zero();         ///< applied thrusts
    Eigen::Vector2d demanded_N = Eigen::Vector2d::Zero();  ///< before the limits
    bool below_min = false;                                ///< a rotor asked < u_min
    bool above_max = false;                                ///< a rotor asked > u_max
  };

  /// Throws std::invalid_argument naming the bad field for invalid params.
  explicit PlanarFlight(const PlanarParams& params, const PlanarState& initial = PlanarState{});

  /// One control + Euler step of dt_s toward v_d. Rejects non-finite v_d
  /// or dt (the state is then unchanged).
  // Always inlined: the sweep loop keeps its accumulators in registers.
  [[gnu::always_inline]] inline Status Step(const Eigen::Vector2d& v_d_W_mps, double dt_s,
                                            StepReport* report);

  const PlanarState& state() const { return x_; }
  void set_state(const PlanarState& x);
  const PlanarParams& params() const { return params_; }
  const PlanarAllocation& allocation() const { return alloc_; }

  /// The constants Step folds from the parameters (for kernels that step
  /// several flights at once and must compute exactly what Step computes).
  struct Folded {
    double net_weight_N;     ///< m g - f_b
    double inv_mass_per_kg;  ///< 1 / m
    double inv_J_per_kgm2;   ///< 1 / J_theta
    double buoyancy_arm_Nm;  ///< f_b L_b
  };
  Folded folded() const { return {net_weight_N_, inv_mass_, inv_J_, buoyancy_arm_Nm_}; }

 private:
  // cos and sin of the new pitch after it turned by d.
  void TurnAttitude(double d, bool wrapped);

  PlanarParams params_;
  PlanarAllocation alloc_;
  PlanarState x_;
  // cos and sin of x_.theta_rad, stored together each step. Step reads them
  // as scalars and works by columns: when GCC instead packed them with the
  // neighbouring members into 16-byte loads, those loads could not be
  // forwarded from the last step's stores (about 4 ns a step).
  Eigen::Vector2d cos_sin_theta_{1, 0};
  unsigned steps_since_sincos_ = 0;
  // Folded constants.
  double net_weight_N_;     // m g - f_b
  double inv_mass_;         // 1 / m
  double inv_J_;            // 1 / J_theta
  double buoyancy_arm_Nm_;  // f_b L_b
};

inline Status PlanarFlight::Step(const Eigen::Vector2d& v_d, double dt_s, StepReport* report) {
  SBLIMP_REQUIRE_FINITE(v_d, "v_d_W_mps");
  if (!(dt_s > 0) || !std::isfinite(dt_s)) return Status::Reject("dt_s", "must be finite and > 0");
  const auto& p = params_;
  const double c = cos_sin_theta_[0], s = cos_sin_theta_[1];
  // The attitude's matrices by column: A_f^-1 R_BW (thrusts per newton of
  // world force x, z) and R_WB A_f (world force per newton of thrust 1, 2).
  // They depend on the attitude only, so they are ready before this step's
  // velocity is, and the velocity's path through the step (the chain one
  // step waits on) is two 2x2 products.
  const Eigen::Matrix2d& Ai = alloc_.A_f_inv;
  const Eigen::Matrix2d& Af = alloc_.A_f;
  const Eigen::Vector2d u_per_fx = Ai.col(0) * c - Ai.col(1) * s;
  const Eigen::Vector2d u_per_fz = Ai.col(0) * s + Ai.col(1) * c;
  auto to_world = [c, s](const Eigen::Vector2d& b_B) -> Eigen::Vector2d {  // R_WB b
    return c * b_B + s * Eigen::Vector2d(-b_B.y(), b_B.x());
  };
  const Eigen::Vector2d f_W_per_u1 = to_world(Af.col(0)), f_W_per_u2 = to_world(Af.col(1));

  // Controller (eq. u with w = K_v (v_d - v) / m): the world force, then
  // A_f^-1 R_BW; its horizontal and vertical parts apart when a rotor
  // leaves its limits.
  const double fx = p.gains.k_vx_Nspm * (v_d.x() - x_.v_W_mps.x());
  const double fz = net_weight_N_ + p.gains.k_vz_Nspm * (v_d.y() - x_.v_W_mps.y());
  Eigen::Vector2d u = u_per_fx * fx + u_per_fz * fz;
  report->demanded_N = u;
  report->below_min = u.minCoeff() < p.rotor_limits.u_min_N;
  report->above_max = u.maxCoeff() > p.rotor_limits.u_max_N;
  if (report->below_min || report->above_max) {
    u = LimitTwoRotors(u_per_fx * fx, u_per_fz * fz, p.rotor_limits, p.allocation);
  }
  report->u_N = u;

  // Plant (eqs. Newton and Euler) at the same attitude, explicit Euler;
  // v += (dt / m) (f_W - D v - weight), the constants grouped off the chain.
  const Eigen::Vector2d thrust_W = f_W_per_u1 * u.x() + f_W_per_u2 * u.y();
  const double dt_per_m = dt_s * inv_mass_;
  const Eigen::Vector2d dv(
      dt_per_m * (thrust_W.x() - p.drag.x_Nspm * x_.v_W_mps.x()),
      dt_per_m * (thrust_W.y() - (p.drag.z_Nspm * x_.v_W_mps.y() + net_weight_N_)));
  const double theta_ddot =
      (-p.drag.tau_Nms * x_.theta_dot_radps - buoyancy_arm_Nm_ * s + alloc_.A_tau.dot(u)) * inv_J_;
  x_.r_W_m += dt_s * x_.v_W_mps;
  x_.v_W_mps += dv;
  const double d = dt_s * x_.theta_dot_radps;
  x_.theta_rad += d;
  x_.theta_dot_radps += dt_s * theta_ddot;
  const bool wrapped = x_.theta_rad > kPi || x_.theta_rad <= -kPi;
  if (wrapped) x_.theta_rad = WrapAngle(x_.theta_rad);
  TurnAttitude(d, wrapped);
  return Status::Ok();
}

inline void PlanarFlight::TurnAttitude(double d, bool wrapped) {
  // Exact to double precision for |d| <= 1 mrad (dropped terms d^5/5!,
  // d^6/6! < 1e-17); 1 mrad a step is 1 rad/s at 1 kHz, far above a level
  // blimp's swing. Reciprocals are spelled out: x / 6 would be a division.
  constexpr double kSmallTurn_rad = 1e-3;
  constexpr unsigned kFreshSincosEvery = 4096;
  if (wrapped || !(std::abs(d) <= kSmallTurn_rad) || ++steps_since_sincos_ >= kFreshSincosEvery) {
    cos_sin_theta_ = Eigen::Vector2d(std::cos(x_.theta_rad), std::sin(x_.theta_rad));
    steps_since_sincos_ = 0;
    return;
  }
  const double d2 = d * d;
  const double sin_d = d - d * d2 * (1.0 / 6);
  const double cos_d = 1 - d2 * (0.5 - d2 * (1.0 / 24));
  const double c = cos_sin_theta_[0], s = cos_sin_theta_[1];
  cos_sin_theta_ = Eigen::Vector2d(c * cos_d - s * sin_d, s * cos_d + c * sin_d);
}

}  // namespace sblimp::core
