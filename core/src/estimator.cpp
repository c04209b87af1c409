#include "sblimp/core/estimator.h"
#include "sblimp/core/motors.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace sblimp::core {
namespace {

Status InRange(double v, double lo, double hi, bool lo_open, const char* field) {
  if (!std::isfinite(v)) return Status::Reject(field, "not finite");
  if (lo_open ? !(v > lo) : !(v >= lo)) return Status::Reject(field, "below its range");
  if (!(v <= hi)) return Status::Reject(field, "above its range");
  return Status::Ok();
}

Eigen::Matrix3d Skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d m;
  m << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return m;
}

VehicleParams RequireValid(const VehicleParams& believed, const EstimatorParams& p) {
  if (const Status s = p.Validate(); !s)
    throw std::invalid_argument(std::string("invalid estimator parameters: ") + s.field() + ": " +
                                s.reason());
  const auto errors = Validate(believed);
  if (!errors.empty())
    throw std::invalid_argument("invalid believed vehicle parameters: " + Describe(errors));
  return believed;
}

double ToS(std::int64_t ns) { return static_cast<double>(ns) * 1e-9; }

}  // namespace

Eigen::Quaterniond QuaternionExp(const Eigen::Vector3d& r) {
  const double angle = r.norm();
  if (angle < 1e-9) {
    Eigen::Quaterniond q(1.0, 0.5 * r.x(), 0.5 * r.y(), 0.5 * r.z());
    return q.normalized();
  }
  const double s = std::sin(0.5 * angle) / angle;
  return Eigen::Quaterniond(std::cos(0.5 * angle), s * r.x(), s * r.y(), s * r.z());
}

Eigen::Vector3d QuaternionLog(const Eigen::Quaterniond& q_in) {
  Eigen::Quaterniond q = q_in.normalized();
  if (q.w() < 0) q.coeffs() = -q.coeffs();
  const Eigen::Vector3d v = q.vec();
  const double n = v.norm();
  if (n < 1e-12) return 2.0 * v / q.w();
  return (2.0 * std::atan2(n, q.w()) / n) * v;
}

const char* ToString(EstimatorStatus s) {
  switch (s) {
    case EstimatorStatus::kUninitialised:
      return "uninitialised";
    case EstimatorStatus::kConverging:
      return "converging";
    case EstimatorStatus::kOk:
      return "ok";
    case EstimatorStatus::kDeadReckoning:
      return "dead_reckoning";
  }
  return "unknown";
}

Status EstimatorParams::Validate() const {
  const struct {
    double v, lo, hi;
    bool open;
    const char* name;
  } rows[] = {
      {gyro_noise_radps, 0, 1, true, "estimator.gyro_noise_radps"},
      {accel_noise_mps2, 0, 10, true, "estimator.accel_noise_mps2"},
      {gyro_bias_walk_radps_per_sqrts, 0, 0.1, false, "estimator.gyro_bias_walk_radps_per_sqrts"},
      {accel_bias_walk_mps2_per_sqrts, 0, 1, false, "estimator.accel_bias_walk_mps2_per_sqrts"},
      {mocap_position_noise_m, 0, 1, true, "estimator.mocap_position_noise_m"},
      {mocap_attitude_noise_deg, 0, 10, true, "estimator.mocap_attitude_noise_deg"},
      {initial_position_sigma_m, 0, 10, true, "estimator.initial_position_sigma_m"},
      {initial_velocity_sigma_mps, 0, 10, true, "estimator.initial_velocity_sigma_mps"},
      {initial_attitude_sigma_deg, 0, 180, true, "estimator.initial_attitude_sigma_deg"},
      {initial_gyro_bias_sigma_radps, 0, 1, true, "estimator.initial_gyro_bias_sigma_radps"},
      {initial_accel_bias_sigma_mps2, 0, 10, true, "estimator.initial_accel_bias_sigma_mps2"},
      {gate_chi2, 1, 1e6, false, "estimator.gate_chi2"},
      {static_cast<double>(reinit_after_gated), 1, 1e6, false, "estimator.reinit_after_gated"},
      {dead_reckoning_after_s, 0, 3600, true, "estimator.dead_reckoning_after_s"},
      {converged_position_sigma_m, 0, 10, true, "estimator.converged_position_sigma_m"},
      {converged_velocity_sigma_mps, 0, 10, true, "estimator.converged_velocity_sigma_mps"},
      {converged_attitude_sigma_deg, 0, 180, true, "estimator.converged_attitude_sigma_deg"},
      {max_extrapolation_s, 0, 10, false, "estimator.max_extrapolation_s"},
      {static_cast<double>(ring_capacity), 4, 4096, false, "estimator.ring_capacity"},
      {lift_time_constant_s, 0, 3600, true, "estimator.lift_time_constant_s"},
      {lift_max_correction_N, 0, 10, true, "estimator.lift_max_correction_N"},
  };
  for (const auto& r : rows)
    if (const Status s = InRange(r.v, r.lo, r.hi, r.open, r.name); !s) return s;
  return Status::Ok();
}

