// ScoreRecovery: contacts grouped into episodes, and the search for the
// time each episode's vehicle was back on its reference to stay
// (recovery.h has the rules).

#include "sblimp/report/recovery.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "detail/sql.h"
#include "sblimp.h"
#include "sblimp/report/report.h"

namespace sblimp::report {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// [s] Stamps are whole nanoseconds turned into seconds: a hold of exactly
// hold_s must not miss by a rounding.
constexpr double kTimeSlack_s = 1e-9;

std::string Num(double x, const char* format) {
  char b[48];
  std::snprintf(b, sizeof b, format, x);
  return b;
}

std::string KindName(std::int64_t kind) {
  switch (kind) {
    case sblimp_BODY_KIND_VEHICLE: return "vehicle";
    case sblimp_BODY_KIND_OBSTACLE: return "obstacle";
    case sblimp_BODY_KIND_GROUND: return "ground";
    default: return "kind " + std::to_string(kind);
  }
}

struct Search {
  bool recovered = false;
  double t_r = kNaN;
  std::string why;
};

// The earliest t_r at or after from_s (recovery.h), or why there is none.
Search FindRecovery(const std::vector<ErrorSample>& errors, double from_s,
                    const RecoveryOptions& o) {
  Search s;
  auto it = std::lower_bound(errors.begin(), errors.end(), from_s - kTimeSlack_s,
                             [](const ErrorSample& e, double t) { return e.t_s < t; });
  if (it == errors.end()) {
    s.why = "no joined truth and reference sample at or after the contact to measure it by";
    return s;
  }
  double candidate = kNaN;
  bool ever_back = false;
  for (; it != errors.end(); ++it) {
    if (!(it->error_m <= o.tolerance_m)) {
      candidate = kNaN;
      continue;
    }
    ever_back = true;
    if (std::isnan(candidate)) candidate = it->t_s;
    if (it->t_s - candidate >= o.hold_s - kTimeSlack_s) {
      s.recovered = true;
      s.t_r = candidate;
      return s;
    }
  }
  const double end_s = errors.back().t_s;
  const std::string tol = Num(o.tolerance_m, "%.3g m");
  const std::string hold = Num(o.hold_s, "%.3g s");
  if (!std::isnan(candidate))
    s.why = "back within " + tol + " at " + Num(candidate, "%.2f s") + ", but the run ended " +
            Num(end_s - candidate, "%.2f s") + " later, before the " + hold + " hold";
  else if (ever_back)
    s.why = "never stayed within " + tol + " for " + hold + " before the run ended at " +
            Num(end_s, "%.2f s");
  else
    s.why = "never back within " + tol + " before the run ended at " + Num(end_s, "%.2f s");
  return s;
}

}  // namespace

std::string ValidateRecoveryOptions(const RecoveryOptions& o) {
  if (!(o.tolerance_m >= kRecoveryToleranceMin_m && o.tolerance_m <= kRecoveryToleranceMax_m))
    return "tolerance_m = " + Num(o.tolerance_m, "%g") + " is outside [" +
           Num(kRecoveryToleranceMin_m, "%g") + ", " + Num(kRecoveryToleranceMax_m, "%g") + "] m";
  if (!(o.hold_s >= 0.0 && o.hold_s <= kRecoveryHoldMax_s))
    return "hold_s = " + Num(o.hold_s, "%g") + " is outside [0, " + Num(kRecoveryHoldMax_s, "%g") +
           "] s";
  return "";
}

std::vector<ErrorSample> PositionErrors(const record::RecordDb& db, std::uint16_t vehicle) {
  std::vector<ErrorSample> out;
  const auto refs = detail::LoadReferences(db, vehicle);
  if (refs.empty()) return out;
  const std::int64_t origin_ns = detail::TimeOrigin(db);
  bool have_last = false;
  std::int64_t last_stamp = 0;
  db.ForEachGroundTruth(vehicle, [&](const record::GroundTruthRow& g) {
    if (have_last && g.stamp_ns == last_stamp) return true;  // the first of a stamp counts
    have_last = true;
    last_stamp = g.stamp_ns;
    const auto it = refs.find(g.stamp_ns);
    if (it == refs.end()) return true;
    const auto& r = it->second.p_WB;
    const double dx = g.p_WB[0] - r[0], dy = g.p_WB[1] - r[1], dz = g.p_WB[2] - r[2];
    out.push_back({static_cast<double>(g.stamp_ns - origin_ns) * 1e-9,
                   std::sqrt(dx * dx + dy * dy + dz * dz)});
    return true;
  });
  return out;
}

