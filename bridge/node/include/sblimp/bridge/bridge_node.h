#pragma once
/// @file
/// BridgeNode: sblimp-bridge's DDS shell. It makes each real (or
/// software-in-the-loop) Crazyflie of a swarm file appear on the same
/// topics as a simulated blimp, so the same agent flies either.
///
/// Per vehicle, in its partition "v<id>":
///   reads   VelocitySetpoint or FullStateSetpoint (the swarm file's
///           `hardware.setpoint`), MocapPose, VehicleStatus (the agent's
///           supervisor state);
///   writes  Imu (the firmware's acc/gyro log block, ~100 Hz),
///           OnboardEstimate, Battery, LinkStatus: topics the agent never
///           writes, so nothing overwrites what it owns (README, "Real vehicles").
/// Swarm-wide ("swarm"): reads EmergencyStop.
///
/// What goes up the radio, per vehicle:
///   - the agent's setpoint as velocity_world (or full_state), sent as it
///     arrives and re-sent by the Connection while it is valid
///     (setpoint_valid_ms), so the firmware's 500 ms watchdog fires only
///     when the agent is gone;
///   - Stop (motors off) while the agent's supervisor is idle, armed on the
///     ground or latched off;
///   - the emergency stop (supervisor port, or the legacy packet on old
///     firmware) while the swarm-wide stop is engaged or the agent reports
///     EMERGENCY_STOP; setpoints are then not forwarded;
///   - each tracked mocap pose as extpose; with `mocap: packed`, the poses
///     of a dongle's vehicles go out as packed broadcasts, two per packet,
///     unacked (a UDP link gets one-item packed poses).
/// Once a second each radio link's health is checked (ack rate >= 90%,
/// latency <= 10 ms); a breach is logged and counted.
///
/// Threads: DDS listeners only drop samples into a per-vehicle mailbox and
/// wake the vehicle's link thread, which owns the Connection (one thread per
/// Crazyradio dongle, serving every vehicle on it in turn, or per UDP link).
/// Downlink samples are written from the link thread.
///
/// Stamps: see ClockOffset (bridge_topics.h).

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "sblimp/config/swarm_config.h"
#include "sblimp/connection/connection.h"
#include "sblimp/dds/dds.h"
#include "sblimp/link/crazyradio.h"
#include "sblimp/link/radio_budget.h"
#include "sblimp/link/uri.h"

