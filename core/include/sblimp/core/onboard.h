#pragma once
/// @file
/// What a Crazyflie's firmware does with a blimp, written once for the
/// three that model it: the world (what the real firmware does when
/// commands stop, CommandWatchdog), the virtual Crazyflie (the on-board
/// SBlimp controller behind CRTP) and the agent's FlightComputer.
///
/// - The commander watchdog's timing (after the Crazyflie's supervisor.c):
///   by the age of the last setpoint, commanded, then level out, then
///   motors off and locked until a reboot.
/// - The level hover thrust: (m g - f_b) / (4 cos eta) per rotor, the
///   thrust that floats a level vehicle at rest; HoldLevel computes the
///   same through the velocity controller, with the lift estimate.
/// - The lift feedforward: the lift observer's correction as a vertical
///   acceleration, a_ff_z = -(f_b,est - f_b,believed) / m.
///
/// Time is passed in (int64 ns); nothing here reads a clock.

#include <Eigen/Core>
#include <cstdint>

#include "sblimp/core/controller.h"
#include "sblimp/core/params.h"
#include "sblimp/core/status.h"

namespace sblimp::core {

// ---------------------------------------------------- commander watchdog ---

struct WatchdogParams {
  /// [ns] command age from which the rotors hold level hover, > 0
  /// (firmware: 500 ms).
  std::int64_t level_after_ns = 500'000'000;
  /// [ns] command age from which the rotors stop and lock, > level_after_ns
  /// (firmware: 2000 ms).
  std::int64_t stop_after_ns = 2'000'000'000;
  Status Validate() const;
};

enum class WatchdogStage : std::uint8_t { kIdle, kCommanded, kLevelHover, kLocked };

const char* ToString(WatchdogStage stage);

/// The stage a setpoint of age `age_ns` leaves the firmware in: kCommanded
/// below level_after_ns, kLevelHover below stop_after_ns, then kLocked
/// (boundaries exact in ns; a negative age, a setpoint valid until later,
/// is kCommanded). The latch is the caller's: once locked, a vehicle stays
/// locked until its reboot whatever the age says.
WatchdogStage StageForAge(std::int64_t age_ns, const WatchdogParams& params);

/// The firmware as the world applies it to a vehicle whose commands are
/// rotor thrusts (docs/crtp.md, "Firmware behaviour on silence").
///
/// Inputs: fresh rotor commands (N, 4 rotors) with their arrival time, and
/// the current sim time (ns), both passed in.
/// Output: the rotor thrusts to apply now (N) and the stage:
///   kIdle        no command yet (or since Reset): rotors 0
///   kCommanded   the last command, as received
///   kLevelHover  every rotor at LevelHoverThrust_N: the firmware's "level
///                out" (roll = pitch = 0; our vehicle levels by itself under
///                the balloon, and equal thrusts give no torque and no
///                horizontal force);
///   kLocked      rotors 0 and they stay 0. The firmware free-falls and
///                locks ("reboot needed"), so a command arriving later is
///                refused (counted in refused_while_locked()) until Reset(),
///                the reboot.
/// With the defaults, age 499 ms is kCommanded, 500 ms kLevelHover, 1999 ms
/// kLevelHover, 2000 ms kLocked. kLocked is latched: it is entered by Update
/// (or OnCommand) seeing an age >= stop_after_ns, even if no Update ran
/// during the silence.
/// Errors: OnCommand rejects non-finite thrusts ("thrust_N"); both calls
/// reject time going backwards ("now_ns"). A rejected call changes nothing.
class CommandWatchdog {
 public:
  /// Throws std::invalid_argument naming the bad field of either struct.
  /// `vehicle` is the true vehicle (for the hover thrust).
  CommandWatchdog(const WatchdogParams& params, const VehicleParams& vehicle);

  /// A fresh command arrived at now_ns. Accepted unless locked (then
  /// refused: Ok is still returned, the refusal is counted, output stays 0).
  Status OnCommand(std::int64_t now_ns, const Eigen::Vector4d& thrust_N);
  /// The rotor thrusts to apply at now_ns; updates the stage.
  Status Update(std::int64_t now_ns, Eigen::Vector4d* rotor_N);

  /// The reboot: back to kIdle, nothing remembered (counters kept).
  void Reset();

  WatchdogStage stage() const { return stage_; }
  double hover_thrust_N() const { return hover_N_; }
  std::int64_t refused_while_locked() const { return refused_; }
  const WatchdogParams& params() const { return params_; }

 private:
  void Age(std::int64_t now_ns);
  WatchdogParams params_;
  double hover_N_;
  WatchdogStage stage_ = WatchdogStage::kIdle;
  Eigen::Vector4d last_cmd_N_ = Eigen::Vector4d::Zero();
  std::int64_t last_cmd_ns_ = 0;
  std::int64_t last_now_ns_ = 0;
  bool have_now_ = false;
  std::int64_t refused_ = 0;
};

// ------------------------------------------------------------ hovering ---

/// [N] Per-rotor level-hover thrust (m g - f_b) / (4 cos eta), clamped to
/// the rotor limits (0 when the balloon alone lifts the vehicle).
double LevelHoverThrust_N(const VehicleParams& vehicle);

/// [m/s^2] The lift observer's estimate as vertical feedforward:
/// -buoyancy_correction_N / mass_kg (more lift than believed: push down).
inline double LiftFeedforward_mps2(double buoyancy_correction_N, double mass_kg) {
  return -buoyancy_correction_N / mass_kg;
}

/// The hold of a vehicle with nothing to fly on: level at `yaw_rad`, at
/// rest, zero velocity wanted, the lift feedforward added; the inner
/// velocity controller gives the thrusts (equal to LevelHoverThrust_N with
/// no feedforward and no lift correction; the test holds them to it).
/// Writes zero thrusts and returns the controller's refusal when it
/// refuses.
Status HoldLevel(const VelocityController& inner, double yaw_rad, double lift_ff_mps2,
                 Eigen::Vector4d* u_N);

}  // namespace sblimp::core
