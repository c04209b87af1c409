#include "sblimp/core/allocation.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>

namespace sblimp::core {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNullEps = 1e-12;

// The largest s in [0, 1] for which some lambda keeps every rotor inside
// [lo, hi]:  lo <= fixed_i + s scaled_i + lambda n_i <= hi.
// Rotors with n_i = 0 (n_inv_i = 0) bound s directly and lambda not at all
// (their bounds are -inf and +inf). Each rotor with n_i != 0 bounds lambda
// from below by L_i(s) and from above by U_i(s), lines in s; lambda exists
// iff g(s) = min_j U_j(s) - max_i L_i(s) >= 0. g is concave and piecewise
// linear, so Newton from the right end lands on its root in a few exact
// steps (each tangent lies above g). Returns false when no s in [0, 1] is
// feasible; on success *lambda_lo..*lambda_hi is the lambda interval at s.
// n_inv = 1 / n comes precomputed (n is the frame's constant null
// direction), so the search divides only in its Newton steps.
template <int N>
[[gnu::always_inline]] inline bool MaxFeasibleScale(const Eigen::Matrix<double, N, 1>& fixed,
                                                    const Eigen::Matrix<double, N, 1>& scaled,
                                                    const Eigen::Matrix<double, N, 1>& n_inv,
                                                    double lo, double hi, double* s_out,
                                                    double* lambda_lo, double* lambda_hi) {
  using Arr = Eigen::Array<double, N, 1>;
  double s_min = 0, s_max = 1;
  auto bound_s = [&](double k, double rhs) {  // k s <= rhs
    if (k > kNullEps)
      s_max = std::min(s_max, rhs / k);
    else if (k < -kNullEps)
      s_min = std::max(s_min, rhs / k);
    else if (rhs < -1e-12)
      s_min = kInf;  // 0 <= rhs violated for every s
  };
  if (!(lo <= hi)) return false;  // no rotor can be inside
  // L_i = A_i + slope_i s, U_i = C_i + slope_i s, all rotors at once: with
  // lo <= hi, the lower end is the smaller of the two whatever n_i's sign.
  const Arr inv = n_inv.array();
  const Arr to_lo = (lo - fixed.array()) * inv, to_hi = (hi - fixed.array()) * inv;
  Arr A = to_lo.min(to_hi), C = to_lo.max(to_hi);
  Arr slope = -scaled.array() * inv;
  if (!(inv != 0).all()) {
    for (int i = 0; i < N; ++i) {
      if (inv[i] != 0) continue;
      A[i] = -kInf, C[i] = kInf, slope[i] = 0;  // never the tightest
      bound_s(scaled[i], hi - fixed[i]);        // fixed + s scaled <= hi
      bound_s(-scaled[i], fixed[i] - lo);       // fixed + s scaled >= lo
    }
  }
  if (!(s_min <= s_max + 1e-12)) return false;
  double s = std::max(s_max, 0.0);
  double l_lo, l_hi;
  for (int iter = 0;; ++iter) {
    // The tightest bounds and their slopes, selected without branches.
    const Arr L = A + slope * s, U = C + slope * s;
    l_lo = L[0], l_hi = U[0];
    double slope_lo = slope[0], slope_hi = slope[0];
    for (int i = 1; i < N; ++i) {
      const bool tighter_lo = L[i] > l_lo, tighter_hi = U[i] < l_hi;
      l_lo = tighter_lo ? L[i] : l_lo;
      slope_lo = tighter_lo ? slope[i] : slope_lo;
      l_hi = tighter_hi ? U[i] : l_hi;
      slope_hi = tighter_hi ? slope[i] : slope_hi;
    }
    const double g = l_hi - l_lo;
    if (g >= -1e-12) break;
    const double g_slope = slope_hi - slope_lo;
    if (!(g_slope < 0) || iter == 2 * N) return false;  // g < 0 on all of [s_min, s]
    s -= g / g_slope;
    if (s < s_min - 1e-12) return false;
  }
  if (l_lo > l_hi) l_lo = l_hi = 0.5 * (l_lo + l_hi);  // rounding at the vertex
  *s_out = s;
  *lambda_lo = l_lo;
  *lambda_hi = l_hi;
  return true;
}

template <int N>
void FillReport(const Eigen::Matrix<double, N, 1>& demanded, double lo, double hi,
                SaturationReport<N>* r) {
  r->demanded_N = demanded;
  r->excess_N = demanded - demanded.cwiseMax(lo).cwiseMin(hi);  // all rotors at once
  unsigned below = 0, above = 0;
  for (int i = 0; i < N; ++i) {
    below |= static_cast<unsigned>(demanded[i] < lo) << i;
    above |= static_cast<unsigned>(demanded[i] > hi) << i;
  }
  r->below_min_mask = static_cast<std::uint8_t>(below);
  r->above_max_mask = static_cast<std::uint8_t>(above);
}

// The shared priority pipeline: u = beta u_v + alpha u_h + lambda n.
template <int N>
[[gnu::always_inline]] inline void Prioritize(
    const Eigen::Matrix<double, N, 1>& u_v, const Eigen::Matrix<double, N, 1>& u_h,
    const Eigen::Matrix<double, N, 1>& n, const Eigen::Matrix<double, N, 1>& n_inv,
    double lambda_wanted, double lo, double hi, AllocationPolicy policy,
    Eigen::Matrix<double, N, 1>* u, SaturationReport<N>* r) {
  using Vec = Eigen::Matrix<double, N, 1>;
  const Vec demanded = u_v + u_h + lambda_wanted * n;
  FillReport(demanded, lo, hi, r);
  r->yaw_scale = r->horizontal_scale = r->vertical_scale = 1;
  if (!r->saturated()) {
    *u = demanded;
    return;
  }
  if (policy == AllocationPolicy::kClampEachRotor) {
    *u = demanded.cwiseMax(lo).cwiseMin(hi);
    return;
  }
  auto yaw_share = [&](double lambda) {
    return std::abs(lambda_wanted) > 0 ? lambda / lambda_wanted : 1.0;
  };
  double s, l_lo, l_hi;
  // 1. Keep the whole force, yaw giving way within the null space, and
  // 2. failing that, keep the vertical force and scale the horizontal one:
  // one search, since s = 1 is exactly case 1.
  if (MaxFeasibleScale<N>(u_v, u_h, n_inv, lo, hi, &s, &l_lo, &l_hi)) {
    const double lambda = std::clamp(lambda_wanted, l_lo, l_hi);
    *u = u_v + s * u_h + lambda * n;
    r->horizontal_scale = s;
    r->yaw_scale = yaw_share(lambda);
    return;
  }
  r->horizontal_scale = 0;
  // 3. Scale the vertical force too.
  if (MaxFeasibleScale<N>(Vec::Zero(), u_v, n_inv, lo, hi, &s, &l_lo, &l_hi)) {
    const double lambda = std::clamp(lambda_wanted, l_lo, l_hi);
    *u = s * u_v + lambda * n;
    r->vertical_scale = s;
    r->yaw_scale = yaw_share(lambda);
    return;
  }
  // 4. Not even zero force fits (u_min > 0): clamp each rotor.
  r->vertical_scale = 0;
  r->yaw_scale = 0;
  *u = demanded.cwiseMax(lo).cwiseMin(hi);
}

// Condition number from singular values; inf when rank deficient.
template <typename M>
double ConditionNumber(const M& m) {
  const Eigen::MatrixXd dense = m;
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(dense);
  const auto& sv = svd.singularValues();
  const double smin = sv(sv.size() - 1);
  return smin > 1e-14 * sv(0) ? sv(0) / smin : kInf;
}

}  // namespace

