// ScoreRecording: the per-vehicle join of GroundTruth and FullStateSetpoint
// on exact stamps. Stamps are read as int64 straight from SQLite (not through
// ForEachRow's doubles): a wall-clock stamp (~1.7e18 ns) does not fit a
// double exactly, and the join must be exact.

#include <sqlite3.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <set>
#include <unordered_map>

#include "detail/sql.h"
#include "sblimp/record/recorder.h"
#include "sblimp/report/report.h"

namespace sblimp::report {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kSaturationTolerance_N = 1e-9;

double Norm3(double x, double y, double z) { return std::sqrt(x * x + y * y + z * z); }

}  // namespace

std::int64_t detail::TimeOrigin(const record::RecordDb& db) {
  if (!HasTable(db, "GroundTruth")) return 0;
  Query q(db, "SELECT MIN(stamp_ns) FROM GroundTruth");
  if (q.Step() && !q.IsNull(0)) return q.Int64(0);
  return 0;
}

std::unordered_map<std::int64_t, detail::Reference> detail::LoadReferences(
    const record::RecordDb& db, std::uint16_t vehicle) {
  std::unordered_map<std::int64_t, Reference> refs;
  if (!HasTable(db, "FullStateSetpoint")) return refs;
  Query q(db,
          "SELECT stamp_ns, p_WB_x, p_WB_y, p_WB_z, v_WB_W_x, v_WB_W_y, v_WB_W_z "
          "FROM FullStateSetpoint WHERE vehicle_id = ? ORDER BY stamp_ns, seq");
  q.Bind(1, vehicle);
  while (q.Step()) {
    Reference& r = refs[q.Int64(0)];  // a later row of the same stamp wins
    for (int i = 0; i < 3; ++i) {
      r.p_WB[static_cast<std::size_t>(i)] = q.Double(1 + i);
      r.v_WB_W[static_cast<std::size_t>(i)] = q.Double(4 + i);
    }
  }
  return refs;
}

const RecoveryOptions& ScoreOptions::RecoveryFor(std::uint16_t id) const {
  const auto it = recovery_per_vehicle.find(id);
  return it != recovery_per_vehicle.end() ? it->second : recovery;
}

