#include "sblimp/core/rigid_body_model.h"
#include "sblimp/core/motors.h"

#include <cmath>
#include <stdexcept>

namespace sblimp::core {

VehicleModel::VehicleModel(const VehicleParams& params) : params_(params) {
  const auto errors = Validate(params);
  if (!errors.empty())
    throw std::invalid_argument("invalid vehicle parameters: " + Describe(errors));
  alloc_ = MakeXFrameAllocation(params.geometry);
  inertia_B_ = {params.body.J_xx_kgm2, params.body.J_yy_kgm2, params.body.J_zz_kgm2};
  const auto& b = params.balloon;
  if (params.added_mass.enabled) {
    const double displaced_air_kg = params.drag.air_density_kgpm3 * BalloonVolume_m3(b);
    added_mass_B_kg_ = displaced_air_kg * EllipsoidAddedMassCoefficients(
                                              b.semi_axis_x_m, b.semi_axis_y_m, b.semi_axis_z_m);
  } else {
    added_mass_B_kg_.setZero();
  }
  projected_area_weights_m2_ =
      kPi * Eigen::Vector3d(b.semi_axis_y_m * b.semi_axis_z_m, b.semi_axis_x_m * b.semi_axis_z_m,
                            b.semi_axis_x_m * b.semi_axis_y_m);
}

Eigen::Vector4d VehicleModel::AppliedThrust(const RigidBodyState& x,
                                            const Eigen::Vector4d& u_cmd_N) const {
  const auto& r = params_.rotors;
  return ClampToRotorLimits(r, r.tau_motor_s > 0 ? x.thrust_N : u_cmd_N);
}

Eigen::Vector3d VehicleModel::Drag(const Eigen::Matrix3d& R_BW, const Eigen::Vector3d& v_rel_W) const {
  const auto& p = params_;
  const double area_times_speed = projected_area_weights_m2_.cwiseProduct(R_BW * v_rel_W).norm();
  const double quad = 0.5 * p.drag.air_density_kgpm3 * p.drag.drag_coefficient * area_times_speed;
  return -(p.drag.linear_Nspm + quad) * v_rel_W;
}

Eigen::Vector3d VehicleModel::DragForce_W(const Eigen::Quaterniond& q_WB,
                                          const Eigen::Vector3d& v_rel_W_mps) const {
  return Drag(q_WB.normalized().toRotationMatrix().transpose(), v_rel_W_mps);
}

Status VehicleModel::Wrench(const RigidBodyState& x, const Eigen::Vector4d& applied_thrust_N,
                            const Environment& env, BodyWrench* out) const {
  SBLIMP_REQUIRE_FINITE(x.p_W_m, "state.p_W_m");
  SBLIMP_REQUIRE_FINITE(x.v_W_mps, "state.v_W_mps");
  SBLIMP_REQUIRE_FINITE(x.q_WB.coeffs(), "state.q_WB");
  SBLIMP_REQUIRE_FINITE(x.w_B_radps, "state.w_B_radps");
  SBLIMP_REQUIRE_FINITE(applied_thrust_N, "thrust_N");
  SBLIMP_REQUIRE_FINITE(env.wind_W_mps, "env.wind_W_mps");
  if (x.q_WB.squaredNorm() < 1e-12) return Status::Reject("state.q_WB", "zero norm");
  const auto& p = params_;
  const Eigen::Matrix3d R_WB = x.q_WB.normalized().toRotationMatrix();
  const Eigen::Vector3d z_W = Eigen::Vector3d::UnitZ();

  const Eigen::Matrix3d R_BW = R_WB.transpose();

  // Rotors: thrust along each tilted axis, torque from lever arm and drag.
  const Eigen::Matrix<double, 6, 1> rotor = alloc_.A_wrench * applied_thrust_N;
  // Buoyancy at the centre of lift; gravity at the COM (no torque).
  const double weight_N = p.body.mass_kg * p.body.gravity_mps2;
  const Eigen::Vector3d r_col_B(0, 0, p.body.L_b_m);
  const Eigen::Vector3d buoyancy_B = R_BW * (p.buoyancy.f_b_N * z_W);
  // Drag relative to the air, linear plus quadratic with the ellipsoid's
  // area projected along the relative velocity: A(n)|v| = |w .* v_B|.
  const Eigen::Vector3d v_rel_W = x.v_W_mps - env.wind_W_mps;
  const Eigen::Vector3d drag_W = Drag(R_BW, v_rel_W);
  const Eigen::Vector3d r_cp_B(0, 0, p.drag.center_of_pressure_m);

  out->force_W_N = R_WB * rotor.head<3>() + (p.buoyancy.f_b_N - weight_N) * z_W + drag_W;
  out->torque_B_Nm = rotor.tail<3>() + r_col_B.cross(buoyancy_B) + r_cp_B.cross(R_BW * drag_W) -
                     p.drag.rotational_Nms * x.w_B_radps;
  return Status::Ok();
}

Status VehicleModel::Derivative(const RigidBodyState& x, const Eigen::Vector4d& u_cmd_N,
                                const Environment& env, RigidBodyDerivative* dx) const {
  SBLIMP_REQUIRE_FINITE(u_cmd_N, "u_cmd_N");
  SBLIMP_REQUIRE_FINITE(x.thrust_N, "state.thrust_N");
  const Eigen::Vector4d applied = AppliedThrust(x, u_cmd_N);
  BodyWrench w;
  const Status s = Wrench(x, applied, env, &w);
  if (!s) return s;
  const Eigen::Quaterniond q = x.q_WB.normalized();
  const Eigen::Matrix3d R_WB = q.toRotationMatrix();
  // Translational inertia m I + R diag(m_a) R^T, inverted in B where it is diagonal.
  const Eigen::Vector3d inv_mass_B =
      (Eigen::Vector3d::Constant(params_.body.mass_kg) + added_mass_B_kg_).cwiseInverse();
  dx->p_dot_mps = x.v_W_mps;
  dx->v_dot_mps2 = R_WB * inv_mass_B.cwiseProduct(R_WB.transpose() * w.force_W_N);
  const Eigen::Vector3d& J = inertia_B_;
  const Eigen::Vector3d Jw = J.cwiseProduct(x.w_B_radps);
  dx->w_dot_radps2 = (w.torque_B_Nm - x.w_B_radps.cross(Jw)).cwiseQuotient(J);
  const Eigen::Quaterniond w_quat(0, x.w_B_radps.x(), x.w_B_radps.y(), x.w_B_radps.z());
  const Eigen::Quaterniond qdot = q * w_quat;
  dx->q_dot_wxyz = 0.5 * Eigen::Vector4d(qdot.w(), qdot.x(), qdot.y(), qdot.z());
  dx->thrust_dot_Nps = MotorLagRate_Nps(params_.rotors, x.thrust_N, u_cmd_N);
  return Status::Ok();
}

Status VehicleModel::EulerStep(const RigidBodyState& x, const Eigen::Vector4d& u_cmd_N,
                               const Environment& env, double dt_s, RigidBodyState* next) const {
  if (!(dt_s > 0) || !std::isfinite(dt_s)) return Status::Reject("dt_s", "must be finite and > 0");
  RigidBodyDerivative dx;
  const Status s = Derivative(x, u_cmd_N, env, &dx);
  if (!s) return s;
  next->p_W_m = x.p_W_m + dt_s * dx.p_dot_mps;
  next->v_W_mps = x.v_W_mps + dt_s * dx.v_dot_mps2;
  const Eigen::Quaterniond q = x.q_WB.normalized();
  const Eigen::Vector4d q_next = Eigen::Vector4d(q.w(), q.x(), q.y(), q.z()) + dt_s * dx.q_dot_wxyz;
  next->q_WB = Eigen::Quaterniond(q_next[0], q_next[1], q_next[2], q_next[3]).normalized();
  next->w_B_radps = x.w_B_radps + dt_s * dx.w_dot_radps2;
  next->thrust_N = EulerStepMotorLag_N(params_.rotors, x.thrust_N, u_cmd_N, dt_s);
  return Status::Ok();
}

}  // namespace sblimp::core