PlanarAllocation MakePlanarAllocation(const PlanarRotorGeometry& g) {
  PlanarAllocation a;
  const double eta = g.eta_deg * kDegToRad;
  // Paper: eta_1 = -eta, eta_2 = eta; thrust f_i [-sin(eta_i), cos(eta_i)].
  const double eta_i[2] = {-eta, eta};
  a.p_B_m = {Eigen::Vector2d(g.a_x_m, g.a_z_m), Eigen::Vector2d(-g.a_x_m, g.a_z_m)};
  for (int i = 0; i < 2; ++i) {
    a.axis_B[i] = Eigen::Vector2d(-std::sin(eta_i[i]), std::cos(eta_i[i]));
    a.A_f.col(i) = a.axis_B[i];
    // the paper's 2-D cross product: p x f = p_x f_z - p_z f_x
    a.A_tau(i) = a.p_B_m[i].x() * a.axis_B[i].y() - a.p_B_m[i].y() * a.axis_B[i].x();
  }
  a.condition_number = ConditionNumber(a.A_f);
  a.invertible = std::isfinite(a.condition_number);
  a.A_f_inv = a.invertible ? Eigen::Matrix2d(a.A_f.inverse()) : Eigen::Matrix2d::Zero();
  a.coupling_c_m = g.a_x_m / std::tan(eta) - g.a_z_m;
  return a;
}

