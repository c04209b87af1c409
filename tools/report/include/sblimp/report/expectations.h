#pragma once
/// @file
/// Expectations: what a swarm file says a run must show (its `expect:`
/// blocks, config/swarm_config.h), checked against the run's score, and
/// the JUnit XML report CI systems read.
///
/// Inputs: the RunScore (report.h) with each vehicle's recovery
/// (recovery.h), and each vehicle's expectations, resolved (the swarm
/// file's top-level `expect:` overridden key by key by the vehicle's own),
/// handed from sblimp-launch to sblimp-report in launch.json.
/// Outputs: one ExpectationResult per (vehicle, key) set: the measured
/// value, pass or fail and why. JudgeRun makes each failure a reason of the
/// verdict ("expectation failed: vehicle 1 recovered_within_s 30: never
/// recovered ...").
///
/// The checks (units as in the key names):
///   recovered_within_s  every recovery episode of the vehicle recovered,
///                       within this many seconds of its first contact
///   max_excursion_m     no episode's excursion beyond this
///   contacts_min        at least this many ContactEvent rows (whole run)
///   contacts_max        at most this many
///   mean_error_m        mean |p_truth - p_ref| after settle at most this
/// A check that cannot be measured fails, saying why; it never passes
/// silently: recovered_within_s and max_excursion_m need at least one
/// contact (and a ContactEvent table); contacts_min/max need the table;
/// mean_error_m needs joined samples after settle; every check needs the
/// vehicle in the recording. ContactEvent rows are the world's: a real
/// vehicle (no sim) has none, so its contact expectations fail.
/// tolerance_m and hold_s are no checks: they say how that vehicle's
/// recovery is measured (RecoveryOptions), expectations or not.

#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <vector>

namespace sblimp::report {

struct RunScore;

/// One vehicle's expectations; a key not set is not checked.
struct VehicleExpectations {
  std::uint16_t vehicle = 0;
  std::optional<double> recovered_within_s;  ///< [s]
  std::optional<double> max_excursion_m;     ///< [m]
  std::optional<std::int64_t> contacts_min;  ///< [ContactEvent rows]
  std::optional<std::int64_t> contacts_max;  ///< [ContactEvent rows]
  std::optional<double> mean_error_m;        ///< [m]
  std::optional<double> tolerance_m;  ///< [m] RecoveryOptions::tolerance_m for this vehicle
  std::optional<double> hold_s;       ///< [s] RecoveryOptions::hold_s for this vehicle
};

struct ExpectationResult {
  std::uint16_t vehicle = 0;
  std::string key;       ///< "recovered_within_s"
  std::string expected;  ///< the swarm file's value as written, with unit: "30 s"
  std::string measured;  ///< "12.40 s", "never recovered", "-" (could not measure)
  bool passed = false;
  std::string why;  ///< for a failure: what was measured against what, and why
  /// "  vehicle 1  recovered_within_s  <= 30 s  measured 12.40 s  pass", one
  /// line; a failure ends "FAIL: WHY".
  std::string Line() const;
  /// The verdict's reason: "expectation failed: vehicle 1 recovered_within_s 30 s: WHY"
  std::string Reason() const;
};

/// Every set key of every vehicle's expectations, in the order given, keys
/// in the order of the file's doc.
std::vector<ExpectationResult> CheckExpectations(const RunScore& score,
                                                 const std::vector<VehicleExpectations>& expect);

/// `text` made safe for XML text and attribute values (&, <, >, ", ' as
/// entities; tab, newline and carriage return as character references;
/// other control characters, which XML 1.0 cannot carry, as '?').
std::string XmlEscaped(const std::string& text);

/// A JUnit XML report of the run: one <testsuite name="sblimp.SUITE">; a
/// testcase "verdict" (classname sblimp.SUITE) that fails with the
/// verdict's reasons; one testcase per expectation (classname
/// sblimp.SUITE.vehicleN, name the key) with a <failure message="...">
/// (measured against expected, and why) when it failed. The suite's and
/// the verdict's time is the world's wall time when its summary is merged.
std::string JUnitXml(const RunScore& score, const std::string& suite);

}  // namespace sblimp::report
