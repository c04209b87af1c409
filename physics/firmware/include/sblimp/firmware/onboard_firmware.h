#pragma once
/// @file
/// The one seam where sblimp-sim's world meets flight firmware it hosts: a
/// vehicle flown not by its agent's RotorCommand but by firmware running
/// against the world (today a virtual Crazyflie, served over UDP to the
/// bridge; later the real Crazyflie firmware in the loop). sim_node knows
/// only this interface; sblimp-sim's main wires the backends in
/// (virtual_crazyflie_firmware.h).
///
/// The call is per physics step, not per control tick, because that is how
/// the second backend exchanges with its world: CrazySim's plugin sends the
/// firmware a 1 kHz IMU sample every physics step and reads motor PWM
/// packets back whenever the firmware sends them. So each physics step the
/// world hands the firmware that step's IMU samples and asks for the rotor
/// command to apply from then on, or "none yet" (the last one stands and
/// the world's command watchdog ages it). A backend that acts only on its
/// own control ticks (the virtual Crazyflie) answers "none yet" in between.
///
/// Today the world accepts a new command only at a control tick (physics
/// Simulation steps a tick at a time), so sim_node calls Step for every
/// physics step of the tick just simulated, at the tick's end, and applies
/// the newest command returned; `control_tick` marks the step where that
/// command takes effect. Calls come from the sim node's thread only.

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>

#include "sblimp/physics/sensors.h"

namespace sblimp::firmware {

/// What the world gives the firmware for one physics step.
struct PhysicsStep {
  std::int64_t t_ns = 0;  ///< [ns] sim time at the end of the step
  /// The IMU samples delivered during the step, in order (none, or one at
  /// a 1 kHz IMU and 1 kHz physics). Valid for the call only.
  const physics::ImuSample* imu = nullptr;
  std::size_t imu_count = 0;
  /// t_ns is a control tick: a command returned now is applied from t_ns.
  bool control_tick = false;
};

/// The rotor command firmware wants applied.
struct RotorActuation {
  Eigen::Vector4d thrust_N = Eigen::Vector4d::Zero();  ///< [N] per rotor
  bool armed = false;  ///< false: rotors off (still a sign of life)
};

class OnboardFirmware {
 public:
  virtual ~OnboardFirmware() = default;
  /// One physics step: its IMU samples in; the rotor command to apply, or
  /// std::nullopt for "none yet".
  virtual std::optional<RotorActuation> Step(const PhysicsStep& step) = 0;
  /// The firmware's commander stage ("flying", "locked", ...), for the summary.
  virtual std::string stage() const = 0;
};

}  // namespace sblimp::firmware
