#pragma once
/// @file
/// PoseEstimator: an error-state extended Kalman filter that fuses the IMU
/// (prediction) with motion capture (update), plus an observer of the net
/// lift (buoyancy) the balloon really gives.
///
/// Frames and conventions as rigid_body_model.h: W world (z up, g_W =
/// (0, 0, -g)), B body at the COM, q_WB rotates B vectors into W.
///
/// Nominal state: p_W (m), v_W (m/s), q_WB (unit), gyro bias b_g (rad/s,
/// B), accel bias b_a (m/s^2, B; held at zero unless estimate_accel_bias).
/// Error state (15, in this order): dp (0..2), dv (3..5), dtheta (6..8, a
/// rotation in B: q_true = q_est * Exp(dtheta)), db_g (9..11), db_a
/// (12..14). With estimate_accel_bias = false, db_a has zero covariance and
/// the filter is the 12-state one (error_state_dim() = 12).
///
/// Inputs
///  - OnImu(ImuMeasurement): gyro (rad/s, B) and specific force (m/s^2, B:
///    +g on z_B when level at rest), stamped at capture (ns). A sample is
///    held over the interval that starts at its stamp (zero-order hold
///    forward, like the explicit Euler truth it measures).
///  - OnPose(PoseMeasurement): p_W, q_WB measured at capture_ns, delivered
///    later (mocap ~8 ms). The filter keeps a fixed ring of its past states
///    (one per IMU sample, each with the IMU sample held from it), rewinds
///    to capture_ns (splitting the IMU interval it falls in), updates there
///    and re-propagates to the newest IMU sample. Nothing allocates.
///  - SetThrustCommand(u, active): the rotor command the controller sent;
///    the lift observer runs it through the believed motor lag.
/// Output: Estimate(now_ns) -> EstimatorOutput (the state extrapolated from
/// the newest IMU sample to now_ns with the held sample, covariance
/// diagonal, biases, buoyancy, status).
///
/// The covariance is propagated lazily. The nominal state moves with every
/// sample, but a covariance is only brought forward when something reads
/// it: a pose's fuse (its gain, at the capture) or the outputs that report
/// it (covariance(), StatusAt, Estimate's covariance_diag and status).
/// EstimateState() gives everything a controller reads without that work,
/// so an agent can send its command first and report the uncertainty
/// after (FlightComputer::TickCommand). The order of the work does not
/// change a single bit of any result (tested), only when it is done; the
/// catching up happens inside const calls, so even those are not
/// thread-safe.
///
/// Status: kUninitialised until the first valid pose; then kConverging
/// until the position, velocity and attitude sigmas are under the
/// converged_* thresholds; kOk; kDeadReckoning when no pose has been fused
/// for dead_reckoning_after_s (IMU only). Reset() returns to kUninitialised.
///
/// Rejections (each counted, the filter unchanged): non-finite IMU or pose,
/// an IMU stamp not after the last one, a pose flagged tracking-invalid, a
/// pose captured before the oldest kept state or not after the last fused
/// pose ("too old"), and a pose whose innovation's squared Mahalanobis
/// distance exceeds gate_chi2 (6 dof; "gated"). After reinit_after_gated
/// gated poses in a row the filter re-initialises from the next pose, so a
/// diverged filter (or a moved mocap origin) does not stay lost.
///
/// Lift observer (choice and why): a model-based observer of the vertical
/// force residual, not an integral state in the controller.
///   r = m a_z,measured - F_z,model,  a_measured = R (f_meas - b_a) + g_W,
///   F_model = VehicleModel(believed).Wrench(estimate, lagged thrust)
/// (gravity, believed buoyancy, rotors, drag), low-passed with
/// lift_time_constant_s; buoyancy_N = f_b,believed + r_filtered. It reads
/// the force error from the accelerometer directly, so it converges in a
/// few time constants whatever the position loop does, adds no pole or
/// wind-up to the trajectory loop, and gives a number in newtons that a
/// helium-leak monitor can log. Any constant vertical force error (a mass
/// error, a thrust scale error at hover) is absorbed with it, which is what
/// the controller needs. Its limit: an unestimated accelerometer z bias
/// biases it (0.01 m/s^2 is 0.6 mN), which is why the filter estimates b_a.
/// It runs only while SetThrustCommand says the vehicle is flying.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <vector>

#include "sblimp/core/params.h"
#include "sblimp/core/rigid_body_model.h"
#include "sblimp/core/status.h"

