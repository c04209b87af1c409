#pragma once
/// @file
/// Sensor models of one blimp, driven by ground truth in sim time: motion
/// capture (MocapModel) and the IMU (ImuModel).
///
/// Time: every entry point takes now_ns (int64, sim time); nothing reads a
/// clock. Call Update once per physics step with the truth at now_ns, with
/// now_ns non-decreasing (a step backwards is rejected, "now_ns").
///
/// Schedule: capture k is due at t_0 + round(k * 1e9 / rate_hz) ns, where
/// t_0 is now_ns of the first Update (or Reset). The grid never drifts, so
/// the mean rate is exact; a capture is taken at the first Update at or
/// after its due time and stamped with that Update's now_ns (the time the
/// truth is from), so with a 1 ms physics step the stamp jitters by < 1 ms.
/// At most one capture per Update: grid slots that a coarse caller step
/// skips entirely are lost and counted (missed_captures()).
///
/// Latency: a sample captured at t is delivered by the first Update (or
/// PopDue) with now_ns >= t + latency_ns; deliver_ns = t + latency_ns
/// exactly. Samples in flight wait in a fixed ring buffer (kRingCapacity,
/// checked by Validate against latency x rate); nothing allocates after
/// construction. Update delivers at most one sample; PopDue drains any
/// further due samples (needed only when the caller's step is longer than
/// the sensor period). With out = nullptr nothing is delivered and the
/// ring keeps the newest samples (older ones are overwritten and counted in
/// overflowed()).
///
/// Randomness: each model draws from its own stream,
/// StreamFor(world_seed, vehicle_id, kMocap / kImu), and every capture
/// consumes the same draws whether or not it drops out, so dropout never
/// shifts the noise sequence.
///
/// Errors: Update rejects non-finite truth ("truth.p_W_m", "truth.q_WB",
/// ...), a zero quaternion, non-finite acceleration ("accel_W_mps2") and
/// time going backwards ("now_ns"), and then changes no state. Constructors
/// throw std::invalid_argument naming the bad field of invalid parameters.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstddef>
#include <cstdint>

#include "sblimp/core/rigid_body_model.h"
#include "sblimp/core/status.h"
#include "sblimp/physics/random.h"

namespace sblimp::physics {

/// Samples that can be in flight (captured, not yet delivered) per model.
inline constexpr std::size_t kSensorRingCapacity = 64;

namespace detail {
/// Fixed-capacity FIFO of samples in flight. Full: the oldest is
/// overwritten (and the caller counts it).
template <typename T, std::size_t N>
class SampleRing {
 public:
  bool empty() const { return size_ == 0; }
  std::size_t size() const { return size_; }
  const T& front() const { return buf_[head_]; }
  /// Returns false when it had to overwrite the oldest sample.
  bool push(const T& x) {
    bool ok = true;
    if (size_ == N) {
      pop();
      ok = false;
    }
    buf_[(head_ + size_) % N] = x;
    ++size_;
    return ok;
  }
  void pop() {
    head_ = (head_ + 1) % N;
    --size_;
  }
  void clear() { head_ = size_ = 0; }

 private:
  std::array<T, N> buf_{};
  std::size_t head_ = 0;
  std::size_t size_ = 0;
};

/// The never-drifting capture grid t_0 + round(k * 1e9 / rate).
class CaptureClock {
 public:
  void Reset() { started_ = false; }
  /// True when a capture is due at now_ns (and advances past now_ns,
  /// adding skipped slots to *missed).
  bool Due(std::int64_t now_ns, double rate_hz, std::int64_t* missed);

 private:
  std::int64_t Slot(std::int64_t k, double rate_hz) const;
  bool started_ = false;
  std::int64_t t0_ns_ = 0;
  std::int64_t next_k_ = 0;
};
}  // namespace detail

// ------------------------------------------------------------- mocap ---

/// Motion-capture model parameters. Defaults: docs/model.md's typical optical
/// motion capture (120 Hz, 0.5 mm, 0.1 deg, 8 ms).
struct MocapParams {
  double rate_hz = 120.0;                 ///< [Hz] capture rate, (0, 10000]
  double position_noise_m = 0.5e-3;       ///< [m] 1 sigma per axis, white, >= 0, <= 1
  /// [deg] 1 sigma per axis of a small random rotation applied in B
  /// (q_meas = q_WB * Exp(n), n ~ N(0, sigma^2 I)), >= 0, <= 10.
  double attitude_noise_deg = 0.1;
  std::int64_t latency_ns = 8'000'000;    ///< [ns] capture to delivery, >= 0, ring-bounded
  double dropout_probability = 0.0;       ///< [-] per capture, [0, 1]: tracking lost
  Eigen::Vector3d position_bias_W_m = Eigen::Vector3d::Zero();  ///< [m] constant, finite, |.| <= 1
  core::Status Validate() const;
};

/// One motion-capture sample. When tracking_valid is false (a dropout)
/// p_W_m is zero and q_WB identity, as an optical system reports an
/// occluded body: consumers must check the flag.
struct MocapSample {
  std::int64_t capture_ns = 0;  ///< [ns] the time of the truth it measures
  std::int64_t deliver_ns = 0;  ///< [ns] capture_ns + latency_ns
  std::uint64_t seq = 0;        ///< capture index, from 0, gap-free (dropouts included)
  Eigen::Vector3d p_W_m = Eigen::Vector3d::Zero();
  Eigen::Quaterniond q_WB = Eigen::Quaterniond::Identity();  ///< unit, w >= 0
  bool tracking_valid = false;
};

class MocapModel {
 public:
  /// Throws std::invalid_argument naming the bad field.
  MocapModel(const MocapParams& params, std::uint64_t world_seed, std::uint32_t vehicle_id);

