#include "sblimp/core/controller.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace sblimp::core {
namespace {

template <typename P>
void RequireValid(const P& params, const char* what) {
  const auto errors = Validate(params);
  if (!errors.empty()) throw std::invalid_argument(std::string(what) + ": " + Describe(errors));
}

}  // namespace

// ---------------------------------------------------------------- planar ---

PlanarVelocityController::PlanarVelocityController(const PlanarParams& believed)
    : params_(believed) {
  RequireValid(believed, "invalid planar controller parameters");
  alloc_ = MakePlanarAllocation(believed.geometry);
}

Status PlanarVelocityController::Update(const PlanarState& x, const PlanarVelocitySetpoint& sp,
                                        PlanarControlOutput* out) const {
  SBLIMP_REQUIRE_FINITE(x.theta_rad, "state.theta_rad");
  SBLIMP_REQUIRE_FINITE(x.v_W_mps, "state.v_W_mps");
  SBLIMP_REQUIRE_FINITE(sp.v_W_mps, "setpoint.v_W_mps");
  const double c = std::cos(x.theta_rad), s_theta = std::sin(x.theta_rad);
  const auto& p = params_;
  const Eigen::Vector2d e = sp.v_W_mps - x.v_W_mps;
  const double fx = p.gains.k_vx_Nspm * e.x();
  const double fz =
      p.body.mass_kg * p.body.gravity_mps2 - p.buoyancy.f_b_N + p.gains.k_vz_Nspm * e.y();
  // R_BW = Rot(theta)^T applied to the horizontal and vertical parts.
  const Eigen::Vector2d f_B_h(c * fx, -s_theta * fx);
  const Eigen::Vector2d f_B_v(s_theta * fz, c * fz);
  const Status s = AllocatePlanar(alloc_, p.rotor_limits, p.allocation, f_B_h, f_B_v, &out->u_N,
                                  &out->saturation);
  if (s) out->f_W_N = {fx, fz};
  return s;
}

// ------------------------------------------------------------------- 3-D ---

double YawOf(const Eigen::Quaterniond& q) {
  // atan2(R_10, R_00); the ratio does not depend on |q|, so no normalizing.
  return std::atan2(2 * (q.w() * q.z() + q.x() * q.y()),
                    q.w() * q.w() + q.x() * q.x() - q.y() * q.y() - q.z() * q.z());
}

namespace {

// R_WB of a nonzero quaternion of any norm: one division, no square root.
Eigen::Matrix3d RotationOf(const Eigen::Quaterniond& q, double norm2) {
  const double s = 2.0 / norm2;
  const double w = q.w(), x = q.x(), y = q.y(), z = q.z();
  Eigen::Matrix3d R;
  R << 1 - s * (y * y + z * z), s * (x * y - w * z), s * (x * z + w * y), s * (x * y + w * z),
      1 - s * (x * x + z * z), s * (y * z - w * x), s * (x * z - w * y), s * (y * z + w * x),
      1 - s * (x * x + y * y);
  return R;
}

}  // namespace

VelocityController::VelocityController(const VehicleParams& believed) : params_(believed) {
  RequireValid(believed, "invalid controller parameters");
  alloc_ = MakeXFrameAllocation(believed.geometry);
}

Status VelocityController::Update(const RigidBodyState& x, const VelocitySetpoint& sp,
                                  ControlOutput* out) const {
  // All inputs in one test: a sum is not finite when a term is not (and a
  // finite sum that overflows only makes the checks below run and pass).
  // The checks that name the bad input run only when the test fails.
  if (NonFiniteProbe(x.v_W_mps + x.w_B_radps + sp.v_W_mps + sp.a_ff_W_mps2) +
          NonFiniteProbe(x.q_WB.coeffs()) + NonFiniteProbe(sp.yaw_rad + sp.yaw_rate_radps) !=
      0) {
    SBLIMP_REQUIRE_FINITE(x.v_W_mps, "state.v_W_mps");
    SBLIMP_REQUIRE_FINITE(x.q_WB.coeffs(), "state.q_WB");
    SBLIMP_REQUIRE_FINITE(x.w_B_radps, "state.w_B_radps");
    SBLIMP_REQUIRE_FINITE(sp.v_W_mps, "setpoint.v_W_mps");
    SBLIMP_REQUIRE_FINITE(sp.a_ff_W_mps2, "setpoint.a_ff_W_mps2");
    SBLIMP_REQUIRE_FINITE(sp.yaw_rad, "setpoint.yaw_rad");
    SBLIMP_REQUIRE_FINITE(sp.yaw_rate_radps, "setpoint.yaw_rate_radps");
  }
  const double qn2 = x.q_WB.squaredNorm();
  if (qn2 < 1e-12) return Status::Reject("state.q_WB", "zero norm");
  const auto& p = params_;
  const Eigen::Matrix3d R_WB = RotationOf(x.q_WB, qn2);

  const Eigen::Vector3d e = sp.v_W_mps - x.v_W_mps;
  const Eigen::Vector3d ff = p.body.mass_kg * sp.a_ff_W_mps2;
  const Eigen::Vector3d f_h_W(p.gains.k_vxy_Nspm * e.x() + ff.x(),
                              p.gains.k_vxy_Nspm * e.y() + ff.y(), 0);
  const Eigen::Vector3d f_v_W(
      0, 0,
      p.body.mass_kg * p.body.gravity_mps2 - p.buoyancy.f_b_N + p.gains.k_vz_Nspm * e.z() + ff.z());

  // Yaw PD on the world-z rate (the blimp hangs nearly level).
  const double yaw_rate = R_WB.row(2).dot(x.w_B_radps);
  const double yaw = std::atan2(R_WB(1, 0), R_WB(0, 0));
  const double tau_z = p.gains.k_yaw_Nmprad * WrapAngle(sp.yaw_rad - yaw) +
                       p.gains.k_yaw_rate_Nmsprad * (sp.yaw_rate_radps - yaw_rate);

  // R_BW f for the horizontal and vertical parts, without the products by
  // their zero components (the same sums otherwise).
  const Eigen::Vector3d f_h_B = R_WB.topRows<2>().transpose() * f_h_W.head<2>();
  const Eigen::Vector3d f_v_B = R_WB.row(2).transpose() * f_v_W.z();
  const Status s = AllocateXFrame(alloc_, p.rotors, p.allocation, f_h_B, f_v_B, tau_z, &out->u_N,
                                  &out->saturation);
  if (s) {
    out->f_W_N = f_h_W + f_v_W;
    out->tau_z_Nm = tau_z;
  }
  return s;
}