namespace sblimp::bridge {

struct BridgeVehicle {
  std::uint16_t id = 0;
  link::LinkUri uri;
  config::HardwareLink hardware;
};

/// ConnectionOptions with receive_wait_ms = 0 (the bridge's default).
inline connection::ConnectionOptions NonBlockingConnection() {
  connection::ConnectionOptions o;
  o.receive_wait_ms = 0;
  return o;
}

struct BridgeOptions {
  std::vector<BridgeVehicle> vehicles;
  /// Shared by every vehicle; each vehicle's `hardware.controller` replaces
  /// `controller`. receive_wait_ms defaults to 0 here: the link thread
  /// sleeps on its mailbox instead, so a setpoint is forwarded at once.
  connection::ConnectionOptions connection = NonBlockingConnection();
  /// [ms] how long the newest setpoint is re-sent without a newer one, in
  /// [connection.setpoint_resend_ms, 450] (under the firmware's 500 ms).
  int setpoint_valid_ms = 300;
  /// [ms] LinkStatus period, [10, 10000].
  int status_period_ms = 100;
  /// [ms] with no setpoint sent for this long, one Stop goes up, [10000,
  /// 240000]. The firmware powers off after 5 minutes without a setpoint
  /// (pm_stm32f4.c counts only setpoints, not null packets); a Stop keeps
  /// an idle blimp alive with its motors off. Long after the agent is gone,
  /// so the firmware's own 500 ms / 2 s watchdog has acted first.
  int idle_stop_every_ms = 60000;
  /// Samples the setpoint latency histogram keeps (the newest), >= 1.
  std::size_t latency_samples = 1 << 16;
  /// Throws std::invalid_argument naming the bad field.
  void Validate() const;
};

/// The hardware vehicles of a swarm file (those with a hardware uri),
/// optionally only `only_ids` (empty: all). Throws config::ConfigError
/// naming an id that is not a hardware vehicle of the file.
std::vector<BridgeVehicle> HardwareVehicles(const config::SwarmConfig& swarm,
                                            const std::vector<int>& only_ids);

/// What the radio budget assumes besides the log blocks (BridgeOptions).
struct RadioBudgetOptions {
  link::RadioModel model = link::RadioModel::kCrazyradioPA;
  double capacity_pkt_s = 0;  ///< [packets/s] 0: the model's default (450 PA, 1000 2.0)
  double setpoint_hz = 100;   ///< [Hz] the agents' control rate, (0, 1000]
  double mocap_hz = 100;      ///< [Hz] the motion-capture frame rate, (0, 1000]
};

/// The radio vehicles' packets per second per dongle against its capacity,
/// with the arithmetic (link::CheckRadioBudget). Downlink: the IMU block,
/// the two estimate blocks and the battery block at their periods. A radio
/// whose vehicles all take packed poses is planned with broadcasts.
/// Vehicles on UDP have no radio budget.
link::BudgetReport CheckBridgeBudget(const BridgeOptions& options, const RadioBudgetOptions& radio);

struct BridgeVehicleSummary {
  std::uint16_t id = 0;
  std::string uri;
  std::string state;  ///< the connection's at the end
  std::string reason;  ///< why it is in that state (e.g. no Crazyradio found)
  int protocol_version = -1;
  std::uint64_t connects = 0, reconnects = 0;
  std::uint64_t log_stalls = 0;  ///< reconnects forced because log records stopped (reboot)
  std::uint64_t setpoints_forwarded = 0;  ///< agent setpoints sent up
  std::uint64_t setpoints_rejected = 0;   ///< non-finite, out of range, or not encodable
  /// Setpoints and statuses refused: not from the vehicle's agent (the
  /// participant of its VehicleStatus writer; dds::SpeakerLock).
  std::uint64_t foreign_inputs = 0;
  std::uint64_t stops = 0, emergency_stops = 0;
  std::uint64_t idle_stops = 0;  ///< Stops sent to hold off the firmware's idle power-off
  /// Stops sent because no agent setpoint came for setpoint_valid_ms (the
  /// agent gone, or a link regained while it is): once per silence and
  /// connection, so the motors stop now rather than at the firmware's watchdog.
  std::uint64_t silence_stops = 0;
  std::uint64_t exit_stops = 0;  ///< Stops sent as Run ended (cflib's close_link does the same)
  std::uint64_t poses_forwarded = 0, poses_untracked = 0;
  /// Poses replaced by a newer one before the link thread sent them: only
  /// the newest goes up (mocap faster than the link thread's pass).
  std::uint64_t poses_superseded = 0;
  std::uint64_t imu = 0, estimates = 0, batteries = 0;
  std::uint64_t decode_errors = 0;
  std::uint64_t health_warnings = 0;  ///< seconds the link was unhealthy (radio: ack < 90%, > 10 ms)
  std::string last_health_warning;
  double ack_rate = -1;
  double rtt_s = -1;
  std::vector<std::string> warnings;
};

struct BridgeRunSummary {
  double wall_time_s = 0;
  bool interrupted = false;
  /// [us] from a setpoint's arrival at the bridge (DDS listener) to its
  /// packet handed to the link, over every forwarded setpoint.
  double setpoint_latency_p50_us = 0;
  double setpoint_latency_p99_us = 0;
  std::uint64_t latency_count = 0;
  std::vector<BridgeVehicleSummary> vehicles;
  std::string Text() const;
  std::string Json() const;
};

class BridgeNode {
 public:
  /// Creates readers, writers and one Connection per vehicle (links open on
  /// the link threads). Throws std::invalid_argument for bad options,
  /// dds::Error for DDS.
  BridgeNode(const dds::Participant& participant, const BridgeOptions& options);
  ~BridgeNode();
  BridgeNode(const BridgeNode&) = delete;
  BridgeNode& operator=(const BridgeNode&) = delete;

  /// Runs the link threads until `stop` (checked every 20 ms) or
  /// duration_s of wall time (< 0: no end), then sends every connected
  /// vehicle a stop setpoint (as cflib's close_link does), stops the
  /// setpoint re-sends and joins the threads. (Destroying the node without
  /// Run, or through an exception, still stops each open link's motors:
  /// connection::Connection's destructor does.)
  BridgeRunSummary Run(const std::atomic<bool>& stop, double duration_s = -1);

  /// A snapshot of vehicle i's connection, from any thread.
  connection::Status VehicleStatus(std::size_t i) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace sblimp::bridge
