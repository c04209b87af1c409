#pragma once
/// @file
/// The SBlimp controllers: translational feedback linearization that never
/// controls attitude (paper eqs. u and w), so the blimp tracks a velocity
/// whatever its heading and swings while it does.
///
///   f_W = (m g - f_b) z + K_v (v_d - v)          (the demanded world force)
///   u   = allocate(R_BW f_W)                     (= m A_f^-1 R^T((g - f_b/m) z + w))
/// with w = K_v (v_d - v) / m, K_v a force gain in N s/m (docs/model.md slip 2),
/// so the closed loop is m v' = K_v (v_d - v) - D v (eq. 2DposDynamics).
///
/// Every controller has the same call shape, as every Crazyflie controller
/// does: construct from the (believed) parameters, then
///   Status Update(const State& estimate, const Setpoint& sp, Output* out) const;
/// which returns a rejection (and leaves *out untouched) for non-finite
/// input, and allocates nothing. Controllers hold no mutable state.
///
///  - PlanarVelocityController: the paper's planar controller.
///  - VelocityController: the 3-D version, with a yaw PD loop on the yaw
///    torque (the allocation's lowest priority).
///  - TrackingController: position/trajectory outer loop
///    v_d = v_ref + K_p (r_ref - r), bounded by max_speed, with the
///    reference's acceleration and (gains.drag_feedforward of) the believed
///    drag at the reference velocity as feedforward,
///    a_ff = a_ref - drag(v_ref) / m, around the 3-D velocity controller.
///    Without the drag term a circle at 0.31 m/s lags ~9 cm behind its
///    reference (the velocity loop needs an error to hold the drag).

#include <Eigen/Core>

#include "sblimp/core/allocation.h"
#include "sblimp/core/params.h"
#include "sblimp/core/planar_model.h"
#include "sblimp/core/rigid_body_model.h"
#include "sblimp/core/status.h"
#include "sblimp/core/trajectory.h"

namespace sblimp::core {

// ---------------------------------------------------------------- planar ---

struct PlanarVelocitySetpoint {
  Eigen::Vector2d v_W_mps = Eigen::Vector2d::Zero();
};

struct PlanarControlOutput {
  Eigen::Vector2d u_N = Eigen::Vector2d::Zero();    ///< rotor thrusts, within limits
  Eigen::Vector2d f_W_N = Eigen::Vector2d::Zero();  ///< demanded world force
  PlanarSaturation saturation;                      ///< what the limits did
};

class PlanarVelocityController {
 public:
  /// Throws std::invalid_argument naming the bad field for invalid params.
  explicit PlanarVelocityController(const PlanarParams& believed);

  Status Update(const PlanarState& x, const PlanarVelocitySetpoint& sp,
                PlanarControlOutput* out) const;

  const PlanarAllocation& allocation() const { return alloc_; }

 private:
  PlanarParams params_;
  PlanarAllocation alloc_;
};

// ------------------------------------------------------------------- 3-D ---

/// Desired velocity and heading: what a Crazyflie's velocity_world takes,
/// plus an optional acceleration feedforward (w = K_v (v_d - v)/m + a_ff).
struct VelocitySetpoint {
  Eigen::Vector3d v_W_mps = Eigen::Vector3d::Zero();
  Eigen::Vector3d a_ff_W_mps2 = Eigen::Vector3d::Zero();
  double yaw_rad = 0;
  double yaw_rate_radps = 0;
};

struct ControlOutput {
  Eigen::Vector4d u_N = Eigen::Vector4d::Zero();    ///< rotor thrusts, within limits
  Eigen::Vector3d f_W_N = Eigen::Vector3d::Zero();  ///< demanded world force
  double tau_z_Nm = 0;                              ///< demanded yaw torque
  XFrameSaturation saturation;
};

class VelocityController {
 public:
  explicit VelocityController(const VehicleParams& believed);

  /// `x` is the estimate; its thrust_N field is not used.
  Status Update(const RigidBodyState& x, const VelocitySetpoint& sp, ControlOutput* out) const;

  const XFrameAllocation& allocation() const { return alloc_; }
  const VehicleParams& params() const { return params_; }

 private:
  VehicleParams params_;
  XFrameAllocation alloc_;
};

class TrackingController {
 public:
  explicit TrackingController(const VehicleParams& believed);

  /// The outer loop alone: the velocity setpoint for the reference, which
  /// is what hardware with the SBlimp controller on board takes.
  Status VelocityFor(const RigidBodyState& x, const TrajectorySample& ref,
                     VelocitySetpoint* v_d) const;
  /// Outer and inner loop: rotor thrusts for the reference.
  Status Update(const RigidBodyState& x, const TrajectorySample& ref, ControlOutput* out) const;

  const VelocityController& inner() const { return inner_; }

 private:
  VelocityController inner_;
  VehicleModel model_;  // the believed drag, for the feedforward
};

/// Yaw (rad) of q_WB: rotation about world z, in (-pi, pi].
double YawOf(const Eigen::Quaterniond& q_WB);

// -------------------------------------------------------- loop analysis ---

/// Stability margins of one velocity axis with motor lag and a pure delay:
///   L(s) = k e^{-s T} / ((tau s + 1)(m s + d)).
struct LoopMargins {
  double crossover_radps;   ///< |L| = 1 (0 when |L| < 1 everywhere)
  double phase_margin_deg;  ///< 180 + arg L at crossover (180 when none)
  double gain_margin_db;    ///< -20 log10 |L| where arg L = -180 deg
};
LoopMargins VelocityLoopMargins(double k_Nspm, double mass_kg, double drag_Nspm, double tau_motor_s,
                                double delay_s);

}  // namespace sblimp::core
