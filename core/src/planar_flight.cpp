#include "sblimp/core/planar_flight.h"

#include <cmath>
#include <stdexcept>

namespace sblimp::core {

void PlanarFlight::set_state(const PlanarState& x) {
  x_ = x;
  cos_sin_theta_ = Eigen::Vector2d(std::cos(x.theta_rad), std::sin(x.theta_rad));
  steps_since_sincos_ = 0;
}

PlanarFlight::PlanarFlight(const PlanarParams& params, const PlanarState& initial)
    : params_(params) {
  set_state(initial);
  const auto errors = Validate(params);
  if (!errors.empty())
    throw std::invalid_argument("invalid planar parameters: " + Describe(errors));
  alloc_ = MakePlanarAllocation(params.geometry);
  net_weight_N_ = params.body.mass_kg * params.body.gravity_mps2 - params.buoyancy.f_b_N;
  inv_mass_ = 1.0 / params.body.mass_kg;
  inv_J_ = 1.0 / params.body.J_theta_kgm2;
  buoyancy_arm_Nm_ = params.buoyancy.f_b_N * params.body.L_b_m;
}

}  // namespace sblimp::core
