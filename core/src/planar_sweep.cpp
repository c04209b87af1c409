#include "sblimp/core/planar_sweep.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <sstream>
#include <utility>

namespace sblimp::core {
namespace {

// Refresh the incrementally rotated reference from an exact sincos this
// often, so rounding cannot accumulate over long runs.
constexpr long kFreshReferenceEvery = 4096;

}  // namespace

const std::vector<ParamSpec<SweepPoint>>& SweepParamTable() {
  static const std::vector<ParamSpec<SweepPoint>> table = [] {
    std::vector<ParamSpec<SweepPoint>> t;
    for (const auto& spec : PlanarParamTable()) {
      ParamSpec<SweepPoint> row;
      row.name = spec.name;
      row.unit = spec.unit;
      row.min = spec.min;
      row.max = spec.max;
      row.doc = spec.doc;
      row.ref = [inner = spec.ref](SweepPoint& p) -> double& { return inner(p.vehicle); };
      t.push_back(std::move(row));
    }
    t.push_back({"protocol.radius_m", "m", 1e-3, 100.0, "circle radius",
                 [](SweepPoint& p) -> double& { return p.protocol.radius_m; }});
    t.push_back({"protocol.speed_mps", "m/s", 1e-4, 10.0, "speed along the circle",
                 [](SweepPoint& p) -> double& { return p.protocol.speed_mps; }});
    t.push_back({"protocol.duration_s", "s", 1e-3, 1e5, "flight time",
                 [](SweepPoint& p) -> double& { return p.protocol.duration_s; }});
    t.push_back({"protocol.dt_s", "s", 1e-6, 0.1, "integration and control step",
                 [](SweepPoint& p) -> double& { return p.protocol.dt_s; }});
    return t;
  }();
  return table;
}

std::vector<ParamError> Validate(const SweepPoint& point) {
  std::vector<ParamError> errors = Validate(point.vehicle);
  for (const auto& spec : SweepParamTable()) {
    if (std::string(spec.name).rfind("protocol.", 0) != 0) continue;
    const double v = spec.get(point);
    if (!std::isfinite(v) || v < spec.min || v > spec.max) {
      std::ostringstream msg;
      msg << "= " << v << " " << spec.unit << " is outside [" << spec.min << ", " << spec.max
          << "] (" << spec.doc << ")";
      errors.push_back({spec.name, msg.str()});
    }
  }
  const auto& pr = point.protocol;
  if (errors.empty() && pr.duration_s / pr.dt_s > 1e9)
    errors.push_back({"protocol.dt_s", "gives more than 1e9 steps for protocol.duration_s"});
  return errors;
}

PlanarParams ReproductionSet() { return PlanarParams{}; }

PlanarParams VehicleCutSet() {
  const VehicleParams v;
  PlanarParams p;
  p.body.mass_kg = v.body.mass_kg;
  p.body.L_b_m = 0.3;  // the paper's simulations
  p.body.J_theta_kgm2 = v.body.J_yy_kgm2;
  p.body.gravity_mps2 = v.body.gravity_mps2;
  p.buoyancy = v.buoyancy;
  p.drag.x_Nspm = p.drag.z_Nspm = v.drag.linear_Nspm;
  p.drag.tau_Nms = v.drag.rotational_Nms;
  p.rotor_limits = {v.rotors.u_min_N, v.rotors.u_max_N};
  p.geometry = {v.geometry.eta_deg, v.geometry.arm_m, v.geometry.a_z_m};
  return p;
}

std::optional<PlanarParams> NamedParamSet(const std::string& name) {
  if (name == "reproduction") return ReproductionSet();
  if (name == "vehicle-cut") return VehicleCutSet();
  return std::nullopt;
}

namespace {

// Four runs of equal length stepped in lockstep, each quantity laid out by
// lane so that one operation covers all four (two SSE2 packets): the
// "vectorizing across runs" a sweep wants. The arithmetic is that of
// PlanarFlight::Step, operation for operation and in the same order
// (planar_sweep_test holds the runs to the modular controller and plant);
// the rare branches (rotor limits, a fresh sincos, a fresh reference) are
// taken per lane in scalar code. Lanes never mix: a run's result does not
// depend on its neighbours.
class CircleRuns4 {
 public:
  using A = Eigen::Array<double, 4, 1>;