  /// Captures if due, then delivers the oldest sample due at now_ns into
  /// *out (*produced = true), else *produced = false and *out is untouched.
  core::Status Update(std::int64_t now_ns, const core::RigidBodyState& truth, MocapSample* out,
                      bool* produced);
  /// Delivers one more sample due at now_ns (false when none is due).
  bool PopDue(std::int64_t now_ns, MocapSample* out);

  const MocapParams& params() const { return params_; }
  std::int64_t missed_captures() const { return missed_; }
  std::int64_t overflowed() const { return overflowed_; }
  std::size_t in_flight() const { return ring_.size(); }

 private:
  MocapParams params_;
  Rng rng_;
  detail::CaptureClock clock_;
  detail::SampleRing<MocapSample, kSensorRingCapacity> ring_;
  std::uint64_t seq_ = 0;
  std::int64_t last_now_ns_ = 0;
  bool have_now_ = false;
  std::int64_t missed_ = 0;
  std::int64_t overflowed_ = 0;
};

// --------------------------------------------------------------- IMU ---

/// IMU model parameters. Defaults: docs/model.md's IMU (500 Hz, 0.003 rad/s,
/// 0.03 m/s^2, 1e-4 rad/s/sqrt(s)); Radio() is the same sensor as logged
/// over a Crazyflie radio at 100 Hz.
struct ImuParams {
  double rate_hz = 500.0;                ///< [Hz] sample rate, (0, 10000]
  double gyro_noise_radps = 0.003;       ///< [rad/s] 1 sigma per axis per sample, [0, 1]
  double accel_noise_mps2 = 0.03;        ///< [m/s^2] 1 sigma per axis per sample, [0, 10]
  /// [rad/s/sqrt(s)] gyro bias random walk: the bias moves by
  /// sigma * sqrt(dt) * N(0, 1) per axis between captures dt apart, so its
  /// spread after t seconds is sigma * sqrt(t). [0, 0.1]
  double gyro_bias_walk_radps_per_sqrts = 1e-4;
  Eigen::Vector3d initial_gyro_bias_B_radps = Eigen::Vector3d::Zero();  ///< [rad/s] finite, |.| <= 1
  Eigen::Vector3d accel_bias_B_mps2 = Eigen::Vector3d::Zero();          ///< [m/s^2] constant, |.| <= 10
  std::int64_t latency_ns = 0;          ///< [ns] capture to delivery, >= 0, ring-bounded
  double dropout_probability = 0.0;     ///< [-] per capture, [0, 1]: sample lost
  double gravity_mps2 = 9.81;           ///< [m/s^2] g, along -z_W, (0, 100]
  core::Status Validate() const;
  /// The 100 Hz profile (Crazyflie log blocks over the radio); everything
  /// else as the defaults.
  static ImuParams Radio();
};

/// One IMU sample. Lost samples (dropout) are never delivered; seq then
/// has a gap.
struct ImuSample {
  std::int64_t stamp_ns = 0;    ///< [ns] capture time (the truth it measures)
  std::int64_t deliver_ns = 0;  ///< [ns] stamp_ns + latency_ns
  std::uint64_t seq = 0;        ///< capture index from 0
  Eigen::Vector3d gyro_B_radps = Eigen::Vector3d::Zero();  ///< w_B + bias + noise
  /// Specific force in B: R_WB^T (a_W - g_W) + bias + noise, g_W = (0, 0, -g):
  /// +g on z_B when level and at rest.
  Eigen::Vector3d accel_B_mps2 = Eigen::Vector3d::Zero();
};

class ImuModel {
 public:
  /// Throws std::invalid_argument naming the bad field.
  ImuModel(const ImuParams& params, std::uint64_t world_seed, std::uint32_t vehicle_id);

  /// accel_W_mps2 is the ground-truth acceleration of the COM in W at
  /// now_ns, passed in by the caller (the model keeps no velocity history).
  /// From World: (v_W(k+1) - v_W(k)) / dt over one step is exactly the
  /// acceleration Bullet applied in it (semi-implicit Euler). Otherwise as
  /// MocapModel::Update.
  core::Status Update(std::int64_t now_ns, const core::RigidBodyState& truth,
                      const Eigen::Vector3d& accel_W_mps2, ImuSample* out, bool* produced);
  bool PopDue(std::int64_t now_ns, ImuSample* out);

  const ImuParams& params() const { return params_; }
  /// The gyro bias now (rad/s, B): the hidden state an estimator tracks.
  const Eigen::Vector3d& gyro_bias_B_radps() const { return bias_B_radps_; }
  std::int64_t missed_captures() const { return missed_; }
  std::int64_t overflowed() const { return overflowed_; }
  std::int64_t dropped() const { return dropped_; }

 private:
  ImuParams params_;
  Rng rng_;
  detail::CaptureClock clock_;
  detail::SampleRing<ImuSample, kSensorRingCapacity> ring_;
  Eigen::Vector3d bias_B_radps_;
  std::uint64_t seq_ = 0;
  std::int64_t last_now_ns_ = 0;
  std::int64_t last_capture_ns_ = 0;
  bool have_now_ = false;
  bool have_capture_ = false;
  std::int64_t missed_ = 0;
  std::int64_t overflowed_ = 0;
  std::int64_t dropped_ = 0;
};

}  // namespace sblimp::physics