PoseEstimator::PoseEstimator(const EstimatorParams& params, const VehicleParams& believed)
    : params_(params),
      believed_(RequireValid(believed, params)),
      believed_f_b_N_(believed.buoyancy.f_b_N),
      mass_kg_(believed.body.mass_kg),
      tau_motor_s_(believed.rotors.tau_motor_s),
      g_W_(0, 0, -believed.body.gravity_mps2),
      ring_(static_cast<std::size_t>(params.ring_capacity)),
      capacity_(params.ring_capacity),
      covariance_ring_(static_cast<std::size_t>(params.ring_capacity),
                       ErrorStateCovariance::Zero()) {}

void PoseEstimator::Reset() {
  initialised_ = false;
  size_ = head_ = 0;
  has_pose_ = false;
  fused_valid_ = false;
  gated_in_row_ = 0;
  covariance_valid_ = -1;
  covariance_from_fused_ = false;
}

// Nominal: explicit strapdown with the held sample. Error state: the
// discrete F of the ESKF (Sola, "Quaternion kinematics for the error-state
// Kalman filter", 5.4), noise per sample (the sensor draws it once per
// sample, so over a sample's whole interval T the velocity gets sigma T).
// The two steps share their terms (computed alike each time, so a
// covariance brought forward later is bit for bit the eager one).
PoseEstimator::StepTerms PoseEstimator::TermsFor(const Nominal& x, const ImuMeasurement& u,
                                                 double dt) const {
  StepTerms t;
  t.R = x.q_WB.toRotationMatrix();
  t.f_B = u.accel_B_mps2 - x.b_a_B_mps2;
  t.w_B = u.gyro_B_radps - x.b_g_B_radps;
  t.dq = QuaternionExp(t.w_B * dt);
  return t;
}

void PoseEstimator::PredictNominal(Nominal* x, const StepTerms& t, double dt) const {
  if (!(dt > 0)) return;
  const Eigen::Vector3d a_W = t.R * t.f_B + g_W_;
  x->p_W_m += x->v_W_mps * dt + 0.5 * dt * dt * a_W;
  x->v_W_mps += a_W * dt;
  x->q_WB = (x->q_WB * t.dq).normalized();
}