  explicit CircleRuns4(const SweepPoint* points) {
    for (int k = 0; k < 4; ++k) {
      const SweepPoint& pt = points[k];
      const PlanarFlight flight(pt.vehicle);  // the same folding Step uses
      const auto f = flight.folded();
      const auto& a = flight.allocation();
      const auto& p = pt.vehicle;
      kx_[k] = p.gains.k_vx_Nspm;
      kz_[k] = p.gains.k_vz_Nspm;
      weight_[k] = f.net_weight_N;
      inv_m_[k] = f.inv_mass_per_kg;
      inv_J_[k] = f.inv_J_per_kgm2;
      arm_[k] = f.buoyancy_arm_Nm;
      drag_x_[k] = p.drag.x_Nspm;
      drag_z_[k] = p.drag.z_Nspm;
      drag_tau_[k] = p.drag.tau_Nms;
      lo_[k] = p.rotor_limits.u_min_N;
      hi_[k] = p.rotor_limits.u_max_N;
      ai00_[k] = a.A_f_inv(0, 0), ai01_[k] = a.A_f_inv(0, 1);
      ai10_[k] = a.A_f_inv(1, 0), ai11_[k] = a.A_f_inv(1, 1);
      af00_[k] = a.A_f(0, 0), af01_[k] = a.A_f(0, 1), af10_[k] = a.A_f(1, 0), af11_[k] = a.A_f(1, 1);
      at0_[k] = a.A_tau(0), at1_[k] = a.A_tau(1);
      limits_[k] = p.rotor_limits;
      policy_[k] = p.allocation;
      const auto& pr = pt.protocol;
      v_[k] = pr.speed_mps;
      R_[k] = pr.radius_m;
      dt_[k] = pr.dt_s;
      dphi_[k] = v_[k] * dt_[k] / R_[k];
      cos_dphi_[k] = std::cos(dphi_[k]);
      sin_dphi_[k] = std::sin(dphi_[k]);
      x_[k] = pr.radius_m;  // on the path, at its reference velocity
      vz_[k] = pr.speed_mps;
    }
    steps_ = std::lround(points[0].protocol.duration_s / points[0].protocol.dt_s);
    min_error_ = min_demand_ = A::Constant(std::numeric_limits<double>::infinity());
    max_demand_ = A::Constant(-std::numeric_limits<double>::infinity());
  }

  void Fly() {
    for (long n = 0; n < steps_; ++n) Step(n);
  }

  RunMetrics Finish(int k) const {
    RunMetrics m;
    const double n = static_cast<double>(std::max(1L, steps_));
    m.steps = steps_;
    m.max_velocity_error_mps = max_error_[k];
    m.min_velocity_error_mps = min_error_[k];
    m.mean_velocity_error_mps = sum_error_[k] / n;
    m.max_pitch_deg = max_pitch_[k] / kDegToRad;
    m.mean_pitch_deg = sum_pitch_[k] / n / kDegToRad;
    m.below_min_share = static_cast<double>(below_[k]) / n;
    m.above_max_share = static_cast<double>(above_[k]) / n;
    m.saturated = saturated_[k];
    m.first_saturation_s = first_saturation_s_[k];
    m.first_saturation_below_min = first_below_[k];
    m.first_saturation_above_max = first_above_[k];
    m.min_rotor_demand_N = min_demand_[k];
    m.max_rotor_demand_N = max_demand_[k];
    m.height_change_m = z_[k] - R_[k] * ref_s_[k];
    if (steps_ == 0) m.min_velocity_error_mps = m.min_rotor_demand_N = m.max_rotor_demand_N = 0;
    return m;
  }