namespace sblimp::core {

inline constexpr int kEstimatorErrorStates = 15;
using ErrorStateVector = Eigen::Matrix<double, kEstimatorErrorStates, 1>;
using ErrorStateCovariance = Eigen::Matrix<double, kEstimatorErrorStates, kEstimatorErrorStates>;

/// One IMU sample.
struct ImuMeasurement {
  std::int64_t stamp_ns = 0;                                ///< [ns] capture time
  Eigen::Vector3d gyro_B_radps = Eigen::Vector3d::Zero();   ///< [rad/s] body rates + bias
  Eigen::Vector3d accel_B_mps2 = Eigen::Vector3d::Zero();   ///< [m/s^2] specific force in B
};

/// One motion-capture pose. When tracking_valid is false the pose is
/// ignored (and counted).
struct PoseMeasurement {
  std::int64_t capture_ns = 0;  ///< [ns] the time the pose is of
  Eigen::Vector3d p_W_m = Eigen::Vector3d::Zero();
  Eigen::Quaterniond q_WB = Eigen::Quaterniond::Identity();
  bool tracking_valid = true;
};

/// Filter parameters. Defaults: docs/model.md's sensors (IMU 500 Hz, mocap
/// 120 Hz / 0.5 mm / 0.1 deg). Noise sigmas are per sample, as the sensor
/// models draw them.
struct EstimatorParams {
  double gyro_noise_radps = 0.003;          ///< [rad/s] per sample, (0, 1]
  double accel_noise_mps2 = 0.03;           ///< [m/s^2] per sample, (0, 10]
  double gyro_bias_walk_radps_per_sqrts = 1e-4;  ///< [rad/s/sqrt(s)] [0, 0.1]
  bool estimate_accel_bias = true;          ///< 15 error states, else 12
  double accel_bias_walk_mps2_per_sqrts = 1e-5;  ///< [m/s^2/sqrt(s)] [0, 1]
  double mocap_position_noise_m = 0.5e-3;   ///< [m] per axis, (0, 1]
  double mocap_attitude_noise_deg = 0.1;    ///< [deg] per axis, (0, 10]
  double initial_position_sigma_m = 0.01;   ///< [m] (0, 10]
  double initial_velocity_sigma_mps = 0.1;  ///< [m/s] (0, 10]
  double initial_attitude_sigma_deg = 1.0;  ///< [deg] (0, 180]
  double initial_gyro_bias_sigma_radps = 0.01;   ///< [rad/s] (0, 1]
  double initial_accel_bias_sigma_mps2 = 0.05;   ///< [m/s^2] (0, 10]
  /// Squared Mahalanobis gate of the 6-dof pose innovation: 22.46 is the
  /// chi-square 99.9 % point. [1, 1e6]
  double gate_chi2 = 22.46;
  int reinit_after_gated = 120;             ///< [-] gated poses in a row, [1, 1e6]
  double dead_reckoning_after_s = 0.25;     ///< [s] without a fused pose, (0, 3600]
  double converged_position_sigma_m = 0.005;     ///< [m] (0, 10]
  double converged_velocity_sigma_mps = 0.02;    ///< [m/s] (0, 10]
  double converged_attitude_sigma_deg = 1.0;     ///< [deg] (0, 180]
  double max_extrapolation_s = 0.1;         ///< [s] Estimate() extrapolates at most this, [0, 10]
  int ring_capacity = 64;                   ///< [-] past states kept, [4, 4096]
  double lift_time_constant_s = 1.0;        ///< [s] lift observer low-pass, (0, 3600]
  double lift_max_correction_N = 0.2;       ///< [N] bound on |f_b estimate - believed|, (0, 10]
  /// Names the first bad field ("estimator.gate_chi2").
  Status Validate() const;
};

enum class EstimatorStatus : std::uint8_t {
  kUninitialised,  ///< no valid pose yet: no estimate
  kConverging,     ///< initialised, covariance still above the converged_* sigmas
  kOk,             ///< converged and poses arriving
  kDeadReckoning,  ///< no pose fused for dead_reckoning_after_s: IMU only
};
const char* ToString(EstimatorStatus s);

struct EstimatorCounters {
  std::int64_t imu_accepted = 0;
  std::int64_t imu_rejected_non_finite = 0;
  std::int64_t imu_rejected_out_of_order = 0;  ///< stamp not after the last one
  std::int64_t pose_fused = 0;
  std::int64_t pose_rejected_non_finite = 0;
  std::int64_t pose_rejected_tracking_invalid = 0;
  std::int64_t pose_rejected_too_old = 0;      ///< before the ring, or not after the last fused
  std::int64_t pose_rejected_gated = 0;        ///< Mahalanobis gate
  std::int64_t reinitialisations = 0;          ///< after reinit_after_gated gated poses
};

struct EstimatorOutput {
  /// p, v, q as estimated; w_B = held gyro - b_g; thrust_N = the lift
  /// observer's model of the applied rotor thrust.
  RigidBodyState state;
  std::int64_t stamp_ns = 0;           ///< [ns] the time `state` is for
  Eigen::Vector3d gyro_bias_B_radps = Eigen::Vector3d::Zero();
  Eigen::Vector3d accel_bias_B_mps2 = Eigen::Vector3d::Zero();
  ErrorStateVector covariance_diag = ErrorStateVector::Zero();  ///< of the newest IMU state
  double buoyancy_N = 0;               ///< [N] estimated net lift
  double buoyancy_correction_N = 0;    ///< [N] buoyancy_N - believed f_b
  EstimatorStatus status = EstimatorStatus::kUninitialised;
  bool has_pose = false;               ///< a pose has been fused since (re)initialisation
  std::int64_t last_pose_capture_ns = 0;  ///< [ns] capture time of the last fused pose
};

class PoseEstimator {
 public:
  /// Throws std::invalid_argument naming the bad field of either struct.
  /// Allocates the state ring here, never afterwards.
  PoseEstimator(const EstimatorParams& params, const VehicleParams& believed);