void PoseEstimator::PredictCovariance(const StepTerms& t, ErrorStateCovariance* P, double dt,
                                      double imu_period_s) const {
  if (!(dt > 0)) return;
  // P <- F P F^T with F's block structure (rows dp, dv, dtheta, db_g, db_a):
  //   dp' = dp + dt dv
  //   dv' = dv + A dtheta + B db_a,   A = -R [f_B]x dt, B = -R dt
  //   dtheta' = C dtheta - dt db_g,    C = Exp(w dt)^T
  // applied to the rows of P, then (P is symmetric) to the rows of (F P)^T:
  // about a sixth of the dense product's work.
  const Eigen::Matrix3d A = -t.R * Skew(t.f_B) * dt;
  const Eigen::Matrix3d B = -t.R * dt;
  const Eigen::Matrix3d C = t.dq.toRotationMatrix().transpose();
  const auto apply_f = [&](const ErrorStateCovariance& in, ErrorStateCovariance* o) {
    o->middleRows<3>(0) = in.middleRows<3>(0) + dt * in.middleRows<3>(3);
    o->middleRows<3>(3) = in.middleRows<3>(3) + A * in.middleRows<3>(6) + B * in.middleRows<3>(12);
    o->middleRows<3>(6) = C * in.middleRows<3>(6) - dt * in.middleRows<3>(9);
    o->middleRows<3>(9) = in.middleRows<3>(9);
    o->middleRows<3>(12) = in.middleRows<3>(12);
  };
  ErrorStateCovariance FP, Pn;
  apply_f(*P, &FP);
  FP.transposeInPlace();
  apply_f(FP, &Pn);

  const double T = std::max(dt, imu_period_s);
  const double qa = params_.accel_noise_mps2 * params_.accel_noise_mps2 * dt * T;
  const double qg = params_.gyro_noise_radps * params_.gyro_noise_radps * dt * T;
  const double qbg =
      params_.gyro_bias_walk_radps_per_sqrts * params_.gyro_bias_walk_radps_per_sqrts * dt;
  for (int i = 0; i < 3; ++i) {
    Pn(3 + i, 3 + i) += qa;
    Pn(6 + i, 6 + i) += qg;
    Pn(9 + i, 9 + i) += qbg;
  }
  if (params_.estimate_accel_bias) {
    const double qba =
        params_.accel_bias_walk_mps2_per_sqrts * params_.accel_bias_walk_mps2_per_sqrts * dt;
    for (int i = 0; i < 3; ++i) Pn(12 + i, 12 + i) += qba;
  }
  *P = 0.5 * (Pn + Pn.transpose());
}

void PoseEstimator::CatchUpCovariance(int i) const {
  for (int k = covariance_valid_ + 1; k <= i; ++k) {
    const Entry& before = EntryAt(k - 1);  // its interval ends at state k
    const bool from_fused = covariance_from_fused_;
    const Nominal& x = from_fused ? fused_.x : before.x;
    const std::int64_t from_ns = from_fused ? fused_.stamp_ns : before.stamp_ns;
    ErrorStateCovariance& P = CovarianceAt(k);
    P = from_fused ? fused_.P : CovarianceAt(k - 1);
    const double dt = ToS(EntryAt(k).stamp_ns - from_ns);
    if (before.has_imu)
      PredictCovariance(TermsFor(x, before.imu, dt), &P, dt, before.imu_period_s);
    covariance_valid_ = k;
    covariance_from_fused_ = false;
  }
}

const ErrorStateCovariance& PoseEstimator::covariance() const {
  static const ErrorStateCovariance kNone = ErrorStateCovariance::Zero();
  if (!initialised_) return kNone;
  CatchUpCovariance(size_ - 1);
  return CovarianceAt(size_ - 1);
}