Status AllocatePlanar(const PlanarAllocation& alloc, const RotorLimits& limits,
                      AllocationPolicy policy, const Eigen::Vector2d& f_B_horizontal_N,
                      const Eigen::Vector2d& f_B_vertical_N, Eigen::Vector2d* u_N,
                      PlanarSaturation* report) {
  SBLIMP_REQUIRE_FINITE(f_B_horizontal_N, "f_B_horizontal_N");
  SBLIMP_REQUIRE_FINITE(f_B_vertical_N, "f_B_vertical_N");
  if (!alloc.invertible) return Status::Reject("alloc.A_f", "singular (eta = 0)");
  const Eigen::Vector2d u_h = alloc.A_f_inv * f_B_horizontal_N;
  const Eigen::Vector2d u_v = alloc.A_f_inv * f_B_vertical_N;
  const Eigen::Vector2d demanded = u_h + u_v;
  FillReport<2>(demanded, limits.u_min_N, limits.u_max_N, report);
  report->yaw_scale = report->horizontal_scale = report->vertical_scale = 1;  // no yaw in the plane
  *u_N = report->saturated() ? LimitTwoRotors(u_h, u_v, limits, policy, &report->horizontal_scale,
                                              &report->vertical_scale)
                             : demanded;
  return Status::Ok();
}

Eigen::Vector2d LimitTwoRotors(const Eigen::Vector2d& u_h, const Eigen::Vector2d& u_v,
                               const RotorLimits& limits, AllocationPolicy policy,
                               double* horizontal_scale, double* vertical_scale) {
  double kept_h = 1, kept_v = 1;
  auto report = [&](const Eigen::Vector2d& u) {
    if (horizontal_scale) *horizontal_scale = kept_h;
    if (vertical_scale) *vertical_scale = kept_v;
    return u;
  };
  const double lo = limits.u_min_N, hi = limits.u_max_N;
  const Eigen::Vector2d demanded = u_h + u_v;
  if (policy == AllocationPolicy::kClampEachRotor) return report(demanded.cwiseMax(lo).cwiseMin(hi));
  // The largest s in [0, 1] with lo <= fixed + s scaled <= hi per rotor;
  // false when none exists. Two rotors have no null space to move in.
  auto max_scale = [lo, hi](const Eigen::Vector2d& fixed, const Eigen::Vector2d& scaled,
                            double* s_out) {
    double s_min = 0, s_max = 1;
    for (int i = 0; i < 2; ++i) {
      const double to_hi = hi - fixed[i], to_lo = lo - fixed[i];
      if (scaled[i] > 1e-12) {
        s_max = std::min(s_max, to_hi / scaled[i]);
        s_min = std::max(s_min, to_lo / scaled[i]);
      } else if (scaled[i] < -1e-12) {
        s_max = std::min(s_max, to_lo / scaled[i]);
        s_min = std::max(s_min, to_hi / scaled[i]);
      } else if (to_hi < -1e-12 || to_lo > 1e-12) {
        return false;
      }
    }
    if (!(s_min <= s_max + 1e-12)) return false;
    *s_out = std::max(s_max, 0.0);
    return true;
  };
  double s = 1;
  // Keep the vertical force, scale the horizontal; then scale the vertical.
  // The common case first: the vertical part alone fits, so only the upper
  // ends of s bind (two divisions instead of four).
  if (u_v.minCoeff() >= lo && u_v.maxCoeff() <= hi) {
    for (int i = 0; i < 2; ++i) {
      if (u_h[i] > 1e-12) s = std::min(s, (hi - u_v[i]) / u_h[i]);
      else if (u_h[i] < -1e-12) s = std::min(s, (lo - u_v[i]) / u_h[i]);
    }
    kept_h = std::max(s, 0.0);
    return report(u_v + kept_h * u_h);
  }
  if (max_scale(u_v, u_h, &s)) {
    kept_h = s;
    return report(u_v + s * u_h);
  }
  kept_h = 0;
  if (max_scale(Eigen::Vector2d::Zero(), u_v, &s)) {
    kept_v = s;
    return report(s * u_v);
  }
  kept_v = 0;  // not even zero force fits (u_min > 0): clamp each rotor
  return report(demanded.cwiseMax(lo).cwiseMin(hi));
}