  /// Predicts to the sample's stamp with the previously held sample, then
  /// holds this one. Before initialisation it is only held.
  Status OnImu(const ImuMeasurement& imu);
  /// Rewinds, fuses and re-propagates (see the file comment). The first
  /// valid pose initialises the filter.
  Status OnPose(const PoseMeasurement& pose);
  /// The rotor command just sent (N, clamped by the caller) and whether
  /// the vehicle flies (the lift observer freezes otherwise).
  Status SetThrustCommand(const Eigen::Vector4d& u_cmd_N, bool airborne);

  /// The estimate at now_ns. Rejects ("estimator", "uninitialised") before
  /// the first pose and a non-finite extrapolation; never changes the
  /// filter's result. EstimateState, then EstimateUncertainty.
  Status Estimate(std::int64_t now_ns, EstimatorOutput* out) const;
  /// All of Estimate's output but covariance_diag and status, which it
  /// leaves as they are: no covariance work.
  Status EstimateState(std::int64_t now_ns, EstimatorOutput* out) const;
  /// Estimate's covariance_diag and status (the covariance brought up to
  /// the newest sample). Leaves the rest of `out` alone.
  void EstimateUncertainty(std::int64_t now_ns, EstimatorOutput* out) const;
  EstimatorStatus StatusAt(std::int64_t now_ns) const;

  /// Back to kUninitialised; counters and the lift estimate are kept.
  void Reset();

  // --- for consistency tests (NEES) ---
  /// Error-state covariance of the newest IMU state (zero before the
  /// first pose).
  const ErrorStateCovariance& covariance() const;
  /// 15 with accel bias estimation, else 12 (the first 12 error states).
  int error_state_dim() const { return params_.estimate_accel_bias ? 15 : 12; }
  /// The error state of `truth` against the newest IMU state, in the
  /// filter's convention (dtheta = Log(q_est^-1 q_true)).
  ErrorStateVector ErrorAgainst(const Eigen::Vector3d& p_W_m, const Eigen::Vector3d& v_W_mps,
                                const Eigen::Quaterniond& q_WB,
                                const Eigen::Vector3d& gyro_bias_B_radps,
                                const Eigen::Vector3d& accel_bias_B_mps2) const;
  /// Stamp of the newest IMU state [ns].
  std::int64_t state_stamp_ns() const { return stamp_ns_; }
  bool initialised() const { return initialised_; }

  const EstimatorCounters& counters() const { return counters_; }
  const EstimatorParams& params() const { return params_; }
  double buoyancy_N() const { return believed_f_b_N_ + lift_correction_N_; }

  /// The nominal state (public so the ring and tests can hold it).
  struct Nominal {
    Eigen::Vector3d p_W_m = Eigen::Vector3d::Zero();
    Eigen::Vector3d v_W_mps = Eigen::Vector3d::Zero();
    Eigen::Quaterniond q_WB = Eigen::Quaterniond::Identity();
    Eigen::Vector3d b_g_B_radps = Eigen::Vector3d::Zero();
    Eigen::Vector3d b_a_B_mps2 = Eigen::Vector3d::Zero();
  };

