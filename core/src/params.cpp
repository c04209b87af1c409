#include "sblimp/core/params.h"

#include <cmath>
#include <sstream>

namespace sblimp::core {
namespace {

// Builds one table row; the lambda reaches the field.
#define SBLIMP_PARAM(P, NAME, FIELD, UNIT, MIN, MAX, DOC)              \
  ParamSpec<P> {                                                       \
    NAME, UNIT, MIN, MAX, DOC, [](P& p) -> double& { return p.FIELD; } \
  }

template <typename P>
void CheckTable(const std::vector<ParamSpec<P>>& table, const P& p,
                std::vector<ParamError>* errors) {
  for (const auto& spec : table) {
    const double v = spec.get(p);
    std::ostringstream msg;
    if (!std::isfinite(v)) {
      msg << "is " << v << ", must be a finite number of " << spec.unit;
    } else if (v < spec.min || v > spec.max) {
      msg << "= " << v << " " << spec.unit << " is outside [" << spec.min << ", " << spec.max
          << "] (" << spec.doc << ")";
    } else {
      continue;
    }
    errors->push_back({spec.name, msg.str()});
  }
}

void CheckLimits(double u_min, double u_max, std::vector<ParamError>* errors) {
  if (std::isfinite(u_min) && std::isfinite(u_max) && !(u_min < u_max))
    errors->push_back({"rotor.u_max_N", "must be greater than rotor.u_min_N"});
}

}  // namespace

const std::vector<ParamSpec<PlanarParams>>& PlanarParamTable() {
  using P = PlanarParams;
  static const std::vector<ParamSpec<P>> table = {
      SBLIMP_PARAM(P, "body.mass_kg", body.mass_kg, "kg", 1e-3, 10.0,
                   "vehicle mass without helium"),
      SBLIMP_PARAM(P, "body.L_b_m", body.L_b_m, "m", 0.0, 5.0,
                   "centre of lift above the centre of mass"),
      SBLIMP_PARAM(P, "body.J_theta_kgm2", body.J_theta_kgm2, "kg m^2", 1e-6, 10.0,
                   "pitch inertia"),
      SBLIMP_PARAM(P, "body.gravity_mps2", body.gravity_mps2, "m/s^2", 0.0, 30.0, "gravity"),
      SBLIMP_PARAM(P, "buoyancy.f_b_N", buoyancy.f_b_N, "N", 0.0, 100.0, "net lift of the balloon"),
      SBLIMP_PARAM(P, "drag.x_Nspm", drag.x_Nspm, "N s/m", 0.0, 10.0, "horizontal linear drag d_x"),
      SBLIMP_PARAM(P, "drag.z_Nspm", drag.z_Nspm, "N s/m", 0.0, 10.0, "vertical linear drag d_z"),
      SBLIMP_PARAM(P, "drag.tau_Nms", drag.tau_Nms, "N m s", 0.0, 10.0, "rotational drag d_tau"),
      SBLIMP_PARAM(P, "rotor.u_min_N", rotor_limits.u_min_N, "N", -10.0, 10.0,
                   "lowest rotor thrust"),
      SBLIMP_PARAM(P, "rotor.u_max_N", rotor_limits.u_max_N, "N", 0.0, 10.0,
                   "highest rotor thrust"),
      SBLIMP_PARAM(P, "rotor.eta_deg", geometry.eta_deg, "deg", -89.9, 89.9,
                   "rotor tilt from body z"),
      SBLIMP_PARAM(P, "rotor.a_x_m", geometry.a_x_m, "m", 1e-4, 1.0, "horizontal rotor offset"),
      SBLIMP_PARAM(P, "rotor.a_z_m", geometry.a_z_m, "m", -1.0, 1.0, "vertical rotor offset"),
      SBLIMP_PARAM(P, "gains.k_vx_Nspm", gains.k_vx_Nspm, "N s/m", 0.0, 100.0,
                   "horizontal velocity gain"),
      SBLIMP_PARAM(P, "gains.k_vz_Nspm", gains.k_vz_Nspm, "N s/m", 0.0, 100.0,
                   "vertical velocity gain"),
  };
  return table;
}

const std::vector<ParamSpec<VehicleParams>>& VehicleParamTable() {
  using P = VehicleParams;
  static const std::vector<ParamSpec<P>> table = {
      SBLIMP_PARAM(P, "body.mass_kg", body.mass_kg, "kg", 1e-3, 10.0,
                   "vehicle mass without helium"),
      SBLIMP_PARAM(P, "body.L_b_m", body.L_b_m, "m", 0.0, 5.0,
                   "centre of lift above the centre of mass"),
      SBLIMP_PARAM(P, "body.J_xx_kgm2", body.J_xx_kgm2, "kg m^2", 1e-6, 10.0, "roll inertia"),
      SBLIMP_PARAM(P, "body.J_yy_kgm2", body.J_yy_kgm2, "kg m^2", 1e-6, 10.0, "pitch inertia"),
      SBLIMP_PARAM(P, "body.J_zz_kgm2", body.J_zz_kgm2, "kg m^2", 1e-6, 10.0, "yaw inertia"),
      SBLIMP_PARAM(P, "body.gravity_mps2", body.gravity_mps2, "m/s^2", 0.0, 30.0, "gravity"),
      SBLIMP_PARAM(P, "buoyancy.f_b_N", buoyancy.f_b_N, "N", 0.0, 100.0, "net lift of the balloon"),
      SBLIMP_PARAM(P, "balloon.semi_axis_x_m", balloon.semi_axis_x_m, "m", 0.01, 10.0,
                   "balloon semi-axis along body x"),
      SBLIMP_PARAM(P, "balloon.semi_axis_y_m", balloon.semi_axis_y_m, "m", 0.01, 10.0,
                   "balloon semi-axis along body y"),
      SBLIMP_PARAM(P, "balloon.semi_axis_z_m", balloon.semi_axis_z_m, "m", 0.01, 10.0,
                   "balloon semi-axis along body z"),
      SBLIMP_PARAM(P, "gondola.radius_m", gondola.radius_m, "m", 0.005, 1.0,
                   "gondola collision cylinder radius (the prop guards' reach)"),
      SBLIMP_PARAM(P, "gondola.half_height_m", gondola.half_height_m, "m", 0.002, 0.5,
                   "gondola collision cylinder half height along body z"),
      SBLIMP_PARAM(P, "gondola.center_z_m", gondola.center_z_m, "m", -5.0, 5.0,
                   "gondola collision cylinder centre above the COM along body z"),
      SBLIMP_PARAM(P, "drag.linear_Nspm", drag.linear_Nspm, "N s/m", 0.0, 10.0,
                   "linear translational drag"),
      SBLIMP_PARAM(P, "drag.rotational_Nms", drag.rotational_Nms, "N m s", 0.0, 10.0,
                   "rotational drag"),
      SBLIMP_PARAM(P, "drag.air_density_kgpm3", drag.air_density_kgpm3, "kg/m^3", 0.0, 2.0,
                   "air density"),
      SBLIMP_PARAM(P, "drag.drag_coefficient", drag.drag_coefficient, "1", 0.0, 3.0,
                   "balloon drag coefficient C_d (0: no quadratic drag)"),
      SBLIMP_PARAM(P, "drag.center_of_pressure_m", drag.center_of_pressure_m, "m", -5.0, 5.0,
                   "height of the drag's point of action above the COM"),
      SBLIMP_PARAM(P, "rotor.arm_m", geometry.arm_m, "m", 1e-3, 1.0, "rotor distance from body z"),
      SBLIMP_PARAM(P, "rotor.a_z_m", geometry.a_z_m, "m", -1.0, 1.0,
                   "rotor height relative to the COM"),
      SBLIMP_PARAM(P, "rotor.eta_deg", geometry.eta_deg, "deg", -89.9, 89.9,
                   "rotor tilt from body z"),
      SBLIMP_PARAM(P, "rotor.k_m_m", geometry.k_m_m, "N m/N", 0.0, 0.1,
                   "rotor drag torque per thrust"),
      SBLIMP_PARAM(P, "rotor.u_min_N", rotors.u_min_N, "N", -10.0, 10.0, "lowest rotor thrust"),
      SBLIMP_PARAM(P, "rotor.u_max_N", rotors.u_max_N, "N", 0.0, 10.0, "highest rotor thrust"),
      SBLIMP_PARAM(P, "rotor.tau_motor_s", rotors.tau_motor_s, "s", 0.0, 1.0,
                   "motor lag time constant"),
      SBLIMP_PARAM(P, "gains.k_vxy_Nspm", gains.k_vxy_Nspm, "N s/m", 0.0, 100.0,
                   "horizontal velocity gain"),
      SBLIMP_PARAM(P, "gains.k_vz_Nspm", gains.k_vz_Nspm, "N s/m", 0.0, 100.0,
                   "vertical velocity gain"),
      SBLIMP_PARAM(P, "gains.k_p_per_s", gains.k_p_per_s, "1/s", 0.0, 100.0, "position gain"),
      SBLIMP_PARAM(P, "gains.max_speed_mps", gains.max_speed_mps, "m/s", 1e-3, 20.0,
                   "tracking loop speed bound"),
      SBLIMP_PARAM(P, "gains.k_yaw_Nmprad", gains.k_yaw_Nmprad, "N m/rad", 0.0, 10.0, "yaw gain"),
      SBLIMP_PARAM(P, "gains.k_yaw_rate_Nmsprad", gains.k_yaw_rate_Nmsprad, "N m s/rad", 0.0, 10.0,
                   "yaw rate gain"),
      SBLIMP_PARAM(P, "gains.drag_feedforward", gains.drag_feedforward, "-", 0.0, 1.0,
                   "share of the reference's drag fed forward (tracking loop)"),
  };
  return table;
}

#undef SBLIMP_PARAM

std::vector<ParamError> Validate(const PlanarParams& p) {
  std::vector<ParamError> errors;
  CheckTable(PlanarParamTable(), p, &errors);
  CheckLimits(p.rotor_limits.u_min_N, p.rotor_limits.u_max_N, &errors);
  if (p.geometry.eta_deg == 0.0)
    errors.push_back({"rotor.eta_deg", "must not be 0: untilted rotors make A_f singular"});
  return errors;
}

std::vector<ParamError> Validate(const VehicleParams& p) {
  std::vector<ParamError> errors;
  CheckTable(VehicleParamTable(), p, &errors);
  CheckLimits(p.rotors.u_min_N, p.rotors.u_max_N, &errors);
  if (p.geometry.eta_deg == 0.0)
    errors.push_back(
        {"rotor.eta_deg", "must not be 0: untilted rotors cannot make horizontal force"});
  return errors;
}

std::string Describe(const std::vector<ParamError>& errors) {
  std::string out;
  for (const auto& e : errors) {
    if (!out.empty()) out += "; ";
    out += e.field + " " + e.message;
  }
  return out;
}

double BalloonVolume_m3(const BalloonShape& b) {
  return 4.0 / 3.0 * kPi * b.semi_axis_x_m * b.semi_axis_y_m * b.semi_axis_z_m;
}

Eigen::Vector3d EllipsoidAddedMassCoefficients(double a_m, double b_m, double c_m) {
  // Lamb (Hydrodynamics, sec. 373): alpha0 = abc * int_0^inf dl / ((a^2+l) D),
  // D = sqrt((a^2+l)(b^2+l)(c^2+l)), and k = alpha0 / (2 - alpha0); likewise
  // for beta0 (b) and gamma0 (c). The substitution l = s^2/(1-s)^2 maps
  // [0, inf) onto [0, 1) with an integrand that vanishes at both ends.
  const double a2 = a_m * a_m, b2 = b_m * b_m, c2 = c_m * c_m;
  const int n = 4000;  // Simpson intervals (even); converged to ~1e-10
  Eigen::Vector3d integral = Eigen::Vector3d::Zero();
  for (int i = 0; i <= n; ++i) {
    const double s = static_cast<double>(i) / n;
    if (i == n) break;  // integrand -> 0 at s = 1
    const double one_minus = 1.0 - s;
    const double l = s * s / (one_minus * one_minus);
    const double dl_ds = 2.0 * s / (one_minus * one_minus * one_minus);
    const double D = std::sqrt((a2 + l) * (b2 + l) * (c2 + l));
    const double w = (i == 0) ? 1.0 : (i % 2 ? 4.0 : 2.0);
    integral += w * dl_ds / D * Eigen::Vector3d(1.0 / (a2 + l), 1.0 / (b2 + l), 1.0 / (c2 + l));
  }
  const Eigen::Vector3d alpha = a_m * b_m * c_m * integral / (3.0 * n);
  return alpha.array() / (2.0 - alpha.array());
}

}  // namespace sblimp::core