std::vector<RecoveryEpisode> GroupAndRecover(std::vector<ContactRecord>* contacts,
                                             const std::vector<ErrorSample>& errors,
                                             const RecoveryOptions& options) {
  std::vector<RecoveryEpisode> episodes;
  const std::size_t n = contacts->size();
  std::size_t i = 0;
  while (i < n) {
    RecoveryEpisode ep;
    ep.first_contact_s = ep.last_contact_s = (*contacts)[i].t_s;
    std::size_t end = i + 1;  // contacts [i, end) are in the episode
    Search found = FindRecovery(errors, ep.last_contact_s, options);
    while (end < n) {
      if (found.recovered && (*contacts)[end].t_s >= found.t_r + options.hold_s) break;
      // Never recovered: every later contact is part of the same trouble.
      end = found.recovered ? end + 1 : n;
      ep.last_contact_s = (*contacts)[end - 1].t_s;
      found = FindRecovery(errors, ep.last_contact_s, options);
    }
    ep.contacts = static_cast<int>(end - i);
    for (std::size_t k = i; k < end; ++k) (*contacts)[k].episode = static_cast<int>(episodes.size()) + 1;
    ep.recovered = found.recovered;
    ep.unrecovered_why = found.why;
    if (found.recovered) {
      ep.recovered_at_s = found.t_r;
      ep.recovery_s = found.t_r - ep.first_contact_s;
      ep.window_end_s = found.t_r + options.hold_s;
    } else {
      ep.window_end_s = errors.empty() ? ep.last_contact_s : std::max(errors.back().t_s, ep.last_contact_s);
    }
    for (const ErrorSample& e : errors) {
      if (e.t_s < ep.first_contact_s - kTimeSlack_s) continue;
      if (e.t_s > ep.window_end_s + kTimeSlack_s) break;
      if (std::isnan(ep.max_excursion_m) || e.error_m > ep.max_excursion_m) {
        ep.max_excursion_m = e.error_m;
        ep.max_excursion_at_s = e.t_s;
      }
    }
    episodes.push_back(ep);
    i = end;
  }
  return episodes;
}

namespace {
// ContactEvent.part_* (sblimp_VehiclePart) as the table names it.
std::string PartName(const detail::Query& q, int column) {
  if (q.IsNull(column)) return "-";
  switch (q.Int64(column)) {
    case sblimp_VEHICLE_PART_BALLOON: return "balloon";
    case sblimp_VEHICLE_PART_GONDOLA: return "gondola";
    case sblimp_VEHICLE_PART_NONE: return "-";
    default: return "part " + std::to_string(q.Int64(column));
  }
}
}  // namespace

VehicleRecovery ScoreRecovery(const record::RecordDb& db, std::uint16_t vehicle,
                              const RecoveryOptions& options) {
  if (const std::string bad = ValidateRecoveryOptions(options); !bad.empty()) throw ReportError(bad);
  VehicleRecovery r;
  r.options = options;
  r.has_contact_table = detail::HasTable(db, "ContactEvent");
  if (r.has_contact_table) {
    const std::int64_t origin_ns = detail::TimeOrigin(db);
    // Only the columns this recording has: an older (or newer) schema
    // still gives its contacts, with NaN where a field is missing.
    std::string columns = "stamp_ns";
    const char* const kOptional[] = {"contact_id", "body_b_kind", "body_b_id", "impulse_Ns",
                                     "normal_speed_mps", "body_a_kind", "body_a_id", "part_a",
                                     "part_b"};
    for (const char* column : kOptional)
      columns += std::string(", ") + (detail::HasColumn(db, "ContactEvent", column) ? column : "NULL");
    detail::Query q(db, "SELECT " + columns +
                            " FROM ContactEvent WHERE vehicle_id = ? ORDER BY stamp_ns, seq");
    q.Bind(1, vehicle);
    while (q.Step()) {
      ContactRecord c;
      c.t_s = static_cast<double>(q.Int64(0) - origin_ns) * 1e-9;
      c.contact_id = q.IsNull(1) ? 0 : static_cast<std::uint64_t>(q.Int64(1));
      // The other body is body_b (ContactEvent's contract: the vehicle is
      // body_a); a world that sends both vehicles of a contact the same
      // (a, b) names this vehicle as body_b, and then the other is body_a.
      const bool self_is_b = !q.IsNull(2) && !q.IsNull(3) && q.Int64(2) == sblimp_BODY_KIND_VEHICLE &&
                             q.Int64(3) == vehicle && !q.IsNull(6) && !q.IsNull(7);
      const int kind = self_is_b ? 6 : 2, id = self_is_b ? 7 : 3;
      c.other_kind = q.IsNull(kind) ? "?" : KindName(q.Int64(kind));
      c.other_id = q.IsNull(id) ? -1 : q.Int64(id);
      c.impulse_Ns = q.Double(4);
      c.normal_speed_mps = q.Double(5);
      c.part = PartName(q, self_is_b ? 9 : 8);
      r.contacts.push_back(c);
    }
  }
  const std::vector<ErrorSample> errors = PositionErrors(db, vehicle);
  r.samples = static_cast<std::int64_t>(errors.size());
  r.episodes = GroupAndRecover(&r.contacts, errors, options);
  return r;
}

}  // namespace sblimp::report