bool PoseEstimator::Fuse(const PoseMeasurement& pose, Nominal* x, ErrorStateCovariance* P) const {
  using Vector6d = Eigen::Matrix<double, 6, 1>;
  using Matrix6d = Eigen::Matrix<double, 6, 6>;
  Vector6d y;
  y.head<3>() = pose.p_W_m - x->p_W_m;
  y.tail<3>() = QuaternionLog(x->q_WB.conjugate() * pose.q_WB.normalized());

  // H picks dp (0..2) and dtheta (6..8).
  Eigen::Matrix<double, kEstimatorErrorStates, 6> PHt;
  PHt.leftCols<3>() = P->middleCols<3>(0);
  PHt.rightCols<3>() = P->middleCols<3>(6);
  Matrix6d S;
  S.topRows<3>() = PHt.middleRows<3>(0);
  S.bottomRows<3>() = PHt.middleRows<3>(6);
  const double sp = params_.mocap_position_noise_m * params_.mocap_position_noise_m;
  const double sa_rad = params_.mocap_attitude_noise_deg * kDegToRad;
  const double sa = sa_rad * sa_rad;
  Vector6d r_diag;
  r_diag << sp, sp, sp, sa, sa, sa;
  S.diagonal() += r_diag;
  S = 0.5 * (S + S.transpose()).eval();

  const Eigen::LLT<Matrix6d> llt(S);
  if (llt.info() != Eigen::Success) return false;
  const double d2 = y.dot(llt.solve(y));
  if (!std::isfinite(d2) || d2 > params_.gate_chi2) return false;

  const Eigen::Matrix<double, kEstimatorErrorStates, 6> K =
      llt.solve(PHt.transpose()).transpose();
  const ErrorStateVector dx = K * y;

  // P - K S K^T (= P - P H^T K^T for the optimal gain), symmetrized: the
  // Joseph form's result at a fifth of its work; double precision and a
  // well-conditioned S (R is never zero) keep it positive definite.
  ErrorStateCovariance Pn = *P - PHt * K.transpose();
  *P = 0.5 * (Pn + Pn.transpose());

  x->p_W_m += dx.segment<3>(0);
  x->v_W_mps += dx.segment<3>(3);
  x->q_WB = (x->q_WB * QuaternionExp(dx.segment<3>(6))).normalized();
  x->b_g_B_radps += dx.segment<3>(9);
  if (params_.estimate_accel_bias) x->b_a_B_mps2 += dx.segment<3>(12);
  return true;
}

void PoseEstimator::PushEntry(const ErrorStateCovariance* P) {
  if (size_ == capacity_) {
    // The oldest state goes; the chain of covariances must not start there.
    if (covariance_valid_ == 0) CatchUpCovariance(1);
    head_ = (head_ + 1) % capacity_;
    --size_;
    --covariance_valid_;
  }
  Entry& e = EntryAt(size_);
  ++size_;
  e.stamp_ns = stamp_ns_;
  e.x = x_;
  e.imu = held_imu_;
  e.has_imu = have_imu_;
  e.imu_period_s = imu_period_s_;
  if (P != nullptr) {
    CovarianceAt(size_ - 1) = *P;
    covariance_valid_ = size_ - 1;
    covariance_from_fused_ = false;
  }
}

void PoseEstimator::Initialise(const PoseMeasurement& pose) {
  x_ = Nominal{};
  x_.p_W_m = pose.p_W_m;
  x_.q_WB = pose.q_WB.normalized();
  ErrorStateCovariance P = ErrorStateCovariance::Zero();
  const auto set = [&](int i0, double sigma) {
    for (int i = i0; i < i0 + 3; ++i) P(i, i) = sigma * sigma;
  };
  set(0, params_.initial_position_sigma_m);
  set(3, params_.initial_velocity_sigma_mps);
  set(6, params_.initial_attitude_sigma_deg * kDegToRad);
  set(9, params_.initial_gyro_bias_sigma_radps);
  if (params_.estimate_accel_bias) set(12, params_.initial_accel_bias_sigma_mps2);
  // The pose is ~latency old; starting at the newest IMU stamp costs
  // v * latency of position, well inside initial_position_sigma.
  stamp_ns_ = have_imu_ ? std::max(pose.capture_ns, held_imu_.stamp_ns) : pose.capture_ns;
  size_ = head_ = 0;
  covariance_valid_ = -1;
  PushEntry(&P);
  initialised_ = true;
  has_pose_ = true;
  last_pose_capture_ns_ = pose.capture_ns;
  fused_valid_ = false;
  gated_in_row_ = 0;
}

