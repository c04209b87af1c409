#pragma once
/// @file
/// sblimp-report's engine: how well each blimp of a recorded run tracked
/// its reference.
///
/// Inputs: a recording (tools/record, schema in recorder.h): per vehicle
/// GroundTruth (the world, once per control tick, stamped t_k),
/// FullStateSetpoint (the agent's reference after the geofence, stamped
/// with the same t_k), RotorCommand and ContactEvent rows; optionally the
/// world's sim_summary.json.
/// Outputs: a RunScore (per vehicle tracking errors, speed, saturation,
/// contacts and their recovery episodes, recovery.h; the expectations'
/// results, expectations.h), printed as a table (SummaryTable), written as
/// summary.json (SummaryJson) and a JUnit XML report (JUnitXml), and drawn
/// as PNGs (WritePlots, gnuplot).
/// Parameters: ScoreOptions (with the RecoveryOptions).
///
/// Time: every stamp is measured from the recording's origin, its earliest
/// GroundTruth stamp (sim time 0 for a world that starts at 0; the first
/// wall-clock sample for real vehicles), and samples earlier than
/// origin + settle_s are left out of every statistic except contacts.
///
/// Join: a GroundTruth row and a FullStateSetpoint row of one vehicle
/// belong together when their stamp_ns are equal (exact int64). A stamp
/// recorded twice counts once (the first GroundTruth, the last setpoint).
/// GroundTruth rows without a setpoint still count for max_speed_mps.

#include <cstdint>
#include <limits>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "sblimp/record/record_db.h"
#include "sblimp/report/expectations.h"
#include "sblimp/report/recovery.h"

