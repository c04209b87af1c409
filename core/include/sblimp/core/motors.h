#pragma once
/// @file
/// The rotors as a physical system, written once for every model of the
/// vehicle (core's VehicleModel, the Bullet world, the estimator's lift
/// observer): each rotor's thrust follows its command through a first-order
/// lag tau_motor_s, and no rotor gives less than u_min_N or more than
/// u_max_N.

#include <Eigen/Core>
#include <cmath>

#include "sblimp/core/params.h"

namespace sblimp::core {

/// [N] The commands a rotor can give: each clamped to [u_min_N, u_max_N].
inline Eigen::Vector4d ClampToRotorLimits(const VehicleRotors& r, const Eigen::Vector4d& u_cmd_N) {
  return u_cmd_N.cwiseMax(r.u_min_N).cwiseMin(r.u_max_N);
}

/// [N/s] d(thrust)/dt of the lag toward the clamped command; 0 without a
/// lag (tau_motor_s = 0: the thrust is the clamped command).
inline Eigen::Vector4d MotorLagRate_Nps(const VehicleRotors& r, const Eigen::Vector4d& thrust_N,
                                        const Eigen::Vector4d& u_cmd_N) {
  const double tau = r.tau_motor_s;
  return tau > 0 ? Eigen::Vector4d((ClampToRotorLimits(r, u_cmd_N) - thrust_N) / tau)
                 : Eigen::Vector4d::Zero();
}

/// [N] The thrust one explicit Euler step of dt_s later. A lag faster than
/// the step would overshoot under Euler; past dt_s >= tau the thrust simply
/// reaches its target.
inline Eigen::Vector4d EulerStepMotorLag_N(const VehicleRotors& r, const Eigen::Vector4d& thrust_N,
                                           const Eigen::Vector4d& u_cmd_N, double dt_s) {
  if (r.tau_motor_s > dt_s) return thrust_N + dt_s * MotorLagRate_Nps(r, thrust_N, u_cmd_N);
  return ClampToRotorLimits(r, u_cmd_N);
}

/// The share of the way from thrust to command the lag covers in dt_s,
/// exactly: 1 - exp(-dt/tau) (1 without a lag). A filter's gain, for an
/// observer that models the lag on commands it knows are within limits.
inline double MotorLagGain(double tau_motor_s, double dt_s) {
  return tau_motor_s > 0 ? 1.0 - std::exp(-dt_s / tau_motor_s) : 1.0;
}

}  // namespace sblimp::core
