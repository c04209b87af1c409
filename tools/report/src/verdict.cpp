// JudgeRun: each vehicle's timeline (agent, watchdog, supervisor, lost
// samples) and the run's verdict, from the recording, the world's summary
// and the launcher's record.

#include <cmath>
#include <cstdio>
#include <map>
#include <set>
#include <string>

#include "detail/sql.h"
#include "sblimp.h"
#include "sblimp/dds/topics.h"
#include "sblimp/record/sample_fields.h"
#include "sblimp/report/report.h"

namespace sblimp::report {
namespace {

// How far the recorded ground truth may end before the world's run [s]:
// the world's last tick and its final publish.
constexpr double kCoverageSlack_s = 0.1;

// Sensor-profile topics (TopicTraits<T>::kUse): best effort in real time,
// so a loss there is named, not a failure.
bool IsSensorTopic(const std::string& topic) {
  static const std::set<std::string> kSensor = [] {
    std::set<std::string> names;
    record::ForEachTopicType([&](auto tag) {
      using T = typename decltype(tag)::type;
      if (dds::TopicTraits<T>::kUse == dds::QosUse::kSensor) names.insert(record::TableName<T>());
    });
    return names;
  }();
  return kSensor.count(topic) > 0;
}

std::string Seconds(double t_s) {
  char b[32];
  std::snprintf(b, sizeof b, "%.2f s", t_s);
  return b;
}

void FillFromEvents(const SimSummary::Vehicle& sv, VehicleTimeline* t) {
  bool ready = false;
  for (const SimSummary::Event& e : sv.events) {
    if (e.what == "agent ready" || e.what == "new agent") {
      if (!std::isnan(t->agent_lost_s) && std::isnan(t->agent_back_s)) t->agent_back_s = e.t_s;
      ready = true;
    } else if (e.what == "agent gone" || e.what == "agent not ready") {
      if (ready && std::isnan(t->agent_lost_s)) t->agent_lost_s = e.t_s;
      ready = false;
    } else if (e.what == "watchdog level_hover") {
      if (std::isnan(t->watchdog_hold_s)) t->watchdog_hold_s = e.t_s;
    } else if (e.what == "watchdog locked") {
      if (std::isnan(t->watchdog_stop_s)) t->watchdog_stop_s = e.t_s;
    }
  }
}

void LoadGaps(const record::RecordDb& db, bool realtime, RunScore* score) {
  if (!detail::HasTable(db, "gaps")) return;
  detail::Query q(db,
                  "SELECT topic, vehicle_id, SUM(got_seq - expected_seq) FROM gaps "
                  "GROUP BY topic, vehicle_id ORDER BY topic, vehicle_id");
  while (q.Step()) {
    GapCount g;
    const unsigned char* topic = sqlite3_column_text(q.stmt(), 0);
    g.topic = topic != nullptr ? reinterpret_cast<const char*>(topic) : "?";
    g.vehicle = q.IsNull(1) ? -1 : q.Int64(1);
    g.lost = q.Int64(2);
    g.best_effort = realtime && IsSensorTopic(g.topic);
    score->gaps.push_back(g);
  }
}

void LoadOutages(const record::RecordDb& db, RunScore* score) {
  if (!detail::HasTable(db, "outages")) return;
  detail::Query q(db, "SELECT start_ns, end_ns FROM outages");
  while (q.Step()) {
    ++score->outages;
    if (!q.IsNull(0)) score->outage_s += static_cast<double>(q.Int64(1) - q.Int64(0)) * 1e-9;
  }
}

// The first time the agent's supervisor latched the motors off, and why.
void LoadLatch(const record::RecordDb& db, std::uint16_t id, std::int64_t origin_ns,
               VehicleTimeline* t) {
  if (!detail::HasTable(db, "VehicleStatus")) return;
  detail::Query q(db,
                  "SELECT stamp_ns, reason FROM VehicleStatus WHERE vehicle_id = ? AND state = ? "
                  "ORDER BY stamp_ns LIMIT 1");
  q.Bind(1, id);
  q.Bind(2, static_cast<std::int64_t>(sblimp_SUPERVISOR_STATE_MOTORS_OFF_LATCHED));
  if (!q.Step()) return;
  t->latched_s = static_cast<double>(q.Int64(0) - origin_ns) * 1e-9;
  const unsigned char* reason = sqlite3_column_text(q.stmt(), 1);
  if (reason != nullptr) t->latched_reason = reinterpret_cast<const char*>(reason);
}

// The largest value of each of the vehicle's RejectionCounters (they only
// grow while one agent runs), the ones above 0.
void LoadRejections(const record::RecordDb& db, std::uint16_t id, VehicleTimeline* t) {
  if (!detail::HasTable(db, "VehicleStatus")) return;
  static const char* const kCounters[] = {
      "non_finite_input", "stale_input",   "out_of_range", "unknown_vehicle",
      "wrong_tick",       "sequence_gap",  "tracking_invalid", "foreign_writer",
      "out_of_window",    "out_of_order",  "duplicate",    "missions_rejected"};
  for (const char* name : kCounters) {
    const std::string column = std::string("rejections_") + name;
    if (!detail::HasColumn(db, "VehicleStatus", column)) continue;
    detail::Query q(db, "SELECT MAX(" + column + ") FROM VehicleStatus WHERE vehicle_id = ?");
    q.Bind(1, id);
    if (q.Step() && !q.IsNull(0) && q.Int64(0) > 0) t->rejections[name] = q.Int64(0);
  }
}

}  // namespace

std::string DiedReason(const LaunchRecord::Child& child) {
  return child.name + " died during the run (code " + std::to_string(child.exit_code) +
         ") and was not restarted";
}

bool VehicleTimeline::flagged() const {
  return !std::isnan(agent_lost_s) || !std::isnan(watchdog_hold_s) ||
         !std::isnan(watchdog_stop_s) || !std::isnan(latched_s) || lost_samples > 0;
}

std::string Verdict::Line() const {
  std::string line = clean ? "verdict: clean" : "verdict: FAILED: ";
  for (std::size_t i = 0; i < reasons.size(); ++i) line += (i ? "; " : "") + reasons[i];
  if (!notes.empty()) {
    line += clean ? " (noted: " : " (also noted: ";
    for (std::size_t i = 0; i < notes.size(); ++i) line += (i ? "; " : "") + notes[i];
    line += ")";
  }
  return line;
}

namespace {

// Adds to a verdict: a reason (fails the run) or a note.
struct Judge {
  Verdict& verdict;
  void fail(const std::string& why) const { verdict.reasons.push_back(why); }
  void note(const std::string& what) const { verdict.notes.push_back(what); }
  // A failure beyond its tolerance, a note within it.
  void judge(bool beyond, const std::string& what) const { beyond ? fail(what) : note(what); }
};

// The processes and the world's ticks.
void JudgeProcesses(const SimSummary* sim, const LaunchRecord* launch, const Judge& j) {
  if (launch != nullptr) {
    if (launch->world_exit_code != 0)
      j.fail("the world ended with code " + std::to_string(launch->world_exit_code));
    for (const LaunchRecord::Child& c : launch->children) {
      if (c.ended_early)
        j.fail(DiedReason(c));
      else if (c.restarts > 0 && c.name != "record")
        j.note(c.name + " restarted " + std::to_string(c.restarts) + "x");
    }
    if (sim == nullptr) j.fail("no sim_summary.json: the world did not finish its run");
  }
  if (sim != nullptr && sim->interrupted) j.fail("interrupted before its duration");

  if (sim != nullptr && sim->mode == "lockstep" && sim->missed_ticks > 0) {
    const std::int64_t allowed = launch != nullptr ? launch->missed_ticks_max : 0;
    const std::string what = std::to_string(sim->missed_ticks) + " missed lockstep tick" +
                             (sim->missed_ticks == 1 ? "" : "s") + " (tolerated " +
                             std::to_string(allowed) + ")";
    j.judge(sim->missed_ticks > allowed, what);
  }
}

// What the recording lost: samples, recorder outages, its end.
void JudgeRecording(const record::RecordDb& db, const SimSummary* sim, const LaunchRecord* launch,
                    RunScore* score, const Judge& j) {
  const bool realtime = sim != nullptr && sim->mode != "lockstep";
  LoadGaps(db, realtime, score);
  LoadOutages(db, score);
  std::int64_t lost = 0, lost_best_effort = 0;
  std::map<std::string, std::int64_t> lost_per_topic;
  for (const GapCount& g : score->gaps) {
    (g.best_effort ? lost_best_effort : lost) += g.lost;
    if (!g.best_effort) lost_per_topic[g.topic] += g.lost;
  }
  if (lost > 0) {
    std::string what = std::to_string(lost) + " sample" + (lost == 1 ? "" : "s") +
                       " lost from the recording (";
    bool first = true;
    for (const auto& [topic, n] : lost_per_topic) {
      what += (first ? "" : ", ") + topic + " " + std::to_string(n);
      first = false;
    }
    const std::int64_t allowed = launch != nullptr ? launch->lost_samples_max : 0;
    what += "; tolerated " + std::to_string(allowed) + ")";
    j.judge(lost > allowed, what);
  }
  if (lost_best_effort > 0)
    j.note(std::to_string(lost_best_effort) + " best-effort sensor samples lost (real time)");
  if (score->outages > 0) {
    const std::int64_t allowed = launch != nullptr ? launch->recorder_restarts_max : 0;
    const std::string what = "the recorder restarted " + std::to_string(score->outages) +
                             "x: " + Seconds(score->outage_s) + " not recorded (tolerated " +
                             std::to_string(allowed) + ")";
    j.judge(score->outages > allowed, what);
  }
  if (sim != nullptr && score->sim_time_s < sim->sim_time_s - kCoverageSlack_s)
    j.fail("the recording ends at " + Seconds(score->sim_time_s) + " of the world's " +
           Seconds(sim->sim_time_s));
}

// One vehicle's timeline (from the world's events and the recording), and
// what it says of the run.
void JudgeVehicle(const record::RecordDb& db, const SimSummary::Vehicle* in_sim, bool have_sim,
                  std::int64_t origin_ns, const RunScore& score, VehicleScore& v, const Judge& j) {
  VehicleTimeline& t = v.timeline;
  if (in_sim != nullptr) {
    FillFromEvents(*in_sim, &t);
    if (in_sim->foreign_commands > 0)
      t.rejections["world_foreign_commands"] = in_sim->foreign_commands;
    if (in_sim->foreign_statuses > 0)
      t.rejections["world_foreign_statuses"] = in_sim->foreign_statuses;
  }
  LoadLatch(db, v.id, origin_ns, &t);
  LoadRejections(db, v.id, &t);
  for (const GapCount& g : score.gaps)
    if (g.vehicle == v.id) t.lost_samples += g.lost;
  const std::string name = "vehicle " + std::to_string(v.id);
  if (!std::isnan(t.watchdog_stop_s))
    j.fail(name + ": the world's watchdog stopped its rotors at " + Seconds(t.watchdog_stop_s) +
           (std::isnan(t.agent_lost_s) ? "" : " (agent lost at " + Seconds(t.agent_lost_s) + ")"));
  else if (!std::isnan(t.watchdog_hold_s))
    j.note(name + ": the world's watchdog held level hover from " + Seconds(t.watchdog_hold_s));
  if (!std::isnan(t.latched_s))
    j.fail(name + ": its supervisor latched the motors off at " + Seconds(t.latched_s) +
           (t.latched_reason.empty() ? "" : " (" + t.latched_reason + ")"));
  if (!std::isnan(t.agent_lost_s) && std::isnan(t.agent_back_s))
    j.fail(name + ": its agent was lost at " + Seconds(t.agent_lost_s) + " and never came back");
  // Refusals cost nothing by themselves (a refused input never latches
  // anything): named, and a reason only through what they caused above.
  if (!t.rejections.empty()) {
    std::string what = name + ": inputs refused (agent and world)";
    bool first = true;
    for (const auto& [counter, n] : t.rejections) {
      what += (first ? " " : ", ") + std::to_string(n) + " " + counter;
      first = false;
    }
    j.note(what);
  }
  if (have_sim && v.samples == 0 && score.sim_time_s > score.settle_s && in_sim != nullptr)
    j.fail(name + ": never flown by its agent (no reference recorded)");
}

}  // namespace

void JudgeRun(const record::RecordDb& db, RunScore* score) {
  Verdict& verdict = score->verdict;
  verdict = Verdict{};
  const Judge j{verdict};
  const SimSummary* sim = score->sim ? &*score->sim : nullptr;
  const LaunchRecord* launch = score->launch ? &*score->launch : nullptr;
  const std::int64_t origin_ns = detail::TimeOrigin(db);

  JudgeProcesses(sim, launch, j);
  JudgeRecording(db, sim, launch, score, j);

  std::map<std::uint16_t, const SimSummary::Vehicle*> in_sim;
  if (sim != nullptr)
    for (const SimSummary::Vehicle& v : sim->vehicles) in_sim[v.id] = &v;
  std::set<std::uint16_t> scored;
  for (VehicleScore& v : score->vehicles) {
    scored.insert(v.id);
    const auto it = in_sim.find(v.id);
    JudgeVehicle(db, it != in_sim.end() ? it->second : nullptr, sim != nullptr, origin_ns, *score,
                 v, j);
  }
  for (const auto& [id, sv] : in_sim)
    if (scored.count(id) == 0) j.fail("vehicle " + std::to_string(id) + ": not in the recording");

  // What the swarm file said the run must show: each failure its own reason.
  score->expectations.clear();
  if (launch != nullptr) score->expectations = CheckExpectations(*score, launch->expectations);
  for (const ExpectationResult& r : score->expectations)
    if (!r.passed) j.fail(r.Reason());

  verdict.clean = verdict.reasons.empty();
}

}  // namespace sblimp::report
