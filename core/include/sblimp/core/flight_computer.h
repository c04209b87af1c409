#pragma once
/// @file
/// FlightComputer: everything one blimp agent does per control tick, as one
/// visible pipeline (crazyflie-firmware stabilizer.c's shape):
///
///   1. estimate    PoseEstimator::EstimateState(now)  (IMU + mocap fused between ticks;
///                  its covariance and status after the command: CompleteEstimate)
///   2. reference   Trajectory::Sample(now - mission start)
///   3. geofence    clamp the reference into the fence shrunk by margin_m;
///                  a blimp about to leave (estimate + velocity * lookahead
///                  outside the fence) holds at the nearest point inside
///   4. control     TrackingController outer loop -> VelocitySetpoint, plus
///                  the lift estimate as acceleration feedforward
///                  a_ff_z = -(f_b,est - f_b,believed) / m, then the inner
///                  velocity controller -> rotor thrusts
///   5. supervisor  SupervisorUpdate: fly / hold level / off; estop latches
///   6. actuation   kFly: the controller's thrusts; kHoldLevel: the hold
///                  thrust (level attitude, zero velocity, the lift
///                  estimate); kOff: zero. The command goes back to the
///                  estimator's lift observer.
///
/// Inputs between ticks: OnImu, OnMocap (the estimator's measurements),
/// SetMission(spec, start_ns) (arms and flies), Land() (back to idle, motors
/// off), LandAt(x, y) and StopAndHold() (the end of a flight, sequenced:
/// fly down to the floor, or hold where it is, then Land()),
/// SetEmergencyStop(bool) (level; latches the motors off until
/// ResetSupervisor() with the estop released).
/// Output per tick: FlightComputerOutput (thrusts, armed, the velocity
/// setpoint hardware with the on-board SBlimp controller takes, reference,
/// estimate, supervisor state and reason, saturation, counters).
/// State: the estimator, the trajectory, the supervisor memory, requests.
/// Time is passed in (int64 ns, the caller's monotonic clock); core reads
/// no clock. Tick allocates nothing; SetMission may (it builds the
/// trajectory).
///
/// Freshness for the supervisor: the estimate is fresh while poses are
/// fused (its time is the last fused pose's capture time, so the mocap
/// latency counts against hold_after_s); the setpoint is fresh while a
/// mission is active (it is computed every tick).

#include <Eigen/Core>
#include <cstdint>

#include "sblimp/core/controller.h"
#include "sblimp/core/estimator.h"
#include "sblimp/core/params.h"
#include "sblimp/core/status.h"
#include "sblimp/core/supervisor.h"
#include "sblimp/core/trajectory.h"

namespace sblimp::core {

/// An axis-aligned box in W the blimp must stay in.
struct GeofenceParams {
  bool enabled = true;
  Eigen::Vector3d min_W_m{-5.0, -5.0, 0.0};  ///< [m] finite, < max on every axis
  Eigen::Vector3d max_W_m{5.0, 5.0, 3.0};    ///< [m] finite
  /// [m] the reference is kept this far inside; [0, half the smallest side)
  double margin_m = 0.3;
  /// [s] an estimate + v * lookahead outside the fence starts a hold, [0, 60]
  double lookahead_s = 1.0;
};

/// Refuses a mission whose path (PathBounds) leaves the fence box: the
/// field is "geofence", the reason names the side. A disabled fence refuses
/// nothing. `spec` must be valid.
Status CheckInsideGeofence(const TrajectorySpec& spec, const GeofenceParams& fence);

struct FlightComputerParams {
  VehicleParams believed;   ///< what the agent believes about its vehicle
  EstimatorParams estimator;
  SupervisorParams supervisor;
  GeofenceParams geofence;
  /// Names the first bad field ("geofence.margin_m", "estimator.gate_chi2",
  /// "supervisor.hold_after_s"); invalid believed vehicle parameters are
  /// "believed" (Validate(VehicleParams) names which one; the constructor's
  /// exception carries it).
  Status Validate() const;
};

struct FlightComputerCounters {
  std::int64_t ticks = 0;
  std::int64_t ticks_rejected = 0;           ///< Tick refused its input (now_ns)
  std::int64_t reference_rejections = 0;     ///< trajectory refused a sample
  std::int64_t control_rejections = 0;       ///< controller refused the estimate
  std::int64_t geofence_ticks = 0;           ///< ticks with the fence acting
  std::int64_t imu_rejected = 0;             ///< OnImu refusals (all reasons)
  std::int64_t mocap_rejected = 0;           ///< OnMocap refusals (all reasons)
  EstimatorCounters estimator;
};

struct FlightComputerOutput {
  Eigen::Vector4d thrust_N = Eigen::Vector4d::Zero();  ///< rotor commands, within limits
  bool armed = false;                                  ///< the actuation gate is not off
  /// What hardware with the SBlimp controller on board takes (outer loop
  /// plus the lift feedforward); zero when there is no estimate.
  VelocitySetpoint velocity_setpoint;
  TrajectorySample reference;        ///< after the geofence
  bool geofence_active = false;      ///< the fence changed the reference
  bool outside_geofence = false;     ///< the estimate is outside the fence box
  bool has_estimate = false;
  EstimatorOutput estimate;          ///< valid when has_estimate
  SupervisorOutput supervisor;
  XFrameSaturation saturation;       ///< of the controller's demand
  bool mission_active = false;
  FlightComputerCounters counters;
};

class FlightComputer {
 public:
  /// Throws std::invalid_argument naming the bad field.
  explicit FlightComputer(const FlightComputerParams& params);