Status PoseEstimator::OnImu(const ImuMeasurement& imu) {
  if (!AllFinite(imu.gyro_B_radps)) {
    ++counters_.imu_rejected_non_finite;
    return Status::Reject("imu.gyro_B_radps", "not finite");
  }
  if (!AllFinite(imu.accel_B_mps2)) {
    ++counters_.imu_rejected_non_finite;
    return Status::Reject("imu.accel_B_mps2", "not finite");
  }
  if (have_imu_ && imu.stamp_ns <= held_imu_.stamp_ns) {
    ++counters_.imu_rejected_out_of_order;
    return Status::Reject("imu.stamp_ns", "not after the previous sample");
  }
  double dt_lift = 0;
  if (have_imu_) {
    dt_lift = ToS(imu.stamp_ns - held_imu_.stamp_ns);
    imu_period_s_ = dt_lift;
  }
  if (initialised_) {
    // The held sample's interval is now known: it ends at this one.
    if (have_imu_) EntryAt(size_ - 1).imu_period_s = imu_period_s_;
    if (have_imu_ && imu.stamp_ns > stamp_ns_) {
      const double dt = ToS(imu.stamp_ns - stamp_ns_);
      PredictNominal(&x_, TermsFor(x_, held_imu_, dt), dt);
    }
    const bool advanced = imu.stamp_ns > stamp_ns_;
    if (advanced) stamp_ns_ = imu.stamp_ns;
    held_imu_ = imu;
    have_imu_ = true;
    if (advanced) {
      PushEntry(nullptr);
    } else {  // a pose extended the state past this sample: hold it from there
      EntryAt(size_ - 1).imu = imu;
      EntryAt(size_ - 1).has_imu = true;
    }
  } else {
    held_imu_ = imu;
    have_imu_ = true;
  }
  UpdateLift(imu, dt_lift);
  ++counters_.imu_accepted;
  return Status::Ok();
}

Status PoseEstimator::OnPose(const PoseMeasurement& pose) {
  if (!pose.tracking_valid) {
    ++counters_.pose_rejected_tracking_invalid;
    return Status::Reject("pose.tracking_valid", "tracking lost");
  }
  if (!AllFinite(pose.p_W_m)) {
    ++counters_.pose_rejected_non_finite;
    return Status::Reject("pose.p_W_m", "not finite");
  }
  if (!AllFinite(pose.q_WB.coeffs())) {
    ++counters_.pose_rejected_non_finite;
    return Status::Reject("pose.q_WB", "not finite");
  }
  if (pose.q_WB.squaredNorm() < 1e-6) {
    ++counters_.pose_rejected_non_finite;
    return Status::Reject("pose.q_WB", "zero norm");
  }
  if (!initialised_) {
    Initialise(pose);
    ++counters_.pose_fused;
    return Status::Ok();
  }
  if (has_pose_ && pose.capture_ns <= last_pose_capture_ns_) {
    ++counters_.pose_rejected_too_old;
    return Status::Reject("pose.capture_ns", "not after the last fused pose");
  }
  if (pose.capture_ns < EntryAt(0).stamp_ns) {
    ++counters_.pose_rejected_too_old;
    return Status::Reject("pose.capture_ns", "older than the state ring");
  }
  // Newest kept state at or before the capture.
  int j = size_ - 1;
  while (j > 0 && EntryAt(j).stamp_ns > pose.capture_ns) --j;
  const Entry& base = EntryAt(j);
  // The last fuse is newer than that state when two poses fall into one
  // IMU interval: start from it, or the earlier update is lost.
  const bool from_fused = fused_valid_ && fused_.stamp_ns >= base.stamp_ns;
  CatchUpCovariance(j);  // the gain needs the covariance at the capture
  Nominal x = from_fused ? fused_.x : base.x;
  ErrorStateCovariance P = from_fused ? fused_.P : CovarianceAt(j);
  if (base.has_imu) {
    const double dt = ToS(pose.capture_ns - (from_fused ? fused_.stamp_ns : base.stamp_ns));
    const StepTerms t = TermsFor(x, base.imu, dt);
    PredictCovariance(t, &P, dt, base.imu_period_s);
    PredictNominal(&x, t, dt);
  }

  if (!Fuse(pose, &x, &P)) {
    ++counters_.pose_rejected_gated;
    if (++gated_in_row_ >= params_.reinit_after_gated) {
      ++counters_.reinitialisations;
      Initialise(pose);
    }
    return Status::Reject("pose", "innovation outside the gate");
  }
  gated_in_row_ = 0;
  fused_.stamp_ns = pose.capture_ns;
  fused_.x = x;
  fused_.P = P;
  fused_valid_ = true;

  if (j == size_ - 1) {
    // The pose is at or after the newest IMU sample: the newest state
    // moves to it (a new state, or the newest one at the same stamp).
    x_ = x;
    if (pose.capture_ns > stamp_ns_) {
      stamp_ns_ = pose.capture_ns;
      PushEntry(&P);
    } else {
      EntryAt(j).x = x;
      CovarianceAt(j) = P;
      covariance_from_fused_ = false;
    }
  } else {
    // Re-propagate the nominal states after the capture with their held
    // samples; their covariances follow from fused_ when read.
    std::int64_t t = pose.capture_ns;
    const ImuMeasurement* u = &base.imu;
    bool has_u = base.has_imu;
    for (int i = j + 1; i < size_; ++i) {
      Entry& e = EntryAt(i);
      const double dt = ToS(e.stamp_ns - t);
      if (has_u) PredictNominal(&x, TermsFor(x, *u, dt), dt);
      e.x = x;
      t = e.stamp_ns;
      u = &e.imu;
      has_u = e.has_imu;
    }
    x_ = x;
    covariance_valid_ = j;
    covariance_from_fused_ = true;
  }
  has_pose_ = true;
  last_pose_capture_ns_ = pose.capture_ns;
  ++counters_.pose_fused;
  return Status::Ok();
}