TrackingController::TrackingController(const VehicleParams& believed)
    : inner_(believed), model_(believed) {}

Status TrackingController::VelocityFor(const RigidBodyState& x, const TrajectorySample& ref,
                                       VelocitySetpoint* v_d) const {
  SBLIMP_REQUIRE_FINITE(x.p_W_m, "state.p_W_m");
  SBLIMP_REQUIRE_FINITE(ref.p_W_m, "reference.p_W_m");
  SBLIMP_REQUIRE_FINITE(ref.v_W_mps, "reference.v_W_mps");
  SBLIMP_REQUIRE_FINITE(ref.a_W_mps2, "reference.a_W_mps2");
  SBLIMP_REQUIRE_FINITE(ref.yaw_rad, "reference.yaw_rad");
  SBLIMP_REQUIRE_FINITE(ref.yaw_rate_radps, "reference.yaw_rate_radps");
  const auto& g = inner_.params().gains;
  Eigen::Vector3d v = ref.v_W_mps + g.k_p_per_s * (ref.p_W_m - x.p_W_m);
  const double speed = v.norm();
  if (speed > g.max_speed_mps) v *= g.max_speed_mps / speed;
  v_d->v_W_mps = v;
  // The reference's own drag (still air, the current attitude), fed forward
  // so the velocity loop does not need an error to hold it.
  const Eigen::Vector3d drag_ff_N = -g.drag_feedforward * model_.DragForce_W(x.q_WB, ref.v_W_mps);
  v_d->a_ff_W_mps2 = ref.a_W_mps2 + drag_ff_N / inner_.params().body.mass_kg;
  v_d->yaw_rad = ref.yaw_rad;
  v_d->yaw_rate_radps = ref.yaw_rate_radps;
  return Status::Ok();
}

Status TrackingController::Update(const RigidBodyState& x, const TrajectorySample& ref,
                                  ControlOutput* out) const {
  VelocitySetpoint v_d;
  const Status s = VelocityFor(x, ref, &v_d);
  if (!s) return s;
  return inner_.Update(x, v_d, out);
}

// -------------------------------------------------------- loop analysis ---

LoopMargins VelocityLoopMargins(double k, double m, double d, double tau, double delay) {
  auto magnitude = [&](double w) {
    return k / (std::sqrt(1 + w * w * tau * tau) * std::sqrt(d * d + w * w * m * m));
  };
  auto phase = [&](double w) {  // radians, decreasing in w
    return -w * delay - std::atan(w * tau) - std::atan2(w * m, d);
  };
  // Bisection in log frequency on a monotone function.
  auto solve = [](auto f, double lo, double hi) {
    for (int i = 0; i < 200; ++i) {
      const double mid = std::sqrt(lo * hi);
      (f(mid) > 0 ? lo : hi) = mid;
    }
    return std::sqrt(lo * hi);
  };
  LoopMargins out{0, 180, 1e9};
  const double w_lo = 1e-6, w_hi = 1e6;
  if (magnitude(w_lo) > 1 && magnitude(w_hi) < 1) {
    out.crossover_radps = solve([&](double w) { return magnitude(w) - 1; }, w_lo, w_hi);
    out.phase_margin_deg = 180 + phase(out.crossover_radps) / kDegToRad;
  }
  if (phase(w_hi) < -kPi) {
    const double w180 = solve([&](double w) { return phase(w) + kPi; }, w_lo, w_hi);
    out.gain_margin_db = -20 * std::log10(magnitude(w180));
  }
  return out;
}

}  // namespace sblimp::core