XFrameAllocation MakeXFrameAllocation(const XFrameGeometry& g) {
  XFrameAllocation a;
  const double eta = g.eta_deg * kDegToRad;
  const double spin[4] = {+1, -1, +1, -1};
  const Eigen::Vector3d z = Eigen::Vector3d::UnitZ();
  for (int i = 0; i < 4; ++i) {
    const double phi = (45.0 + 90.0 * i) * kDegToRad;
    const Eigen::Vector3d radial(std::cos(phi), std::sin(phi), 0);
    const Eigen::Vector3d tangential(-std::sin(phi), std::cos(phi), 0);
    // Tangential leans alternate with the spin so that the thrust's yaw
    // torque adds to the rotor's drag torque (and equal thrusts give no yaw).
    const Eigen::Vector3d lean =
        g.tilt == TiltDirection::kRadial ? radial : Eigen::Vector3d(-spin[i] * tangential);
    a.p_B_m[i] = g.arm_m * radial + g.a_z_m * z;
    a.axis_B[i] = std::cos(eta) * z + std::sin(eta) * lean;
    a.spin[i] = spin[i];
    a.A_wrench.col(i).head<3>() = a.axis_B[i];
    // A CCW rotor's drag torque on the body is clockwise about its axis.
    a.A_wrench.col(i).tail<3>() = a.p_B_m[i].cross(a.axis_B[i]) - spin[i] * g.k_m_m * a.axis_B[i];
  }
  a.A_ctrl.topRows<3>() = a.A_wrench.topRows<3>();
  a.A_ctrl.row(3) = a.A_wrench.row(5);
  a.condition_number = ConditionNumber(a.A_ctrl);
  a.invertible = std::isfinite(a.condition_number);
  a.A_ctrl_inv = a.invertible ? Eigen::Matrix4d(a.A_ctrl.inverse()) : Eigen::Matrix4d::Zero();
  // Null space of the 3x4 force rows: moving along it changes only torque.
  const Eigen::Matrix<double, 3, 4> A_f = a.A_wrench.topRows<3>();
  Eigen::FullPivLU<Eigen::Matrix<double, 3, 4>> lu(A_f);
  a.force_full_rank = lu.rank() == 3;
  const Eigen::MatrixXd kernel = lu.kernel();
  a.null_f =
      a.force_full_rank ? Eigen::Vector4d(kernel.col(0).normalized()) : Eigen::Vector4d::Zero();
  a.yaw_per_null_Nm = a.A_ctrl.row(3).dot(a.null_f);
  a.A_f_pinv =
      a.force_full_rank
          ? Eigen::Matrix<double, 4, 3>(A_f.transpose() * (A_f * A_f.transpose()).inverse())
          : Eigen::Matrix<double, 4, 3>::Zero();
  // A_ctrl_inv [f; 0] is its left three columns times f (the same sums,
  // without the + 0 tau_z term).
  a.A_force_inv =
      a.invertible ? Eigen::Matrix<double, 4, 3>(a.A_ctrl_inv.leftCols<3>()) : a.A_f_pinv;
  for (int i = 0; i < 4; ++i)
    a.null_f_inv[i] = std::abs(a.null_f[i]) > kNullEps ? 1.0 / a.null_f[i] : 0.0;
  return a;
}

Status AllocateXFrame(const XFrameAllocation& alloc, const VehicleRotors& limits,
                      AllocationPolicy policy, const Eigen::Vector3d& f_B_horizontal_N,
                      const Eigen::Vector3d& f_B_vertical_N, double tau_z_Nm, Eigen::Vector4d* u_N,
                      XFrameSaturation* report) {
  // One test (a sum is not finite when a term is not); the checks that
  // name the bad input run only when it fails.
  if (NonFiniteProbe(f_B_horizontal_N + f_B_vertical_N) + NonFiniteProbe(tau_z_Nm) != 0) {
    SBLIMP_REQUIRE_FINITE(f_B_horizontal_N, "f_B_horizontal_N");
    SBLIMP_REQUIRE_FINITE(f_B_vertical_N, "f_B_vertical_N");
    SBLIMP_REQUIRE_FINITE(tau_z_Nm, "tau_z_Nm");
  }
  if (!alloc.force_full_rank) return Status::Reject("alloc.A_f", "rank deficient");
  // Zero-yaw solutions for each part; yaw is carried by the null direction,
  // so giving it up never disturbs the force. Without yaw authority the null
  // direction is still free to move, to fit the limits.
  const Eigen::Vector4d u_h = alloc.A_force_inv * f_B_horizontal_N;
  const Eigen::Vector4d u_v = alloc.A_force_inv * f_B_vertical_N;
  const double lambda = alloc.invertible ? tau_z_Nm / alloc.yaw_per_null_Nm : 0.0;
  Prioritize<4>(u_v, u_h, alloc.null_f, alloc.null_f_inv, lambda, limits.u_min_N, limits.u_max_N,
                policy, u_N, report);
  return Status::Ok();
}

}  // namespace sblimp::core