Status PoseEstimator::SetThrustCommand(const Eigen::Vector4d& u_cmd_N, bool airborne) {
  SBLIMP_REQUIRE_FINITE(u_cmd_N, "thrust_cmd_N");
  thrust_cmd_N_ = u_cmd_N;
  airborne_ = airborne;
  return Status::Ok();
}

void PoseEstimator::UpdateLift(const ImuMeasurement& imu, double dt) {
  if (!(dt > 0)) return;
  const double alpha = MotorLagGain(tau_motor_s_, dt);
  thrust_model_N_ += alpha * (thrust_cmd_N_ - thrust_model_N_);
  if (!initialised_ || !airborne_) return;
  RigidBodyState xs;
  xs.p_W_m = x_.p_W_m;
  xs.v_W_mps = x_.v_W_mps;
  xs.q_WB = x_.q_WB;
  xs.w_B_radps = imu.gyro_B_radps - x_.b_g_B_radps;
  BodyWrench w;
  if (!believed_.Wrench(xs, thrust_model_N_, Environment{}, &w)) return;
  const Eigen::Vector3d a_W = x_.q_WB * (imu.accel_B_mps2 - x_.b_a_B_mps2) + g_W_;
  // Added mass (when enabled) is left out: it matters only while the
  // vehicle accelerates vertically, and the low-pass averages that away.
  const double residual_N = mass_kg_ * a_W.z() - w.force_W_N.z();
  if (!std::isfinite(residual_N)) return;
  const double beta = std::min(1.0, dt / params_.lift_time_constant_s);
  lift_correction_N_ += beta * (residual_N - lift_correction_N_);
  lift_correction_N_ = std::clamp(lift_correction_N_, -params_.lift_max_correction_N,
                                  params_.lift_max_correction_N);
}

