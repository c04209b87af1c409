#pragma once
/// @file
/// Allocation: how rotor thrusts map to the force and torque on the blimp,
/// computed from the rotor geometry (never typed in), and the inverse that
/// turns a demanded force (and yaw torque) into rotor thrusts within limits.
///
/// Planar (paper eq. Acomponents): two rotors, u = [f1, f2] (N).
///   f_B = A_f u (body x, z),  tau = A_tau u (pitch, the paper's 2-D cross
///   product a x b = a_x b_z - a_z b_x, which gives tau_b = -f_b L_b sin(theta)).
///   A_tau = [c 0] A_f with c = a_x / tan(eta) - a_z (docs/model.md slip 1: the
///   negative of the printed c).
///
/// 3-D: the Crazyflie X frame, rotors i = 0..3 at 45/135/225/315 deg about
///   body z, spinning CCW, CW, CCW, CW (seen from above). Wrench per thrust:
///   force rows f_B = sum f_i t_i, torque rows tau_B = sum p_i x f_i t_i -
///   s_i k_m f_i t_i (t_i the tilted rotor axis, s_i = +1 for CCW). The
///   controller allocates [f_B; tau_z] with the 4x4 A_ctrl; roll and pitch
///   are left to the pendulum, as in the paper.
///
/// Limits: when a demand cannot be met within [u_min, u_max], the
/// prioritized policy gives up yaw first (it moves along A_f's null space),
/// then scales the horizontal force (world frame) down, and the vertical
/// force last. Clamping each rotor on its own is kept as the paper's
/// simulator policy. Allocation allocates no memory.

#include <Eigen/Core>
#include <array>
#include <cstdint>

#include "sblimp/core/params.h"
#include "sblimp/core/status.h"

namespace sblimp::core {

// ---------------------------------------------------------------- planar ---

struct PlanarAllocation {
  std::array<Eigen::Vector2d, 2> p_B_m;   ///< rotor positions [x, z] in B
  std::array<Eigen::Vector2d, 2> axis_B;  ///< unit thrust directions in B
  Eigen::Matrix2d A_f;                    ///< body force [x; z] per thrust
  Eigen::RowVector2d A_tau;               ///< pitch torque per thrust, m
  Eigen::Matrix2d A_f_inv;                ///< zero when A_f is singular
  bool invertible = false;
  double coupling_c_m = 0;      ///< c of A_tau = [c 0] A_f
  double condition_number = 0;  ///< of A_f (inf when singular)
};

/// Builds A_f and A_tau from the rotors' positions and tilts.
PlanarAllocation MakePlanarAllocation(const PlanarRotorGeometry& g);

/// What the limits did to a demand. Rotor bit i set in a mask means rotor i
/// was asked for less than u_min (below) or more than u_max (above).
template <int N>
struct SaturationReport {
  Eigen::Matrix<double, N, 1> demanded_N = Eigen::Matrix<double, N, 1>::Zero();  ///< before limits
  Eigen::Matrix<double, N, 1> excess_N =
      Eigen::Matrix<double, N, 1>::Zero();  ///< demanded - limit; 0 inside
  std::uint8_t below_min_mask = 0;
  std::uint8_t above_max_mask = 0;
  double yaw_scale = 1;         ///< achieved / demanded yaw torque (3-D)
  double horizontal_scale = 1;  ///< share of the horizontal force kept
  double vertical_scale = 1;    ///< share of the vertical force kept
  bool saturated() const { return (below_min_mask | above_max_mask) != 0; }
};
using PlanarSaturation = SaturationReport<2>;
using XFrameSaturation = SaturationReport<4>;

/// Rotor thrusts for a demanded body force, split into its world-horizontal
/// and world-vertical parts (both expressed in B), within limits.
Status AllocatePlanar(const PlanarAllocation& alloc, const RotorLimits& limits,
                      AllocationPolicy policy, const Eigen::Vector2d& f_B_horizontal_N,
                      const Eigen::Vector2d& f_B_vertical_N, Eigen::Vector2d* u_N,
                      PlanarSaturation* report);

/// The priority policy solved directly for two rotors (no null space):
/// thrusts for a demand u_h + u_v (horizontal and vertical parts, already
/// through A_f^-1) that left [u_min, u_max]. Keeps the vertical part and
/// scales the horizontal one as far as it fits, else scales the vertical
/// one; reports the shares kept when the pointers are given. AllocatePlanar
/// and the fused sweep step (PlanarFlight) both call it.
Eigen::Vector2d LimitTwoRotors(const Eigen::Vector2d& u_h, const Eigen::Vector2d& u_v,
                               const RotorLimits& limits, AllocationPolicy policy,
                               double* horizontal_scale = nullptr,
                               double* vertical_scale = nullptr);

// ------------------------------------------------------------------- 3-D ---

struct XFrameAllocation {
  std::array<Eigen::Vector3d, 4> p_B_m;   ///< rotor positions in B
  std::array<Eigen::Vector3d, 4> axis_B;  ///< unit thrust directions in B
  std::array<double, 4> spin;             ///< +1 CCW, -1 CW (seen from above)
  Eigen::Matrix<double, 6, 4> A_wrench;   ///< [f_B; tau_B] per thrust
  Eigen::Matrix4d A_ctrl;                 ///< [f_B; tau_z] per thrust
  Eigen::Matrix4d A_ctrl_inv;             ///< zero when A_ctrl is singular
  Eigen::Matrix<double, 4, 3> A_f_pinv;   ///< force-only pseudo-inverse
  Eigen::Vector4d null_f;                 ///< A_f null_f = 0, unit norm
  double yaw_per_null_Nm = 0;             ///< tau_z produced by u = null_f
  double condition_number = 0;            ///< of A_ctrl
  bool invertible = false;                ///< A_ctrl: force and yaw
  bool force_full_rank = false;           ///< A_f alone (yaw may be lost)
  /// Precomputed for AllocateXFrame (constant per frame, so never per step):
  /// zero-yaw thrusts per unit body force, the left 3 columns of A_ctrl_inv
  /// (or A_f_pinv when A_ctrl is singular), and 1 / null_f (0 where
  /// null_f[i] is 0, i.e. rotor i cannot move along the null space).
  Eigen::Matrix<double, 4, 3> A_force_inv;
  Eigen::Vector4d null_f_inv;
};

/// Builds the X frame's wrench matrix from arm, tilt (radial or tangential),
/// rotor height and k_m.
XFrameAllocation MakeXFrameAllocation(const XFrameGeometry& g);

/// Rotor thrusts for a demanded body force (world-horizontal and vertical
/// parts, in B) and yaw torque tau_z (N m about body z), within limits.
Status AllocateXFrame(const XFrameAllocation& alloc, const VehicleRotors& limits,
                      AllocationPolicy policy, const Eigen::Vector3d& f_B_horizontal_N,
                      const Eigen::Vector3d& f_B_vertical_N, double tau_z_Nm, Eigen::Vector4d* u_N,
                      XFrameSaturation* report);

}  // namespace sblimp::core