  Status OnImu(const ImuMeasurement& imu);
  Status OnMocap(const PoseMeasurement& pose);

  /// Fly `spec` from start_ns on (before it, hold its first point).
  /// Requests arm and fly; the supervisor takes off once the inputs are
  /// fresh. Rejects an invalid spec (the old mission, if any, stays). Either
  /// way it cancels a LandAt or StopAndHold under way.
  Status SetMission(const TrajectorySpec& spec, std::int64_t start_ns);
  /// Ends the mission: the supervisor goes to idle, motors off. Cancels a
  /// LandAt or StopAndHold under way.
  void Land();

  /// [m/s] a landing's descent speed along its straight path.
  static constexpr double kLandSpeed_mps = 0.1;
  /// [m] a landing ends (Land()) once the estimate is this near its point.
  static constexpr double kLandReached_m = 0.05;
  /// [ns] a stop holds where it is this long, then ends (Land()).
  static constexpr std::int64_t kStopHold_ns = 2'000'000'000;

  /// Lands at (x_W_m, y_W_m): flies a straight line from where the blimp is
  /// (its estimate at the last tick, else the reference) to that point on
  /// the fence's floor (min z + margin) at kLandSpeed_mps, at the last
  /// reference yaw; the first tick whose previous estimate is within
  /// kLandReached_m of the point calls Land(). When that path is refused,
  /// Land() at once. A new mission or Land() cancels it.
  void LandAt(double x_W_m, double y_W_m, std::int64_t now_ns);
  /// Stops: holds where the blimp is, at the last reference yaw, and the
  /// first tick kStopHold_ns after now_ns calls Land(). When the hold is
  /// refused, Land() at once. A new mission or Land() cancels it.
  void StopAndHold(std::int64_t now_ns);
  bool landing() const { return landing_; }
  bool stopping() const { return stopping_; }
  /// Asserted: motors off now, latched; released: still off until
  /// ResetSupervisor().
  void SetEmergencyStop(bool asserted);
  /// Asks the supervisor to leave a latched state (ignored under estop).
  void ResetSupervisor();

  /// One control tick at now_ns (non-decreasing): TickCommand, then
  /// CompleteEstimate. Rejects a now_ns earlier than the last tick
  /// ("now_ns") and then writes only out->counters.
  Status Tick(std::int64_t now_ns, FlightComputerOutput* out);
  /// The tick up to its command: all of `out` but estimate.covariance_diag
  /// and estimate.status, which need the estimator's covariance brought up
  /// to date and which nothing in the tick reads (the supervisor judges
  /// the estimate by its last fused pose). An agent sends the command,
  /// then calls CompleteEstimate for its telemetry, so the lockstep round
  /// trip does not wait for that work. The command is Tick's, bit for bit.
  Status TickCommand(std::int64_t now_ns, FlightComputerOutput* out);
  /// Fills out->estimate.covariance_diag and status for the tick at now_ns
  /// (when out->has_estimate).
  void CompleteEstimate(std::int64_t now_ns, FlightComputerOutput* out) const;

  const PoseEstimator& estimator() const { return estimator_; }
  const FlightComputerParams& params() const { return params_; }
  const SupervisorMemory& supervisor_memory() const { return memory_; }

 private:
  /// Step 3: the geofence on the reference; returns whether it acted.
  bool ApplyGeofence(const RigidBodyState& x, TrajectorySample* ref, bool* outside) const;

  FlightComputerParams params_;
  PoseEstimator estimator_;
  TrackingController controller_;
  Trajectory trajectory_;
  std::int64_t mission_start_ns_ = 0;
  bool mission_active_ = false;
  bool land_requested_ = false;
  bool estop_ = false;
  bool reset_requested_ = false;
  // The end of a flight under way (LandAt, StopAndHold).
  bool landing_ = false;
  bool stopping_ = false;
  Eigen::Vector3d land_target_W_m_ = Eigen::Vector3d::Zero();
  std::int64_t stop_at_ns_ = 0;
  // The last tick's output that the sequences start from and end on:
  // where the blimp is (the estimate, else the reference) and the yaw.
  bool last_has_estimate_ = false;
  Eigen::Vector3d last_here_W_m_ = Eigen::Vector3d::Zero();
  double last_reference_yaw_rad_ = 0.0;
  // Flies `spec` as the end of a flight, or lands at once when refused;
  // returns whether it flies.
  bool StartEnding(const TrajectorySpec& spec, std::int64_t now_ns);
  SupervisorMemory memory_;
  std::int64_t last_tick_ns_ = 0;
  bool ticked_ = false;
  FlightComputerCounters counters_;
};

}  // namespace sblimp::core