EstimatorStatus PoseEstimator::StatusAt(std::int64_t now_ns) const {
  if (!initialised_) return EstimatorStatus::kUninitialised;
  if (ToS(now_ns - last_pose_capture_ns_) > params_.dead_reckoning_after_s)
    return EstimatorStatus::kDeadReckoning;
  const double sp = params_.converged_position_sigma_m;
  const double sv = params_.converged_velocity_sigma_mps;
  const double sa = params_.converged_attitude_sigma_deg * kDegToRad;
  const auto d = covariance().diagonal();
  if (d.segment<3>(0).maxCoeff() > sp * sp || d.segment<3>(3).maxCoeff() > sv * sv ||
      d.segment<3>(6).maxCoeff() > sa * sa)
    return EstimatorStatus::kConverging;
  return EstimatorStatus::kOk;
}

Status PoseEstimator::Estimate(std::int64_t now_ns, EstimatorOutput* out) const {
  const Status s = EstimateState(now_ns, out);
  if (s) EstimateUncertainty(now_ns, out);
  return s;
}

void PoseEstimator::EstimateUncertainty(std::int64_t now_ns, EstimatorOutput* out) const {
  out->covariance_diag = covariance().diagonal();
  out->status = StatusAt(now_ns);
}

Status PoseEstimator::EstimateState(std::int64_t now_ns, EstimatorOutput* out) const {
  if (!initialised_) return Status::Reject("estimator", "uninitialised");
  Nominal x = x_;
  const double dt = std::clamp(ToS(now_ns - stamp_ns_), 0.0, params_.max_extrapolation_s);
  if (have_imu_ && dt > 0) {
    const Eigen::Vector3d a_W = x.q_WB * (held_imu_.accel_B_mps2 - x.b_a_B_mps2) + g_W_;
    x.p_W_m += x.v_W_mps * dt + 0.5 * dt * dt * a_W;
    x.v_W_mps += a_W * dt;
    x.q_WB = (x.q_WB * QuaternionExp((held_imu_.gyro_B_radps - x.b_g_B_radps) * dt)).normalized();
  }
  RigidBodyState s;
  s.p_W_m = x.p_W_m;
  s.v_W_mps = x.v_W_mps;
  s.q_WB = x.q_WB;
  s.w_B_radps = have_imu_ ? Eigen::Vector3d(held_imu_.gyro_B_radps - x.b_g_B_radps)
                          : Eigen::Vector3d::Zero();
  s.thrust_N = thrust_model_N_;
  if (!AllFinite(s.p_W_m) || !AllFinite(s.v_W_mps) || !AllFinite(s.q_WB.coeffs()) ||
      !AllFinite(s.w_B_radps))
    return Status::Reject("estimate", "not finite");
  out->state = s;
  out->stamp_ns = stamp_ns_ + static_cast<std::int64_t>(std::llround(dt * 1e9));
  out->gyro_bias_B_radps = x.b_g_B_radps;
  out->accel_bias_B_mps2 = x.b_a_B_mps2;
  out->buoyancy_N = buoyancy_N();
  out->buoyancy_correction_N = lift_correction_N_;
  out->has_pose = has_pose_;
  out->last_pose_capture_ns = last_pose_capture_ns_;
  return Status::Ok();
}

ErrorStateVector PoseEstimator::ErrorAgainst(const Eigen::Vector3d& p_W_m,
                                             const Eigen::Vector3d& v_W_mps,
                                             const Eigen::Quaterniond& q_WB,
                                             const Eigen::Vector3d& gyro_bias_B_radps,
                                             const Eigen::Vector3d& accel_bias_B_mps2) const {
  ErrorStateVector e;
  e.segment<3>(0) = p_W_m - x_.p_W_m;
  e.segment<3>(3) = v_W_mps - x_.v_W_mps;
  e.segment<3>(6) = QuaternionLog(x_.q_WB.conjugate() * q_WB);
  e.segment<3>(9) = gyro_bias_B_radps - x_.b_g_B_radps;
  e.segment<3>(12) = accel_bias_B_mps2 - x_.b_a_B_mps2;
  return e;
}

}  // namespace sblimp::core