 private:
  /// A kept state: the nominal state at stamp_ns and the IMU sample held
  /// from there. Its covariance lives in covariance_ring_, same slot.
  struct Entry {
    std::int64_t stamp_ns = 0;
    Nominal x;
    ImuMeasurement imu;  ///< the sample held from stamp_ns on
    bool has_imu = false;
    /// [s] the held sample's whole interval (its spacing to the next
    /// sample, or the last spacing seen while it is the newest): the
    /// noise of any part of it is drawn over this (see PredictCovariance).
    double imu_period_s = 0;
  };
  /// The filter just after a fuse, at the pose's capture time.
  struct Posterior {
    std::int64_t stamp_ns = 0;
    Nominal x;
    ErrorStateCovariance P = ErrorStateCovariance::Zero();
  };
  /// The one-interval terms the nominal and covariance steps share.
  struct StepTerms {
    Eigen::Matrix3d R;    ///< q_WB at the start
    Eigen::Vector3d f_B;  ///< [m/s^2] bias-corrected specific force
    Eigen::Vector3d w_B;  ///< [rad/s] bias-corrected rate
    Eigen::Quaterniond dq;  ///< Exp(w_B dt)
  };

  /// The terms of x's step over dt_s with u held; a step that moves both
  /// the state and its covariance computes them once.
  StepTerms TermsFor(const Nominal& x, const ImuMeasurement& u, double dt_s) const;
  void PredictNominal(Nominal* x, const StepTerms& t, double dt_s) const;
  /// P over dt_s with the terms of the state's step from its start.
  void PredictCovariance(const StepTerms& t, ErrorStateCovariance* P, double dt_s,
                         double imu_period_s) const;
  /// Fuses `pose` into (x, P); returns false when gated.
  bool Fuse(const PoseMeasurement& pose, Nominal* x, ErrorStateCovariance* P) const;
  void Initialise(const PoseMeasurement& pose);
  /// Appends the newest state (stamp_ns_, x_, held_imu_); its covariance
  /// is `P` when given, else left to the catch-up.
  void PushEntry(const ErrorStateCovariance* P);
  Entry& EntryAt(int i) { return ring_[Slot(i)]; }
  const Entry& EntryAt(int i) const { return ring_[Slot(i)]; }
  ErrorStateCovariance& CovarianceAt(int i) const { return covariance_ring_[Slot(i)]; }
  std::size_t Slot(int i) const { return static_cast<std::size_t>((head_ + i) % capacity_); }
  /// Brings the covariance of kept states up to and including state i.
  void CatchUpCovariance(int i) const;
  void UpdateLift(const ImuMeasurement& imu, double dt_s);

  EstimatorParams params_;
  VehicleModel believed_;
  double believed_f_b_N_;
  double mass_kg_;
  double tau_motor_s_;
  Eigen::Vector3d g_W_;

  // Newest state.
  bool initialised_ = false;
  Nominal x_;
  std::int64_t stamp_ns_ = 0;
  bool have_imu_ = false;
  ImuMeasurement held_imu_;
  double imu_period_s_ = 0;  // last observed sample spacing

  // Ring of past states; entry size_-1 is the newest (== x_).
  std::vector<Entry> ring_;
  int capacity_;
  int head_ = 0;
  int size_ = 0;
  // The lazy covariance (a cache of what eager propagation would hold):
  // states 0..covariance_valid_ have theirs (those from the last fuse's
  // interval on are the ones ever read); the next one's comes from fused_
  // when covariance_from_fused_ (the fuse lies in state covariance_valid_'s
  // interval), else from the state before it.
  mutable std::vector<ErrorStateCovariance> covariance_ring_;
  mutable int covariance_valid_ = -1;
  mutable bool covariance_from_fused_ = false;

  bool has_pose_ = false;
  std::int64_t last_pose_capture_ns_ = 0;
  int gated_in_row_ = 0;
  // The last fuse; it lies in some kept state's interval, and holds that
  // state's sample from its capture on.
  Posterior fused_;
  bool fused_valid_ = false;

  // Lift observer.
  Eigen::Vector4d thrust_cmd_N_ = Eigen::Vector4d::Zero();
  Eigen::Vector4d thrust_model_N_ = Eigen::Vector4d::Zero();
  bool airborne_ = false;
  double lift_correction_N_ = 0;

  EstimatorCounters counters_;
};

/// Exp of a rotation vector (rad) as a unit quaternion, and its inverse
/// (result with |angle| <= pi).
Eigen::Quaterniond QuaternionExp(const Eigen::Vector3d& rotation_rad);
Eigen::Vector3d QuaternionLog(const Eigen::Quaterniond& q);

}  // namespace sblimp::core