 private:
  [[gnu::always_inline]] void Step(long n) {
    const A c = cos_th_, s = sin_th_;
    // The attitude's matrices A_f^-1 R_BW and R_WB A_f, as PlanarFlight::Step.
    const A g00 = ai00_ * c - ai01_ * s, g01 = ai00_ * s + ai01_ * c;
    const A g10 = ai10_ * c - ai11_ * s, g11 = ai10_ * s + ai11_ * c;
    const A p00 = c * af00_ - s * af10_, p01 = c * af01_ - s * af11_;
    const A p10 = s * af00_ + c * af10_, p11 = s * af01_ + c * af11_;
    // Controller, as PlanarFlight::Step.
    const A vdx = -v_ * ref_s_, vdz = v_ * ref_c_;
    const A fx = kx_ * (vdx - vx_);
    const A fz = weight_ + kz_ * (vdz - vz_);
    A u0 = g00 * fx + g01 * fz;
    A u1 = g10 * fx + g11 * fz;
    const A dmin = u1.min(u0), dmax = u0.max(u1);  // std::min/max's operand order
    min_demand_ = dmin.min(min_demand_);
    max_demand_ = max_demand_.max(dmax);
    const auto below = dmin < lo_, above = dmax > hi_;
    if ((below || above).any()) {
      for (int k = 0; k < 4; ++k) {
        if (!below[k] && !above[k]) continue;
        below_[k] += below[k];
        above_[k] += above[k];
        if (!saturated_[k]) {
          saturated_[k] = true;
          first_saturation_s_[k] = static_cast<double>(n) * dt_[k];
          first_below_[k] = below[k];
          first_above_[k] = above[k];
        }
        const Eigen::Vector2d u =
            LimitTwoRotors(Eigen::Vector2d(g00[k] * fx[k], g10[k] * fx[k]),
                           Eigen::Vector2d(g01[k] * fz[k], g11[k] * fz[k]), limits_[k], policy_[k]);
        u0[k] = u[0];
        u1[k] = u[1];
      }
    }
    // Plant, as PlanarFlight::Step.
    const A twx = p00 * u0 + p01 * u1, twz = p10 * u0 + p11 * u1;
    const A dt_per_m = dt_ * inv_m_;
    const A dvx = dt_per_m * (twx - drag_x_ * vx_);
    const A dvz = dt_per_m * (twz - (drag_z_ * vz_ + weight_));
    const A th_ddot = (-drag_tau_ * th_dot_ - arm_ * s + (at0_ * u0 + at1_ * u1)) * inv_J_;
    x_ += dt_ * vx_;
    z_ += dt_ * vz_;
    vx_ += dvx;
    vz_ += dvz;
    const A d = dt_ * th_dot_;
    th_ += d;
    th_dot_ += dt_ * th_ddot;
    // Attitude, as PlanarFlight::TurnAttitude.
    const A d2 = d * d;
    const A sin_d = d - d * d2 * (1.0 / 6);
    const A cos_d = 1 - d2 * (0.5 - d2 * (1.0 / 24));
    cos_th_ = c * cos_d - s * sin_d;
    sin_th_ = s * cos_d + c * sin_d;
    for (int k = 0; k < 4; ++k) {
      const bool wrapped = th_[k] > kPi || th_[k] <= -kPi;
      if (wrapped) th_[k] = WrapAngle(th_[k]);
      if (wrapped || !(std::abs(d[k]) <= 1e-3) || ++since_sincos_[k] >= 4096) {
        cos_th_[k] = std::cos(th_[k]);
        sin_th_[k] = std::sin(th_[k]);
        since_sincos_[k] = 0;
      }
    }
    // The reference at t_{n+1}: rotated incrementally, refreshed exactly
    // every kFreshReferenceEvery steps so rounding cannot accumulate; then
    // the metrics against it.
    if (--until_fresh_ == 0) {
      until_fresh_ = kFreshReferenceEvery;
      for (int k = 0; k < 4; ++k) {
        const double phi = static_cast<double>(n + 1) * dphi_[k];
        ref_c_[k] = std::cos(phi);
        ref_s_[k] = std::sin(phi);
      }
    } else {
      const A c_next = ref_c_ * cos_dphi_ - ref_s_ * sin_dphi_;
      ref_s_ = ref_s_ * cos_dphi_ + ref_c_ * sin_dphi_;
      ref_c_ = c_next;
    }
    const A ex = -v_ * ref_s_ - vx_, ez = v_ * ref_c_ - vz_;
    const A error = (ex * ex + ez * ez).sqrt();
    const A pitch = th_.abs();
    sum_error_ += error;
    sum_pitch_ += pitch;
    max_error_ = max_error_.max(error);
    min_error_ = error.min(min_error_);
    max_pitch_ = max_pitch_.max(pitch);
  }