namespace sblimp::report {

/// A run directory, recording or sim summary that cannot be read.
class ReportError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct ScoreOptions {
  /// [s], >= 0: skip the start (estimator converging, take-off).
  double settle_s = 5.0;
  /// [N] rotor limits; a command within 1e-9 N of either is saturated.
  double u_max_N = 0.15;
  double u_min_N = 0.0;
  /// How every vehicle's recovery from contacts is measured (recovery.h),
  /// unless recovery_per_vehicle names it (a swarm file's expect block).
  RecoveryOptions recovery;
  std::map<std::uint16_t, RecoveryOptions> recovery_per_vehicle;
  const RecoveryOptions& RecoveryFor(std::uint16_t id) const;
};

/// One vehicle's life in the run, [s] from the recording's origin (sim
/// time 0); NaN: it did not happen.
struct VehicleTimeline {
  double agent_lost_s = std::numeric_limits<double>::quiet_NaN();  ///< first "agent gone" / "not ready"
  double agent_back_s = std::numeric_limits<double>::quiet_NaN();  ///< ready again after that
  double watchdog_hold_s = std::numeric_limits<double>::quiet_NaN();  ///< first level hover
  double watchdog_stop_s = std::numeric_limits<double>::quiet_NaN();  ///< first locked (rotors off)
  double latched_s = std::numeric_limits<double>::quiet_NaN();  ///< supervisor motors off, latched
  std::string latched_reason;
  std::int64_t lost_samples = 0;  ///< Header.seq gaps on its topics in the recording
  /// What its agent refused at its seam (VehicleStatus.rejections, the
  /// largest count recorded), by counter name; only the counters above 0.
  std::map<std::string, std::int64_t> rejections;
  bool flagged() const;           ///< any of the above but rejections
};

/// One vehicle's score. NaN where there was nothing to measure (no joined
/// sample, no armed command); JSON null, "-" in the table.
struct VehicleScore {
  std::uint16_t id = 0;
  std::int64_t samples = 0;  ///< joined (truth, reference) pairs after settle
  double mean_position_error_m = 0.0;  ///< |p_truth - p_ref|, 2-norm
  double max_position_error_m = 0.0;
  double rms_position_error_m = 0.0;
  double mean_velocity_error_mps = 0.0;  ///< |v_truth - v_ref|, 2-norm
  double max_velocity_error_mps = 0.0;
  double max_speed_mps = 0.0;  ///< |v_truth| over every GroundTruth row after settle
  /// Armed RotorCommands after settle with any rotor within 1e-9 N of
  /// u_min_N or u_max_N, as a fraction 0..1 of armed_commands.
  double saturation_share = 0.0;
  std::int64_t armed_commands = 0;  ///< armed RotorCommands after settle
  std::int64_t contacts = 0;        ///< ContactEvent rows of the vehicle, whole run
  double duration_s = 0.0;          ///< first to last joined sample after settle
  VehicleRecovery recovery;         ///< its contacts and recovery episodes
  VehicleTimeline timeline;         ///< filled by JudgeRun
};

/// The few fields of the world's sim_summary.json a report shows.
struct SimSummary {
  std::string mode;  ///< "lockstep", "realtime", "freerun"
  std::string world;
  std::uint64_t seed = 0;
  std::int64_t ticks = 0;
  double sim_time_s = 0.0;
  double wall_time_s = 0.0;
  double real_time_factor = 0.0;
  std::int64_t missed_ticks = 0;
  std::int64_t contacts = 0;
  std::string truth_digest;  ///< hex, as the sim prints it
  bool interrupted = false;  ///< stopped by a signal before its duration
  struct Event {
    double t_s = 0;  ///< [s] sim time since the run's start
    std::string what;  ///< "agent gone", "watchdog locked", ... (sim_node.h)
  };
  struct Vehicle {
    std::uint16_t id = 0;
    std::int64_t contacts = 0;
    std::int64_t commands = 0;
    std::int64_t missed_ticks = 0;
    std::int64_t foreign_commands = 0;  ///< RotorCommands the world refused: not from its agent
    std::int64_t foreign_statuses = 0;  ///< VehicleStatus ignored: another participant's
    std::vector<Event> events;
  };
  std::vector<Vehicle> vehicles;
};

/// What sblimp-launch saw of its processes (RUN_DIR/launch.json), and the
/// swarm file's verdict tolerances and expectations.
struct LaunchRecord {
  std::string swarm;  ///< the swarm file's name (its stem: "three"), for JUnit
  /// Per vehicle that has any, resolved (expectations.h).
  std::vector<VehicleExpectations> expectations;
  struct Child {
    std::string name;        ///< "record", "agent-3", "sim", "bridge"
    int restarts = 0;
    bool ended_early = false;  ///< ended during the run and was not restarted
    int exit_code = 0;         ///< of its last end during the run (128 + signal)
  };
  std::vector<Child> children;
  int world_exit_code = 0;
  std::int64_t missed_ticks_max = 0;
  std::int64_t lost_samples_max = 0;
  std::int64_t recorder_restarts_max = 0;
};

/// The verdict's reason for a child that ended during the run.
std::string DiedReason(const LaunchRecord::Child& child);

/// Reads launch.json. Throws ReportError when unreadable or no object.
LaunchRecord ReadLaunchRecord(const std::string& path);
/// launch.json's text.
std::string LaunchJson(const LaunchRecord& launch);

/// Samples missing from the recording for one topic and vehicle.
struct GapCount {
  std::string topic;
  std::int64_t vehicle = -1;  ///< -1: no vehicle (swarm-wide topics)
  std::int64_t lost = 0;      ///< sum of (got_seq - expected_seq)
  bool best_effort = false;   ///< a real-time sensor topic (loss allowed, named)
};

/// Whether a run can be trusted: clean, or the reasons it is not.
struct Verdict {
  bool clean = true;
  std::vector<std::string> reasons;  ///< each makes the run fail
  std::vector<std::string> notes;    ///< named, tolerated (swarm file, best effort)
  /// "verdict: clean ..." or "verdict: FAILED: reason; reason"
  std::string Line() const;
};

struct RunScore {
  std::vector<VehicleScore> vehicles;  ///< ascending id
  double settle_s = 0.0;               ///< the ScoreOptions used
  /// Last minus first GroundTruth stamp of the recording [s].
  double sim_time_s = 0.0;
  std::optional<SimSummary> sim;  ///< when a sim_summary.json was merged
  std::optional<LaunchRecord> launch;  ///< when a launch.json was merged
  std::vector<GapCount> gaps;     ///< filled by JudgeRun
  std::int64_t outages = 0;       ///< recorder restarts on this recording
  double outage_s = 0.0;          ///< [s] wall time no recorder ran, summed
  Verdict verdict;                ///< filled by JudgeRun
  /// launch->expectations checked, filled by JudgeRun.
  std::vector<ExpectationResult> expectations;
};

/// The whole swarm as one row: samples and contacts summed, means and
/// saturation weighted by their counts, RMS pooled, maxima over vehicles,
/// the longest duration. id is 0.
VehicleScore Totals(const RunScore& score);

/// Scores every vehicle that has a GroundTruth, FullStateSetpoint,
/// RotorCommand or ContactEvent row, and its recovery from contacts
/// (ScoreRecovery with options.RecoveryFor(id)). Throws ReportError for bad
/// options, record::RecordError for an unreadable file.
RunScore ScoreRecording(const record::RecordDb& db, const ScoreOptions& options);

/// Fills every vehicle's timeline, the gaps and outages, and the verdict,
/// from the recording (gaps, outages, VehicleStatus) and whatever of
/// score->sim and score->launch is present. A run is not clean when: the
/// world or any process died during the run and was not restarted; a
/// vehicle's supervisor latched its motors off, or the world's watchdog
/// stopped its rotors (an e-stop or a land is no failure); samples were
/// lost (any reliable topic; sensor topics too in lockstep) beyond
/// lost_samples_max; lockstep missed more ticks than missed_ticks_max;
/// the recorder restarted more than recorder_restarts_max times; the
/// recording ends short of the world's run, or lacks a vehicle of it; the
/// run was interrupted; an expectation of score->launch failed
/// (CheckExpectations, one reason each; results in score->expectations).
void JudgeRun(const record::RecordDb& db, RunScore* score);

/// Reads a sim_summary.json (sblimp-sim's --summary). Unknown fields are
/// ignored, missing ones keep their defaults. Throws ReportError when the
/// file cannot be read or is no JSON object.
SimSummary ReadSimSummary(const std::string& path);

/// Aligned table for people: a header line, one row per vehicle, totals;
/// then the contacts and recovery episodes, and the expectations (one line
/// each, pass or FAIL), when there are any.
std::string SummaryTable(const RunScore& score);
/// summary.json: settle_s, sim_time_s, per vehicle every VehicleScore
/// field (with "recovery": {tolerance_m, hold_s, contact_events: [{t_s,
/// contact_id, other_kind, other_id, impulse_Ns, normal_speed_mps,
/// episode}], episodes: [{first_contact_s, last_contact_s, contacts,
/// max_excursion_m, max_excursion_at_s, recovered, recovered_at_s,
/// recovery_s, why_not}]}, null where never), "totals", "expectations"
/// ([{vehicle, key, expected, measured, passed, why}]), and "sim" (the
/// merged summary) or null.
std::string SummaryJson(const RunScore& score);

struct PlotResult {
  bool plotted = false;             ///< gnuplot ran and succeeded
  std::string message;              ///< why not, when !plotted
  std::vector<std::string> files;   ///< PNGs written
};

/// Writes into `dir` (created) one data file per vehicle (path_v<id>.dat:
/// t_s, truth x y z, reference x y z, position error; at most ~4000 rows,
/// evenly thinned), plots.gp, and runs gnuplot on it:
///   paths_top_down.png  x-y path of every blimp (solid) against its
///                       reference (dashed), equal axes, key by vehicle id
///   position_error.png  |p_truth - p_ref| over time per blimp, settle marked
///   recovery_v<id>_<k>.png  per recovery episode k (1-based) of vehicle
///                       id: its position error from 3 s before the first
///                       contact to recovery + hold_s (or the end), the
///                       tolerance, the contacts and the recovery marked
///                       (data: recovery_v<id>_<k>.dat)
/// Without gnuplot it writes the data and script and returns plotted =
/// false with the reason; throws ReportError only when `dir` is unwritable.
PlotResult WritePlots(const record::RecordDb& db, const RunScore& score, const std::string& dir);

}  // namespace sblimp::report
