// What sblimp-report prints and writes: the table, summary.json, and the
// reader of sblimp-sim's sim_summary.json.

#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iomanip>
#include <map>
#include <memory>
#include <sstream>
#include <vector>

#include "sblimp/common/json_string.h"
#include "sblimp/report/json.h"
#include "sblimp/report/report.h"

namespace sblimp::report {
namespace {

// Numbers for people: NaN (nothing measured) as "-".
std::string Fixed(double x, int precision) {
  if (std::isnan(x)) return "-";
  char b[64];
  std::snprintf(b, sizeof b, "%.*f", precision, x);
  return b;
}

// Numbers for JSON: NaN and infinities as null; otherwise the shortest of
// 15..17 digits that reads back as the same double.
std::string JsonNumber(double x) {
  if (!std::isfinite(x)) return "null";
  char b[64];
  for (int digits = 15; digits <= 17; ++digits) {
    std::snprintf(b, sizeof b, "%.*g", digits, x);
    if (std::strtod(b, nullptr) == x) break;
  }
  return b;
}

std::string RecoveryJson(const VehicleRecovery& r) {
  std::ostringstream o;
  o << "{\"tolerance_m\": " << JsonNumber(r.options.tolerance_m)
    << ", \"hold_s\": " << JsonNumber(r.options.hold_s) << ", \"contact_events\": [";
  for (std::size_t i = 0; i < r.contacts.size(); ++i) {
    const ContactRecord& c = r.contacts[i];
    o << (i ? ", " : "") << "{\"t_s\": " << JsonNumber(c.t_s) << ", \"contact_id\": " << c.contact_id
      << ", \"part\": " << common::JsonQuoted(c.part)
      << ", \"other_kind\": " << common::JsonQuoted(c.other_kind) << ", \"other_id\": " << c.other_id
      << ", \"impulse_Ns\": " << JsonNumber(c.impulse_Ns)
      << ", \"normal_speed_mps\": " << JsonNumber(c.normal_speed_mps) << ", \"episode\": " << c.episode
      << "}";
  }
  o << "], \"episodes\": [";
  for (std::size_t i = 0; i < r.episodes.size(); ++i) {
    const RecoveryEpisode& e = r.episodes[i];
    o << (i ? ", " : "") << "{\"first_contact_s\": " << JsonNumber(e.first_contact_s)
      << ", \"last_contact_s\": " << JsonNumber(e.last_contact_s) << ", \"contacts\": " << e.contacts
      << ", \"max_excursion_m\": " << JsonNumber(e.max_excursion_m)
      << ", \"max_excursion_at_s\": " << JsonNumber(e.max_excursion_at_s)
      << ", \"recovered\": " << (e.recovered ? "true" : "false")
      << ", \"recovered_at_s\": " << JsonNumber(e.recovered_at_s)
      << ", \"recovery_s\": " << JsonNumber(e.recovery_s)
      << ", \"why_not\": " << (e.recovered ? std::string("null") : common::JsonQuoted(e.unrecovered_why))
      << "}";
  }
  o << "]}";
  return o.str();
}

std::string VehicleJson(const VehicleScore& v, bool with_id) {
  std::ostringstream o;
  o << "{";
  if (with_id) o << "\"id\": " << v.id << ", ";
  o << "\"samples\": " << v.samples
    << ", \"mean_position_error_m\": " << JsonNumber(v.mean_position_error_m)
    << ", \"max_position_error_m\": " << JsonNumber(v.max_position_error_m)
    << ", \"rms_position_error_m\": " << JsonNumber(v.rms_position_error_m)
    << ", \"mean_velocity_error_mps\": " << JsonNumber(v.mean_velocity_error_mps)
    << ", \"max_velocity_error_mps\": " << JsonNumber(v.max_velocity_error_mps)
    << ", \"max_speed_mps\": " << JsonNumber(v.max_speed_mps)
    << ", \"saturation_share\": " << JsonNumber(v.saturation_share)
    << ", \"armed_commands\": " << v.armed_commands << ", \"contacts\": " << v.contacts
    << ", \"duration_s\": " << JsonNumber(v.duration_s);
  if (with_id) {
    const VehicleTimeline& t = v.timeline;
    o << ", \"flagged\": " << (t.flagged() ? "true" : "false")
      << ", \"agent_lost_s\": " << JsonNumber(t.agent_lost_s)
      << ", \"agent_back_s\": " << JsonNumber(t.agent_back_s)
      << ", \"watchdog_hold_s\": " << JsonNumber(t.watchdog_hold_s)
      << ", \"watchdog_stop_s\": " << JsonNumber(t.watchdog_stop_s)
      << ", \"latched_s\": " << JsonNumber(t.latched_s)
      << ", \"latched_reason\": " << common::JsonQuoted(t.latched_reason)
      << ", \"lost_samples\": " << t.lost_samples << ", \"rejections\": {";
    bool first = true;
    for (const auto& [counter, n] : t.rejections) {
      o << (first ? "" : ", ") << common::JsonQuoted(counter) << ": " << n;
      first = false;
    }
    o << "}, \"recovery\": " << RecoveryJson(v.recovery);
  }
  o << "}";
  return o.str();
}

std::string JsonList(const std::vector<std::string>& items) {
  std::string out = "[";
  for (std::size_t i = 0; i < items.size(); ++i) out += (i ? ", " : "") + common::JsonQuoted(items[i]);
  return out + "]";
}

}  // namespace

SimSummary ReadSimSummary(const std::string& path) {
  const Json doc = ReadJsonObject(path);
  SimSummary r;
  ReadString(doc, "mode", r.mode);
  ReadString(doc, "world", r.world);
  ReadNumber(doc, "seed", r.seed);
  ReadNumber(doc, "ticks", r.ticks);
  ReadNumber(doc, "sim_time_s", r.sim_time_s);
  ReadNumber(doc, "wall_time_s", r.wall_time_s);
  ReadNumber(doc, "real_time_factor", r.real_time_factor);
  ReadNumber(doc, "missed_ticks", r.missed_ticks);
  ReadNumber(doc, "contacts", r.contacts);
  ReadString(doc, "truth_digest", r.truth_digest);
  if (const Json* b = doc.Get("interrupted"); b != nullptr && b->kind == Json::Kind::kBool)
    r.interrupted = b->boolean;
  if (const Json* vs = doc.Get("vehicles"); vs != nullptr && vs->kind == Json::Kind::kArray) {
    for (const Json& v : vs->items) {
      if (v.kind != Json::Kind::kObject) continue;
      SimSummary::Vehicle sv;
      std::int64_t id = 0;
      ReadNumber(v, "id", id);
      sv.id = static_cast<std::uint16_t>(id);
      ReadNumber(v, "contacts", sv.contacts);
      ReadNumber(v, "commands", sv.commands);
      ReadNumber(v, "missed_ticks", sv.missed_ticks);
      ReadNumber(v, "foreign_commands", sv.foreign_commands);
      ReadNumber(v, "foreign_statuses", sv.foreign_statuses);
      if (const Json* es = v.Get("events"); es != nullptr && es->kind == Json::Kind::kArray)
        for (const Json& e : es->items) {
          if (e.kind != Json::Kind::kObject) continue;
          SimSummary::Event event;
          ReadNumber(e, "t_s", event.t_s);
          ReadString(e, "what", event.what);
          sv.events.push_back(event);
        }
      r.vehicles.push_back(sv);
    }
  }
  return r;
}

namespace {

// One vehicle's expectations as LaunchJson writes them: absent keys unset.
// VehicleExpectations' keys as launch.json spells them, in the swarm
// file's order; one member pointer set per key.
struct ExpectationKey {
  const char* name;
  std::optional<double> VehicleExpectations::*real;
  std::optional<std::int64_t> VehicleExpectations::*whole;
};
constexpr ExpectationKey kExpectationKeys[] = {
    {"recovered_within_s", &VehicleExpectations::recovered_within_s, nullptr},
    {"max_excursion_m", &VehicleExpectations::max_excursion_m, nullptr},
    {"contacts_min", nullptr, &VehicleExpectations::contacts_min},
    {"contacts_max", nullptr, &VehicleExpectations::contacts_max},
    {"mean_error_m", &VehicleExpectations::mean_error_m, nullptr},
    {"tolerance_m", &VehicleExpectations::tolerance_m, nullptr},
    {"hold_s", &VehicleExpectations::hold_s, nullptr},
};

VehicleExpectations ReadExpectations(const Json& e) {
  VehicleExpectations x;
  std::int64_t id = 0;
  ReadNumber(e, "vehicle", id);
  x.vehicle = static_cast<std::uint16_t>(id);
  for (const ExpectationKey& k : kExpectationKeys) {
    const Json* v = e.Get(k.name);
    if (v == nullptr || v->kind != Json::Kind::kNumber) continue;
    if (k.real != nullptr) {
      double d = 0;
      ReadNumber(e, k.name, d);
      x.*k.real = d;
    } else {
      std::int64_t n = 0;
      ReadNumber(e, k.name, n);
      x.*k.whole = n;
    }
  }
  return x;
}

std::string ExpectationsJson(const VehicleExpectations& x) {
  std::ostringstream o;
  o << "{\"vehicle\": " << x.vehicle;
  for (const ExpectationKey& k : kExpectationKeys) {
    if (k.real != nullptr && x.*k.real) o << ", \"" << k.name << "\": " << JsonNumber(*(x.*k.real));
    if (k.whole != nullptr && x.*k.whole) o << ", \"" << k.name << "\": " << *(x.*k.whole);
  }
  o << "}";
  return o.str();
}

}  // namespace

LaunchRecord ReadLaunchRecord(const std::string& path) {
  const Json doc = ReadJsonObject(path);
  LaunchRecord r;
  std::int64_t world = 0;
  ReadNumber(doc, "world_exit_code", world);
  r.world_exit_code = static_cast<int>(world);
  if (const Json* t = doc.Get("tolerance"); t != nullptr && t->kind == Json::Kind::kObject) {
    ReadNumber(*t, "missed_ticks_max", r.missed_ticks_max);
    ReadNumber(*t, "lost_samples_max", r.lost_samples_max);
    ReadNumber(*t, "recorder_restarts_max", r.recorder_restarts_max);
  }
  ReadString(doc, "swarm", r.swarm);
  if (const Json* es = doc.Get("expectations"); es != nullptr && es->kind == Json::Kind::kArray)
    for (const Json& e : es->items) {
      if (e.kind != Json::Kind::kObject) continue;
      r.expectations.push_back(ReadExpectations(e));
    }
  if (const Json* cs = doc.Get("children"); cs != nullptr && cs->kind == Json::Kind::kArray)
    for (const Json& c : cs->items) {
      if (c.kind != Json::Kind::kObject) continue;
      LaunchRecord::Child child;
      std::int64_t n = 0;
      ReadString(c, "name", child.name);
      ReadNumber(c, "restarts", n);
      child.restarts = static_cast<int>(n);
      n = 0;
      ReadNumber(c, "exit_code", n);
      child.exit_code = static_cast<int>(n);
      if (const Json* b = c.Get("ended_early"); b != nullptr && b->kind == Json::Kind::kBool)
        child.ended_early = b->boolean;
      r.children.push_back(child);
    }
  return r;
}

std::string LaunchJson(const LaunchRecord& launch) {
  std::ostringstream o;
  o << "{\n  \"swarm\": " << common::JsonQuoted(launch.swarm)
    << ",\n  \"world_exit_code\": " << launch.world_exit_code
    << ",\n  \"tolerance\": {\"missed_ticks_max\": " << launch.missed_ticks_max
    << ", \"lost_samples_max\": " << launch.lost_samples_max
    << ", \"recorder_restarts_max\": " << launch.recorder_restarts_max
    << "},\n  \"expectations\": [";
  for (std::size_t i = 0; i < launch.expectations.size(); ++i)
    o << (i ? "," : "") << "\n    " << ExpectationsJson(launch.expectations[i]);
  o << (launch.expectations.empty() ? "" : "\n  ") << "],\n  \"children\": [";
  for (std::size_t i = 0; i < launch.children.size(); ++i) {
    const LaunchRecord::Child& c = launch.children[i];
    o << (i ? "," : "") << "\n    {\"name\": " << common::JsonQuoted(c.name)
      << ", \"restarts\": " << c.restarts
      << ", \"ended_early\": " << (c.ended_early ? "true" : "false")
      << ", \"exit_code\": " << c.exit_code << "}";
  }
  o << (launch.children.empty() ? "" : "\n  ") << "]\n}\n";
  return o.str();
}

namespace {

// The run in two lines: vehicles, time scored, the world's summary.
void AppendRunHeader(std::ostringstream& o, const RunScore& score) {
  o << "sblimp-report: " << score.vehicles.size() << " vehicle" << (score.vehicles.size() == 1 ? "" : "s")
    << ", " << Fixed(score.sim_time_s, 2) << " s of ground truth, first " << Fixed(score.settle_s, 1)
    << " s skipped\n";
  if (score.sim) {
    const SimSummary& s = *score.sim;
    o << "  sim: " << (s.mode.empty() ? "?" : s.mode) << (s.world.empty() ? "" : ", world " + s.world)
      << ", seed " << s.seed << ", " << s.ticks << " ticks, " << Fixed(s.sim_time_s, 2) << " s sim in "
      << Fixed(s.wall_time_s, 2) << " s wall (" << Fixed(s.real_time_factor, 2)
      << "x real time), missed ticks " << s.missed_ticks << ", contacts " << s.contacts
      << "\n  ground truth digest " << (s.truth_digest.empty() ? "-" : s.truth_digest) << "\n";
  }
}

// One word for the worst thing that happened to the vehicle (the
// timeline table has the times): a lost or stopped blimp's errors cover
// only the time its agent flew it.
std::string Flag(const VehicleTimeline& t) {
  if (!std::isnan(t.watchdog_stop_s)) return "STOPPED";
  if (!std::isnan(t.latched_s)) return "LATCHED";
  if (!std::isnan(t.agent_lost_s)) return std::isnan(t.agent_back_s) ? "LOST" : "back";
  if (!std::isnan(t.watchdog_hold_s)) return "held";
  if (t.lost_samples > 0) return "gaps";
  return "ok";
}

// The score table: one row per vehicle, and totals when there are several.
void AppendScoreTable(std::ostringstream& o, const RunScore& score) {
  struct Col {
    const char* top;
    const char* bottom;
    int width;
  };
  const std::vector<Col> cols = {
      {"vehicle", "", 7},          {"samples", "", 8},        {"pos err", "mean [m]", 9},
      {"pos err", "rms [m]", 9},   {"pos err", "max [m]", 9}, {"vel err", "mean [m/s]", 10},
      {"vel err", "max [m/s]", 10}, {"speed", "max [m/s]", 10}, {"saturated", "[%]", 9},
      {"contacts", "", 8},          {"scored", "[s]", 8},      {"flag", "", 7}};
  auto header = [&](bool top) {
    for (std::size_t i = 0; i < cols.size(); ++i)
      o << (i ? "  " : "") << std::setw(cols[i].width) << (top ? cols[i].top : cols[i].bottom);
    o << "\n";
  };
  header(true);
  header(false);
  auto row = [&](const std::string& name, const VehicleScore& v, bool is_total) {
    const std::vector<std::string> cells = {
        name,
        std::to_string(v.samples),
        Fixed(v.mean_position_error_m, 4),
        Fixed(v.rms_position_error_m, 4),
        Fixed(v.max_position_error_m, 4),
        Fixed(v.mean_velocity_error_mps, 4),
        Fixed(v.max_velocity_error_mps, 4),
        Fixed(v.max_speed_mps, 3),
        Fixed(v.saturation_share * 100.0, 2),
        std::to_string(v.contacts),
        Fixed(v.duration_s, 2),
        is_total ? "" : Flag(v.timeline)};
    for (std::size_t i = 0; i < cols.size(); ++i)
      o << (i ? "  " : "") << std::setw(cols[i].width) << cells[i];
    o << "\n";
  };
  for (const VehicleScore& v : score.vehicles) row(std::to_string(v.id), v, false);
  if (score.vehicles.size() > 1) {
    int width = 0;
    for (const Col& c : cols) width += c.width + 2;
    o << std::string(static_cast<std::size_t>(width - 2), '-') << "\n";
    row("all", Totals(score), true);
  }
  if (score.vehicles.empty()) o << "  (no vehicle in the recording)\n";
}

// When something happened to a vehicle: the times of each event.
void AppendTimelines(std::ostringstream& o, const RunScore& score) {
  bool any_flag = false;
  for (const VehicleScore& v : score.vehicles) any_flag = any_flag || v.timeline.flagged();
  if (any_flag) {
    o << "\nvehicle  agent lost  back [s]  watchdog hold  watchdog stop  latched [s]  lost samples\n"
         "               [s]                      [s]            [s]\n";
    for (const VehicleScore& v : score.vehicles) {
      const VehicleTimeline& t = v.timeline;
      if (!t.flagged()) continue;
      char line[256];
      std::snprintf(line, sizeof line, "%7u  %10s  %8s  %13s  %13s  %11s  %12lld%s%s\n", v.id,
                    Fixed(t.agent_lost_s, 2).c_str(), Fixed(t.agent_back_s, 2).c_str(),
                    Fixed(t.watchdog_hold_s, 2).c_str(), Fixed(t.watchdog_stop_s, 2).c_str(),
                    Fixed(t.latched_s, 2).c_str(), static_cast<long long>(t.lost_samples),
                    t.latched_reason.empty() ? "" : "  latched: ", t.latched_reason.c_str());
      o << line;
    }
  }
}

// Refused inputs, recording gaps, recorder outages.
void AppendLosses(std::ostringstream& o, const RunScore& score) {
  bool any_refusal = false;
  for (const VehicleScore& v : score.vehicles) any_refusal = any_refusal || !v.timeline.rejections.empty();
  if (any_refusal) {
    o << "\ninputs refused at the agents' seams (VehicleStatus.rejections):\n";
    for (const VehicleScore& v : score.vehicles) {
      if (v.timeline.rejections.empty()) continue;
      o << "  vehicle " << v.id << ":";
      for (const auto& [counter, n] : v.timeline.rejections) o << " " << counter << " " << n;
      o << "\n";
    }
  }
  if (!score.gaps.empty()) {
    o << "\nsamples missing from the recording (Header.seq gaps):\n";
    for (const GapCount& g : score.gaps)
      o << "  " << std::setw(18) << std::left << g.topic << std::right << " vehicle "
        << (g.vehicle < 0 ? std::string("-") : std::to_string(g.vehicle)) << ": " << g.lost
        << (g.best_effort ? " (best effort)" : "") << "\n";
  }
  if (score.outages > 0)
    o << "\nrecorder restarted " << score.outages << " time" << (score.outages == 1 ? "" : "s")
      << ": " << Fixed(score.outage_s, 2) << " s of wall time not recorded\n";
}

// [rows] More contacts than this are left to summary.json.
constexpr std::size_t kMaxContactRows = 40;

// Each contact, and the recovery episodes they make (recovery.h).
void AppendRecovery(std::ostringstream& o, const RunScore& score) {
  std::size_t contacts = 0;
  for (const VehicleScore& v : score.vehicles) contacts += v.recovery.contacts.size();
  if (contacts == 0) return;
  o << "\ncontacts (ContactEvent):\n"
       "vehicle     t [s]  part     with               impulse [N s]  normal speed [m/s]  episode\n";
  std::size_t shown = 0;
  for (const VehicleScore& v : score.vehicles)
    for (const ContactRecord& c : v.recovery.contacts) {
      if (shown++ >= kMaxContactRows) continue;
      const std::string with =
          c.other_kind + (c.other_kind == "ground" || c.other_id < 0 ? "" : " " + std::to_string(c.other_id));
      char line[256];
      std::snprintf(line, sizeof line, "%7u  %8s  %-7s  %-17s  %13s  %18s  %7d\n", v.id,
                    Fixed(c.t_s, 2).c_str(), c.part.c_str(), with.c_str(), Fixed(c.impulse_Ns, 5).c_str(), Fixed(c.normal_speed_mps, 3).c_str(),
                    c.episode);
      o << line;
    }
  if (shown > kMaxContactRows)
    o << "  ... " << shown - kMaxContactRows << " more in summary.json\n";
  o << "\nrecovery (back within tolerance of the reference, and staying there for the hold):\n"
       "vehicle  episode  contacts  first [s]  last [s]  excursion [m]  at [s]  tolerance [m]  hold [s]"
       "  recovered at [s]  recovery [s]\n";
  for (const VehicleScore& v : score.vehicles)
    for (std::size_t k = 0; k < v.recovery.episodes.size(); ++k) {
      const RecoveryEpisode& e = v.recovery.episodes[k];
      char line[512];
      std::snprintf(line, sizeof line, "%7u  %7zu  %8d  %9s  %8s  %13s  %6s  %13s  %8s  %16s  %12s\n", v.id,
                    k + 1, e.contacts, Fixed(e.first_contact_s, 2).c_str(), Fixed(e.last_contact_s, 2).c_str(),
                    Fixed(e.max_excursion_m, 4).c_str(), Fixed(e.max_excursion_at_s, 2).c_str(),
                    Fixed(v.recovery.options.tolerance_m, 3).c_str(), Fixed(v.recovery.options.hold_s, 1).c_str(),
                    e.recovered ? Fixed(e.recovered_at_s, 2).c_str() : "never",
                    e.recovered ? Fixed(e.recovery_s, 2).c_str() : "-");
      o << line;
      if (!e.recovered) o << "                  never: " << e.unrecovered_why << "\n";
    }
}

// The swarm file's expectations, one line each.
void AppendExpectations(std::ostringstream& o, const RunScore& score) {
  if (score.expectations.empty()) return;
  std::size_t failed = 0;
  for (const ExpectationResult& r : score.expectations) failed += r.passed ? 0 : 1;
  o << "\nexpectations (swarm file): " << score.expectations.size() - failed << " of "
    << score.expectations.size() << " met\n";
  for (const ExpectationResult& r : score.expectations) {
    o << r.Line() << "\n";
  }
}

}  // namespace

std::string SummaryTable(const RunScore& score) {
  std::ostringstream o;
  AppendRunHeader(o, score);
  o << "\n";
  AppendScoreTable(o, score);
  AppendTimelines(o, score);
  AppendLosses(o, score);
  AppendRecovery(o, score);
  AppendExpectations(o, score);
  return o.str();
}

std::string SummaryJson(const RunScore& score) {
  std::ostringstream o;
  o << "{\n  \"verdict\": {\"clean\": " << (score.verdict.clean ? "true" : "false")
    << ", \"reasons\": " << JsonList(score.verdict.reasons)
    << ", \"notes\": " << JsonList(score.verdict.notes) << "},\n  \"gaps\": [";
  for (std::size_t i = 0; i < score.gaps.size(); ++i) {
    const GapCount& g = score.gaps[i];
    o << (i ? ", " : "") << "{\"topic\": " << common::JsonQuoted(g.topic) << ", \"vehicle\": "
      << (g.vehicle < 0 ? std::string("null") : std::to_string(g.vehicle)) << ", \"lost\": " << g.lost
      << ", \"best_effort\": " << (g.best_effort ? "true" : "false") << "}";
  }
  o << "],\n  \"recorder_outages\": " << score.outages
    << ",\n  \"recorder_outage_s\": " << JsonNumber(score.outage_s);
  o << ",\n  \"settle_s\": " << JsonNumber(score.settle_s)
    << ",\n  \"sim_time_s\": " << JsonNumber(score.sim_time_s) << ",\n  \"vehicles\": [";
  for (std::size_t i = 0; i < score.vehicles.size(); ++i)
    o << (i ? "," : "") << "\n    " << VehicleJson(score.vehicles[i], true);
  o << (score.vehicles.empty() ? "" : "\n  ") << "],\n  \"totals\": " << VehicleJson(Totals(score), false)
    << ",\n  \"expectations\": [";
  for (std::size_t i = 0; i < score.expectations.size(); ++i) {
    const ExpectationResult& r = score.expectations[i];
    o << (i ? "," : "") << "\n    {\"vehicle\": " << r.vehicle << ", \"key\": " << common::JsonQuoted(r.key)
      << ", \"expected\": " << common::JsonQuoted(r.expected)
      << ", \"measured\": " << common::JsonQuoted(r.measured)
      << ", \"passed\": " << (r.passed ? "true" : "false") << ", \"why\": " << common::JsonQuoted(r.why)
      << "}";
  }
  o << (score.expectations.empty() ? "" : "\n  ") << "],\n  \"sim\": ";
  if (!score.sim) {
    o << "null";
  } else {
    const SimSummary& s = *score.sim;
    o << "{\"mode\": " << common::JsonQuoted(s.mode)
      << ", \"world\": " << common::JsonQuoted(s.world) << ", \"seed\": " << s.seed
      << ", \"ticks\": " << s.ticks << ", \"sim_time_s\": " << JsonNumber(s.sim_time_s)
      << ", \"wall_time_s\": " << JsonNumber(s.wall_time_s)
      << ", \"real_time_factor\": " << JsonNumber(s.real_time_factor)
      << ", \"missed_ticks\": " << s.missed_ticks << ", \"contacts\": " << s.contacts
      << ", \"truth_digest\": " << common::JsonQuoted(s.truth_digest) << ", \"vehicles\": [";
    for (std::size_t i = 0; i < s.vehicles.size(); ++i) {
      const SimSummary::Vehicle& v = s.vehicles[i];
      o << (i ? ", " : "") << "{\"id\": " << v.id << ", \"contacts\": " << v.contacts
        << ", \"commands\": " << v.commands << ", \"missed_ticks\": " << v.missed_ticks << "}";
    }
    o << "]}";
  }
  o << "\n}\n";
  return o.str();
}

}  // namespace sblimp::report