  // Per-lane constants.
  A kx_, kz_, weight_, inv_m_, inv_J_, arm_, drag_x_, drag_z_, drag_tau_, lo_, hi_;
  A ai00_, ai01_, ai10_, ai11_, af00_, af01_, af10_, af11_, at0_, at1_;
  A v_, R_, dt_, dphi_, cos_dphi_, sin_dphi_;
  RotorLimits limits_[4];
  AllocationPolicy policy_[4];
  long steps_ = 0;
  // Per-lane state: the blimp, its attitude's cos and sin, the reference.
  A x_ = A::Zero(), z_ = A::Zero(), vx_ = A::Zero(), vz_ = A::Zero();
  A th_ = A::Zero(), th_dot_ = A::Zero(), cos_th_ = A::Ones(), sin_th_ = A::Zero();
  A ref_c_ = A::Ones(), ref_s_ = A::Zero();
  unsigned since_sincos_[4] = {0, 0, 0, 0};
  long until_fresh_ = kFreshReferenceEvery;
  // Per-lane metrics.
  A sum_error_ = A::Zero(), sum_pitch_ = A::Zero(), max_error_ = A::Zero(), min_error_;
  A max_pitch_ = A::Zero(), min_demand_, max_demand_;
  long below_[4] = {0, 0, 0, 0}, above_[4] = {0, 0, 0, 0};
  bool saturated_[4] = {false, false, false, false};
  bool first_below_[4] = {false, false, false, false}, first_above_[4] = {false, false, false, false};
  double first_saturation_s_[4] = {0, 0, 0, 0};
};

}  // namespace

Status FlyCircle(const SweepPoint& point, RunMetrics* out) {
  return FlyCircles(&point, 1, out);
}

Status FlyCircles(const SweepPoint* points, std::size_t count, RunMetrics* out) {
  for (std::size_t i = 0; i < count; ++i)
    if (!Validate(points[i]).empty()) return Status::Reject("point", "invalid (see Validate)");
  auto steps_of = [](const SweepPoint& p) {
    return std::lround(p.protocol.duration_s / p.protocol.dt_s);
  };
  for (std::size_t first = 0; first < count;) {
    // Up to four consecutive runs of the same length; a short group is
    // padded with copies of its first run, whose results are dropped.
    std::size_t width = 1;
    while (width < 4 && first + width < count &&
           steps_of(points[first + width]) == steps_of(points[first]))
      ++width;
    SweepPoint group[4];
    for (std::size_t k = 0; k < 4; ++k) group[k] = points[first + (k < width ? k : 0)];
    auto runs = std::make_unique<CircleRuns4>(group);
    runs->Fly();
    for (std::size_t k = 0; k < width; ++k) out[first + k] = runs->Finish(static_cast<int>(k));
    first += width;
  }
  return Status::Ok();
}

std::vector<ParamError> Validate(const SweepRange& range, std::size_t max_runs) {
  std::vector<ParamError> errors;
  const std::string field = "sweep " + range.param;
  const ParamSpec<SweepPoint>* spec = FindParam(SweepParamTable(), range.param);
  if (!spec) {
    errors.push_back({range.param, "is not a parameter (sblimp-sweep --list names them)"});
    return errors;
  }
  if (!std::isfinite(range.start) || !std::isfinite(range.stop) || !std::isfinite(range.step)) {
    errors.push_back({field, "start, stop and step must be finite numbers"});
    return errors;
  }
  if (!(range.step > 0)) errors.push_back({field, "step must be > 0"});
  if (range.start > range.stop) errors.push_back({field, "start is above stop (an inverted range)"});
  for (double bound : {range.start, range.stop})
    if (bound < spec->min || bound > spec->max) {
      std::ostringstream msg;
      msg << "value " << bound << " " << spec->unit << " is outside [" << spec->min << ", "
          << spec->max << "] (" << spec->doc << ")";
      errors.push_back({field, msg.str()});
    }
  if (errors.empty() && (range.stop - range.start) / range.step + 1 > static_cast<double>(max_runs))
    errors.push_back({field, "has more than " + std::to_string(max_runs) + " values"});
  return errors;
}

std::vector<double> Values(const SweepRange& range) {
  std::vector<double> values;
  const long count = static_cast<long>(std::floor((range.stop - range.start) / range.step + 1e-9)) + 1;
  values.reserve(static_cast<std::size_t>(std::max(0L, count)));
  for (long i = 0; i < count; ++i) {
    double value = range.start + static_cast<double>(i) * range.step;
    // Print-friendly values: 0.01 * 29 is 0.29000000000000004 otherwise.
    const double scale = 1e12;
    value = std::round(value * scale) / scale;
    values.push_back(std::min(value, range.stop));
  }
  return values;
}

const std::vector<Preset>& Presets() {
  // The paper's studies: m = 0.06 kg, f_b = 0.55 N, L_b = 0.3 m after the
  // L_b study, 0.1 m/s unless the speed is what is swept.
  static const std::vector<Preset> presets = {
      {"lb", "distance L_b from the centre of mass to the centre of lift, at 0.1 m/s",
       {"body.L_b_m", 0.01, 1.00, 0.01},
       [](SweepPoint*) {}},
      {"mass", "vehicle mass, L_b = 0.3 m, at 0.1 m/s",
       {"body.mass_kg", 0.050, 0.100, 0.001},
       [](SweepPoint* p) { p->vehicle.body.L_b_m = 0.3; }},
      {"speed", "speed along the circle, L_b = 0.3 m",
       {"protocol.speed_mps", 0.01, 2.00, 0.01},
       [](SweepPoint* p) { p->vehicle.body.L_b_m = 0.3; }},
  };
  return presets;
}

const Preset* FindPreset(const std::string& name) {
  for (const auto& p : Presets())
    if (p.name == name) return &p;
  return nullptr;
}

SweepFindings Summarize(const std::vector<double>& values, const std::vector<SweepPoint>& points,
                        const std::vector<RunMetrics>& runs, const FindingsOptions& options) {
  SweepFindings f;
  const std::size_t n = std::min({values.size(), points.size(), runs.size()});
  for (std::size_t i = 0; i < n; ++i)
    if (runs[i].saturated) {
      f.first_saturation_value = values[i];
      f.first_saturation_below_min = runs[i].first_saturation_below_min;
      f.first_saturation_above_max = runs[i].first_saturation_above_max;
      break;
    }
  // Tracking is lost for good from the first value after the last run that
  // still tracked.
  std::optional<std::size_t> lost_from;
  for (std::size_t i = n; i-- > 0;) {
    const bool lost =
        runs[i].mean_velocity_error_mps > options.lost_share * points[i].protocol.speed_mps;
    if (!lost) break;
    lost_from = i;
  }
  if (lost_from) f.tracking_lost_value = values[*lost_from];
  // The widest run of values holding height.
  std::size_t best_begin = 0, best_len = 0;
  for (std::size_t i = 0; i < n;) {
    if (std::abs(runs[i].height_change_m) > options.height_tolerance_m) {
      ++i;
      continue;
    }
    std::size_t j = i;
    while (j < n && std::abs(runs[j].height_change_m) <= options.height_tolerance_m) ++j;
    if (j - i > best_len) {
      best_begin = i;
      best_len = j - i;
    }
    i = j;
  }
  if (best_len > 0) {
    f.height_held_from = values[best_begin];
    f.height_held_to = values[best_begin + best_len - 1];
  }
  return f;
}

}  // namespace sblimp::core