RunScore ScoreRecording(const record::RecordDb& db, const ScoreOptions& options) {
  if (!(options.settle_s >= 0.0) || !std::isfinite(options.settle_s))
    throw ReportError("settle_s must be a finite number >= 0, got " + std::to_string(options.settle_s));
  if (!(options.u_min_N < options.u_max_N))
    throw ReportError("u_min_N must be below u_max_N");
  if (const std::string bad = ValidateRecoveryOptions(options.recovery); !bad.empty())
    throw ReportError("recovery: " + bad);
  for (const auto& [id, o] : options.recovery_per_vehicle)
    if (const std::string bad = ValidateRecoveryOptions(o); !bad.empty())
      throw ReportError("vehicle " + std::to_string(id) + " recovery: " + bad);

  RunScore run;
  run.settle_s = options.settle_s;
  const std::int64_t origin_ns = detail::TimeOrigin(db);
  const std::int64_t settle_ns = origin_ns + std::llround(options.settle_s * 1e9);
  if (detail::HasTable(db, "GroundTruth")) {
    detail::Query q(db, "SELECT MAX(stamp_ns) FROM GroundTruth");
    if (q.Step() && !q.IsNull(0)) run.sim_time_s = static_cast<double>(q.Int64(0) - origin_ns) * 1e-9;
  }

  std::set<std::uint16_t> ids;
  for (const char* topic : {"GroundTruth", "FullStateSetpoint", "RotorCommand", "ContactEvent"})
    for (std::uint16_t id : db.Vehicles(topic)) ids.insert(id);

  for (std::uint16_t id : ids) {
    VehicleScore v;
    v.id = id;
    const auto refs = detail::LoadReferences(db, id);

    double sum_p = 0.0, sum_p2 = 0.0, sum_v = 0.0, max_speed = kNaN;
    std::int64_t first_ns = 0, last_ns = 0;
    bool have_last_stamp = false;
    std::int64_t last_stamp = 0;
    db.ForEachGroundTruth(id, [&](const record::GroundTruthRow& g) {
      if (g.stamp_ns < settle_ns) return true;
      if (have_last_stamp && g.stamp_ns == last_stamp) return true;  // duplicate stamp
      have_last_stamp = true;
      last_stamp = g.stamp_ns;
      const double speed = Norm3(g.v_WB_W[0], g.v_WB_W[1], g.v_WB_W[2]);
      if (std::isnan(max_speed) || speed > max_speed) max_speed = speed;
      const auto it = refs.find(g.stamp_ns);
      if (it == refs.end()) return true;
      const detail::Reference& r = it->second;
      const double ep = Norm3(g.p_WB[0] - r.p_WB[0], g.p_WB[1] - r.p_WB[1], g.p_WB[2] - r.p_WB[2]);
      const double ev =
          Norm3(g.v_WB_W[0] - r.v_WB_W[0], g.v_WB_W[1] - r.v_WB_W[1], g.v_WB_W[2] - r.v_WB_W[2]);
      if (v.samples == 0) {
        first_ns = g.stamp_ns;
        v.max_position_error_m = ep;
        v.max_velocity_error_mps = ev;
      }
      last_ns = g.stamp_ns;
      ++v.samples;
      sum_p += ep;
      sum_p2 += ep * ep;
      sum_v += ev;
      v.max_position_error_m = std::max(v.max_position_error_m, ep);
      v.max_velocity_error_mps = std::max(v.max_velocity_error_mps, ev);
      return true;
    });
    if (v.samples > 0) {
      const double n = static_cast<double>(v.samples);
      v.mean_position_error_m = sum_p / n;
      v.rms_position_error_m = std::sqrt(sum_p2 / n);
      v.mean_velocity_error_mps = sum_v / n;
      v.duration_s = static_cast<double>(last_ns - first_ns) * 1e-9;
    } else {
      v.mean_position_error_m = v.max_position_error_m = v.rms_position_error_m = kNaN;
      v.mean_velocity_error_mps = v.max_velocity_error_mps = kNaN;
    }
    v.max_speed_mps = max_speed;

    std::int64_t saturated = 0;
    if (detail::HasTable(db, "RotorCommand")) {
      detail::Query q(db,
                      "SELECT thrust_N_0, thrust_N_1, thrust_N_2, thrust_N_3 FROM RotorCommand "
                      "WHERE vehicle_id = ? AND armed <> 0 AND stamp_ns >= ?");
      q.Bind(1, id);
      q.Bind(2, settle_ns);
      while (q.Step()) {
        ++v.armed_commands;
        bool at_limit = false;
        for (int i = 0; i < 4; ++i) {
          const double u = q.Double(i);
          at_limit = at_limit || std::abs(u - options.u_min_N) <= kSaturationTolerance_N ||
                     std::abs(u - options.u_max_N) <= kSaturationTolerance_N;
        }
        if (at_limit) ++saturated;
      }
    }
    v.saturation_share = v.armed_commands > 0
                             ? static_cast<double>(saturated) / static_cast<double>(v.armed_commands)
                             : kNaN;
    v.contacts = db.CountRows("ContactEvent", id);
    v.recovery = ScoreRecovery(db, id, options.RecoveryFor(id));
    run.vehicles.push_back(v);
  }
  return run;
}

VehicleScore Totals(const RunScore& score) {
  VehicleScore t;
  t.id = 0;
  double sum_p = 0.0, sum_p2 = 0.0, sum_v = 0.0, saturated = 0.0;
  t.max_position_error_m = t.max_velocity_error_mps = t.max_speed_mps = kNaN;
  auto max_of = [](double& into, double x) {
    if (!std::isnan(x) && (std::isnan(into) || x > into)) into = x;
  };
  for (const VehicleScore& v : score.vehicles) {
    t.contacts += v.contacts;
    t.duration_s = std::max(t.duration_s, v.duration_s);
    max_of(t.max_speed_mps, v.max_speed_mps);
    if (v.armed_commands > 0) {
      t.armed_commands += v.armed_commands;
      saturated += v.saturation_share * static_cast<double>(v.armed_commands);
    }
    if (v.samples == 0) continue;
    const double n = static_cast<double>(v.samples);
    t.samples += v.samples;
    sum_p += v.mean_position_error_m * n;
    sum_p2 += v.rms_position_error_m * v.rms_position_error_m * n;
    sum_v += v.mean_velocity_error_mps * n;
    max_of(t.max_position_error_m, v.max_position_error_m);
    max_of(t.max_velocity_error_mps, v.max_velocity_error_mps);
  }
  if (t.samples > 0) {
    const double n = static_cast<double>(t.samples);
    t.mean_position_error_m = sum_p / n;
    t.rms_position_error_m = std::sqrt(sum_p2 / n);
    t.mean_velocity_error_mps = sum_v / n;
  } else {
    t.mean_position_error_m = t.rms_position_error_m = t.mean_velocity_error_mps = kNaN;
  }
  t.saturation_share =
      t.armed_commands > 0 ? saturated / static_cast<double>(t.armed_commands) : kNaN;
  return t;
}

}  // namespace sblimp::report
