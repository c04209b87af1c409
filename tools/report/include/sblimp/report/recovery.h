#pragma once
/// @file
/// Collision recovery: for each contact of a vehicle, how far it was thrown
/// off its reference and how long it took to get back.
///
/// Inputs: a recording (any run, sim or real): the vehicle's ContactEvent
/// rows (stamp_ns, contact_id, body_a/body_b kind and id, impulse_Ns,
/// normal_speed_mps; columns the recording lacks read as NaN; the other
/// body is body_b, or body_a where body_b is the vehicle itself), and its
/// position error |p_truth - p_ref| (2-norm, [m]) at every joined
/// (GroundTruth, FullStateSetpoint) stamp, joined as ScoreRecording joins
/// them (report.h: exact stamp_ns; the first GroundTruth and the last
/// setpoint of a stamp). Every joined sample counts, settle_s or not: a
/// contact during take-off is still a contact to recover from.
/// Outputs: VehicleRecovery (the contacts, and the episodes they form).
/// Parameters: RecoveryOptions.
///
/// Recovered: a vehicle is "recovered at t_r" when its error is within
/// tolerance_m at every joined sample from t_r to t_r + hold_s, and the
/// recording has samples up to at least t_r + hold_s. t_r is the earliest
/// such joined stamp at or after the episode's last contact. The recovery
/// time is t_r minus the episode's first contact.
///
/// Episodes: contacts come in bursts (a bounce is several events within a
/// second; a blimp may scrape the same frame twice). Events are taken in
/// time order; the first starts an episode, and a later one joins the open
/// episode when it begins before that episode's recovery is confirmed,
/// i.e. before t_r + hold_s (or at any time, when the episode never
/// recovered). A contact that joins moves the search for t_r to after it,
/// so an episode recovers only once after its last contact. A contact at
/// or after t_r + hold_s starts a new episode.
///
/// Excursion: the largest error of the joined samples from the episode's
/// first contact to t_r + hold_s (to the end of the recording when it
/// never recovered), and when it was.
///
/// Not recovered ("never"), with the reason in `unrecovered_why`: the
/// vehicle got back within tolerance but the recording ended before hold_s
/// had passed; it never got back within tolerance before the end; or
/// there is no joined sample at or after the contact to measure (no
/// reference recorded: a recording that lacks what this needs is said, not
/// scored as a recovery). A hold window counts the samples recorded in it:
/// a gap in the recording inside it is no evidence either way.
///
/// Time: seconds from the recording's origin (report.h, its earliest
/// GroundTruth stamp).

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "sblimp/record/record_db.h"

namespace sblimp::report {

/// How recovery is measured. Each is validated by ValidateRecoveryOptions.
struct RecoveryOptions {
  /// [m], [1e-4, 10], default 0.05: "back" means |p_truth - p_ref| <= this.
  double tolerance_m = 0.05;
  /// [s], [0, 3600], default 5: and staying back this long.
  double hold_s = 5.0;
};

inline constexpr double kRecoveryToleranceMin_m = 1e-4;
inline constexpr double kRecoveryToleranceMax_m = 10.0;
inline constexpr double kRecoveryHoldMax_s = 3600.0;

/// "" when valid, else which value is wrong and why ("tolerance_m = -1
/// is outside [0.0001, 10] m").
std::string ValidateRecoveryOptions(const RecoveryOptions& options);

/// One ContactEvent row of the vehicle.
struct ContactRecord {
  std::uint64_t contact_id = 0;
  double t_s = 0.0;  ///< [s] from the recording's origin
  /// What the vehicle hit: "vehicle", "obstacle", "ground", or "kind N"
  /// for a BodyKind this build does not know.
  std::string other_kind;
  std::int64_t other_id = 0;  ///< vehicle id, obstacle index, 0 for ground
  double impulse_Ns = std::numeric_limits<double>::quiet_NaN();       ///< [N s] normal impulse
  double normal_speed_mps = std::numeric_limits<double>::quiet_NaN();  ///< [m/s] approaching > 0
  /// The vehicle's own part that touched (ContactEvent.part_a): "balloon",
  /// "gondola", or "-" for a recording made before parts were reported.
  std::string part = "-";
  int episode = 0;  ///< 1-based index into VehicleRecovery::episodes
};

/// Contacts grouped into one disturbance, and what followed it.
struct RecoveryEpisode {
  double first_contact_s = 0.0;  ///< [s]
  double last_contact_s = 0.0;   ///< [s]
  int contacts = 0;              ///< ContactEvent rows in it, >= 1
  /// [m] largest |p_truth - p_ref| (see the file's doc); NaN without samples.
  double max_excursion_m = std::numeric_limits<double>::quiet_NaN();
  double max_excursion_at_s = std::numeric_limits<double>::quiet_NaN();  ///< [s]
  bool recovered = false;
  double recovered_at_s = std::numeric_limits<double>::quiet_NaN();  ///< [s] t_r; NaN: never
  double recovery_s = std::numeric_limits<double>::quiet_NaN();  ///< [s] t_r - first contact
  std::string unrecovered_why;  ///< "" when recovered
  /// [s] where the episode's plot ends: t_r + hold_s, or the recording's end.
  double window_end_s = std::numeric_limits<double>::quiet_NaN();
};

struct VehicleRecovery {
  RecoveryOptions options;             ///< what it was measured with
  std::vector<ContactRecord> contacts;  ///< time order
  std::vector<RecoveryEpisode> episodes;
  bool has_contact_table = false;  ///< the recording has a ContactEvent table at all
  std::int64_t samples = 0;        ///< joined samples, whole run
};

/// One vehicle's contacts and episodes. Throws ReportError for invalid
/// options, record::RecordError for an unreadable recording.
VehicleRecovery ScoreRecovery(const record::RecordDb& db, std::uint16_t vehicle,
                              const RecoveryOptions& options);

/// A joined sample: time [s] from origin and position error [m].
struct ErrorSample {
  double t_s = 0.0;
  double error_m = 0.0;
};
/// The vehicle's joined position errors, whole run, time order (what
/// ScoreRecovery measures, and what the episode plots draw).
std::vector<ErrorSample> PositionErrors(const record::RecordDb& db, std::uint16_t vehicle);

/// The episodes of `contacts` (time order; each one's `episode` is set)
/// over `errors` (time order): the grouping and search the file's doc
/// describes, without a recording.
std::vector<RecoveryEpisode> GroupAndRecover(std::vector<ContactRecord>* contacts,
                                             const std::vector<ErrorSample>& errors,
                                             const RecoveryOptions& options);

}  // namespace sblimp::report
