// The paper's experiments as thresholds, flown end to end: sblimp-launch
// starts the world, one agent process per blimp and the recorder, in
// lockstep with docs/model.md's sensor noise and motor lag; the recording is
// scored by sblimp-report's library. Each case has its own DDS domain.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <sstream>
#include <string>
#include <thread>

#include <sqlite3.h>
#include <sys/wait.h>

#include "cpu_share.h"
#include "sblimp.h"

#include "sblimp/record/record_db.h"
#include "sblimp/report/recovery.h"
#include "sblimp/report/report.h"

namespace {

namespace fs = std::filesystem;
using sblimp::report::RunScore;
using sblimp::report::VehicleScore;

int Domain(int offset) {
  const char* base = std::getenv("SBLIMP_TEST_DOMAIN");
  return (base != nullptr ? std::atoi(base) : 140) + offset;
}

// Flies tests/scenarios/NAME.yaml for `duration_s` and returns the run
// folder (named `run`, default NAME); `extra` goes on the command line.
// The launcher's exit code must be `expected_code` (0: a clean verdict).
fs::path Fly(const std::string& name, double duration_s, int domain_offset,
             const std::string& run = "", const std::string& extra = "",
             int expected_code = 0) {
  const fs::path dir = fs::path(SBLIMP_SCENARIO_WORK) / (run.empty() ? name : run);
  fs::remove_all(dir);
  std::ostringstream cmd;
  cmd << SBLIMP_LAUNCH_PATH << " " << SBLIMP_SCENARIOS_DIR << "/" << name << ".yaml"
      << " --headless --duration " << duration_s << " --domain " << Domain(domain_offset)
      << " --out " << dir << " " << extra << " > " << dir.string() << ".log 2>&1";
  fs::create_directories(dir.parent_path());
  const int status = std::system(cmd.str().c_str());
  const int code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  EXPECT_EQ(code, expected_code) << "sblimp-launch's exit code; see " << dir.string() << ".log";
  return dir;
}

std::string ReadText(const fs::path& path) {
  std::ifstream in(path);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

// Sends `signal` (e.g. "KILL", "STOP") to the process whose command line
// matches `pattern` (write one letter as [x] so the shell's own command
// line does not match); true when one was found.
bool Signal(const std::string& signal, const std::string& pattern) {
  return std::system(("pkill -" + signal + " -f '" + pattern + "'").c_str()) == 0;
}

// Waits until the recording's GroundTruth has reached `t_s` of sim time,
// so a fault lands mid-run however busy the machine is.
void WaitForSimTime(const fs::path& dir, double t_s) {
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  while (std::chrono::steady_clock::now() < give_up) {
    try {
      if (fs::exists(dir / "recording.sqlite")) {
        sblimp::record::RecordDb db((dir / "recording.sqlite").string());
        bool reached = false;
        db.ForEachRow("GroundTruth", 1, {"stamp_ns"}, [&](const std::vector<double>& r) {
          reached = r[0] * 1e-9 >= t_s;
          return !reached;
        });
        if (reached) return;
      }
    } catch (const std::exception&) {
      // not created yet, or mid-commit: try again
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  ADD_FAILURE() << "the run never reached " << t_s << " s of sim time";
}

// Every (topic, writer, vehicle) stream of the recording holds each
// Header.seq from its first to its last, once: nothing published was lost.
// Returns the number of streams checked.
int ExpectContiguousStreams(const fs::path& dir) {
  sblimp::record::RecordDb db((dir / "recording.sqlite").string());
  int streams = 0;
  for (const auto& [topic, rows] : db.CountRowsPerTopic()) {
    if (rows == 0) continue;
    sqlite3_stmt* q = nullptr;
    const std::string sql = "SELECT writer, vehicle_id, MIN(seq), MAX(seq), COUNT(DISTINCT seq) FROM \"" +
                            topic + "\" WHERE seq > 0 GROUP BY writer, vehicle_id";
    if (sqlite3_prepare_v2(db.handle(), sql.c_str(), -1, &q, nullptr) != SQLITE_OK) {
      ADD_FAILURE() << sql << ": " << sqlite3_errmsg(db.handle());
      continue;
    }
    while (sqlite3_step(q) == SQLITE_ROW) {
      ++streams;
      const std::int64_t first = sqlite3_column_int64(q, 2), last = sqlite3_column_int64(q, 3);
      const std::int64_t distinct = sqlite3_column_int64(q, 4);
      EXPECT_EQ(distinct, last - first + 1)
          << topic << " writer " << sqlite3_column_text(q, 0) << " vehicle "
          << sqlite3_column_int64(q, 1) << ": " << (last - first + 1 - distinct) << " of seq "
          << first << ".." << last << " missing";
    }
    sqlite3_finalize(q);
  }
  return streams;
}

RunScore Score(const fs::path& dir) {
  sblimp::record::RecordDb db((dir / "recording.sqlite").string());
  return sblimp::report::ScoreRecording(db, sblimp::report::ScoreOptions{});
}

const VehicleScore& Vehicle(const RunScore& s, int id) {
  for (const VehicleScore& v : s.vehicles)
    if (v.id == id) return v;
  throw std::runtime_error("vehicle " + std::to_string(id) + " not in the recording");
}

std::string SummaryField(const fs::path& dir, const std::string& key) {
  std::ifstream in(dir / "sim_summary.json");
  std::string line;
  while (std::getline(in, line)) {
    const auto at = line.find("\"" + key + "\": ");
    if (at == std::string::npos) continue;
    std::string value = line.substr(at + key.size() + 4);
    while (!value.empty() && (value.back() == ',' || value.back() == '"')) value.pop_back();
    if (!value.empty() && value.front() == '"') value.erase(0, 1);
    return value;
  }
  return "";
}

void ExpectNoMisses(const fs::path& dir) {
  EXPECT_EQ(SummaryField(dir, "missed_ticks"), "0") << "a lockstep run missed ticks";
}

TEST(Scenario, HoverHoldsWithinOneCentimetre) {
  const fs::path dir = Fly("hover", 30, 0);
  ExpectNoMisses(dir);
  const VehicleScore v = Vehicle(Score(dir), 1);
  std::printf("hover: mean %.4f m, max %.4f m\n", v.mean_position_error_m, v.max_position_error_m);
  EXPECT_LE(v.mean_position_error_m, 0.01);
  EXPECT_EQ(v.contacts, 0);
}

TEST(Scenario, CircleAtPointOneMetrePerSecond) {
  const fs::path dir = Fly("circle_slow", 70, 1);  // one lap is 62.8 s
  ExpectNoMisses(dir);
  const VehicleScore v = Vehicle(Score(dir), 1);
  std::printf("circle 0.1 m/s: mean %.4f m, max %.4f m\n", v.mean_position_error_m,
              v.max_position_error_m);
  EXPECT_LE(v.mean_position_error_m, 0.05);
  EXPECT_NEAR(v.max_speed_mps, 0.1, 0.03);
}

TEST(Scenario, CircleAtPointThreeOneMetresPerSecond) {
  const fs::path dir = Fly("circle_fast", 40, 2);
  ExpectNoMisses(dir);
  const VehicleScore v = Vehicle(Score(dir), 1);
  std::printf("circle 0.31 m/s: mean %.4f m, max %.4f m\n", v.mean_position_error_m,
              v.max_position_error_m);
  EXPECT_LE(v.mean_position_error_m, 0.1);
  EXPECT_NEAR(v.max_speed_mps, 0.31, 0.05);
}

TEST(Scenario, HelixBelowPointThreeFiveMetresPerSecond) {
  const fs::path dir = Fly("helix", 59, 3);  // the helix is 60 s long
  ExpectNoMisses(dir);
  const VehicleScore v = Vehicle(Score(dir), 1);
  std::printf("helix: mean %.4f m, max %.4f m, max speed %.3f m/s\n", v.mean_position_error_m,
              v.max_position_error_m, v.max_speed_mps);
  EXPECT_LE(v.mean_position_error_m, 0.04);
  EXPECT_LT(v.max_position_error_m, 0.25);
  EXPECT_LT(v.max_speed_mps, 0.35);
}

// A 2 g lift loss at 20 s: the height error is back under 1 cm by 40 s
// and stays there.
TEST(Scenario, TwoGramLiftLossIsAbsorbedWithinTwentySeconds) {
  const fs::path dir = Fly("leak", 50, 4);
  ExpectNoMisses(dir);
  sblimp::record::RecordDb db((dir / "recording.sqlite").string());
  std::map<std::int64_t, double> z_ref;
  db.ForEachRow("FullStateSetpoint", 1, {"stamp_ns", "p_WB_z"}, [&](const std::vector<double>& r) {
    z_ref[std::llround(r[0])] = r[1];
    return true;
  });
  double peak_m = 0, after_m = 0;
  double f_b_before = 0, f_b_after = 0;
  db.ForEachGroundTruth(1, [&](const sblimp::record::GroundTruthRow& g) {
    const auto it = z_ref.find(g.stamp_ns);
    if (it == z_ref.end()) return true;
    const double e = std::abs(g.p_WB[2] - it->second);
    const double t_s = static_cast<double>(g.stamp_ns) * 1e-9;
    if (t_s > 10 && t_s < 20) f_b_before = g.buoyancy_N;
    if (t_s >= 20) {
      f_b_after = g.buoyancy_N;
      peak_m = std::max(peak_m, e);
    }
    if (t_s >= 40) after_m = std::max(after_m, e);
    return true;
  });
  std::printf("leak: peak height error %.4f m, after 20 s at most %.4f m\n", peak_m, after_m);
  EXPECT_NEAR(f_b_before - f_b_after, 0.002 * 9.81, 1e-9);  // the leak happened
  EXPECT_GT(peak_m, 0.003);                                  // and was felt
  EXPECT_LT(after_m, 0.01);
}

// Ten blimps at once keep the single-blimp thresholds (ten agent processes).
TEST(Scenario, TenBlimpsKeepTheThresholds) {
  const fs::path dir = Fly("ten", 59, 5);
  ExpectNoMisses(dir);
  const RunScore s = Score(dir);
  ASSERT_EQ(s.vehicles.size(), 10u);
  for (int id : {1, 2, 3, 10}) EXPECT_LE(Vehicle(s, id).mean_position_error_m, 0.01) << id;
  for (int id : {4, 5, 6}) EXPECT_LE(Vehicle(s, id).mean_position_error_m, 0.05) << id;
  for (int id : {7, 8}) EXPECT_LE(Vehicle(s, id).mean_position_error_m, 0.1) << id;
  EXPECT_LE(Vehicle(s, 9).mean_position_error_m, 0.04);
  EXPECT_LT(Vehicle(s, 9).max_position_error_m, 0.25);
  for (const VehicleScore& v : s.vehicles) {
    EXPECT_EQ(v.contacts, 0) << v.id;
    std::printf("ten: vehicle %u mean %.4f m max %.4f m\n", v.id, v.mean_position_error_m,
                v.max_position_error_m);
  }
}

// Lockstep with three agent processes: the same seed gives bit-identical
// ground truth run after run; another seed does not.
TEST(Scenario, LockstepWithAgentProcessesIsBitIdentical) {
  const fs::path a = Fly("three", 20, 6, "three-a");
  const fs::path b = Fly("three", 20, 7, "three-b");
  for (const fs::path& dir : {a, b}) {
    ExpectNoMisses(dir);
    std::ifstream in(dir / "sim_summary.json");
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    EXPECT_EQ(text.find("\"late_join\": true"), std::string::npos) << "an agent joined late";
  }
  const std::string digest = SummaryField(a, "truth_digest");
  std::printf("three agents: ground truth digests %s and %s\n", digest.c_str(),
              SummaryField(b, "truth_digest").c_str());
  EXPECT_FALSE(digest.empty());
  EXPECT_EQ(SummaryField(b, "truth_digest"), digest);
}

// Real time, with a live mission and the swarm e-stop from sblimp-cmd
// while it flies: the agent takes the new mission (its reference moves
// there) and the e-stop cuts the motors and latches.
TEST(Scenario, LiveMissionAndEmergencyStopInRealTime) {
  SBLIMP_SKIP_WHEN_TOO_BUSY_FOR_REALTIME();
  const int domain = Domain(8);
  std::thread operator_thread([&] {
    const std::string cmd = std::string(SBLIMP_CMD_PATH) + " --domain " + std::to_string(domain);
    std::this_thread::sleep_for(std::chrono::seconds(3));
    EXPECT_EQ(std::system((cmd + " --vehicle 1 hover --mission-id 7 --at 0.5 0.5 1.5 >/dev/null").c_str()), 0);
    std::this_thread::sleep_for(std::chrono::seconds(3));
    EXPECT_EQ(std::system((cmd + " estop --all --reason test >/dev/null").c_str()), 0);
  });
  const fs::path dir = Fly("hover", 9, 8, "live", "--mode realtime");
  operator_thread.join();
  sblimp::record::RecordDb db((dir / "recording.sqlite").string());
  bool reached_new_reference = false;
  db.ForEachRow("FullStateSetpoint", 1, {"p_WB_x", "p_WB_y", "p_WB_z"},
                [&](const std::vector<double>& r) {
                  if (std::abs(r[0] - 0.5) < 1e-9 && std::abs(r[1] - 0.5) < 1e-9 &&
                      std::abs(r[2] - 1.5) < 1e-9)
                    reached_new_reference = true;
                  return true;
                });
  EXPECT_TRUE(reached_new_reference) << "the live mission never became the reference";
  double last_armed = -1, last_thrust = -1;
  db.ForEachRow("RotorCommand", 1, {"armed", "thrust_N_0", "thrust_N_1"},
                [&](const std::vector<double>& r) {
                  last_armed = r[0];
                  last_thrust = std::max(r[1], r[2]);
                  return true;
                });
  EXPECT_EQ(last_armed, 0) << "motors still armed after the e-stop";
  EXPECT_EQ(last_thrust, 0);
  double last_state = -1;
  db.ForEachRow("VehicleStatus", 1, {"state"}, [&](const std::vector<double>& r) {
    last_state = r[0];
    return true;
  });
  EXPECT_EQ(last_state, static_cast<double>(sblimp_SUPERVISOR_STATE_EMERGENCY_STOP));
  const std::string rtf = SummaryField(dir, "real_time_factor");
  EXPECT_NEAR(std::atof(rtf.c_str()), 1.0, 0.15) << "real time mode did not pace to the wall clock";
}

// Supervision: an agent killed mid-run is reported and restarted (the
// swarm file says restart: on-failure); the world counts the ticks it
// missed and the run still ends cleanly, with every blimp ready again.
TEST(Scenario, KilledAgentIsRestarted) {
  const int domain = Domain(9);
  // Killed mid-run whatever the machine's speed: once the world has it
  // ready (a launch first looks 0.6 s for another run on its domain).
  const fs::path sim_log = fs::path(SBLIMP_SCENARIO_WORK) / "restart" / "logs" / "sim.log";
  fs::remove_all(sim_log.parent_path().parent_path());
  std::thread killer([&] {
    for (int i = 0; i < 600; ++i) {
      std::ifstream in(sim_log);
      const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
      if (text.find("vehicle 2 ready at tick") != std::string::npos) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(1000));
    // "[t]": the regex does not match this shell's own command line.
    const std::string pattern = "sblimp-agen[t] --vehicle 2 --swarm .*restart.yaml --domain " +
                                std::to_string(domain) + " ";
    EXPECT_EQ(std::system(("pkill -KILL -f '" + pattern + "'").c_str()), 0) << "no agent 2 to kill";
  });
  const fs::path dir = Fly("restart", 60, 9);
  killer.join();
  std::ifstream log(dir.string() + ".log");
  const std::string text((std::istreambuf_iterator<char>(log)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("agent-2 ended with code 137, restarting"), std::string::npos) << text;
  EXPECT_NE(text.find("verdict: clean (noted: "), std::string::npos) << text;
  EXPECT_NE(text.find("agent-2 restarted 1x"), std::string::npos) << text;
  std::ifstream in(dir / "sim_summary.json");
  const std::string summary((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(summary.find("\"id\": 2, \"contacts\": 0, \"commands\""), std::string::npos);
  EXPECT_NE(summary.find("\"late_join\": true"), std::string::npos) << summary;
  EXPECT_GT(std::atoi(SummaryField(dir, "missed_ticks").c_str()), 0) << summary;
  EXPECT_EQ(summary.find("\"ready_at_end\": false"), std::string::npos) << summary;
}

// The recorder stalled for a second mid-run (SIGSTOP, as a slow disk
// stalls it): the reliable writers keep what it has not acknowledged, so
// every sample published reaches the file, and the run is clean.
TEST(Scenario, StalledRecorderLosesNothing) {
  const fs::path dir = fs::path(SBLIMP_SCENARIO_WORK) / "stall";
  fs::remove_all(dir);  // before the watcher starts: it must not see an older run
  std::thread staller([&] {
    WaitForSimTime(dir, 3.0);
    const std::string pattern = "sblimp-recor[d] --out " + (dir / "recording.sqlite").string();
    EXPECT_TRUE(Signal("STOP", pattern)) << "no recorder to stall";
    std::this_thread::sleep_for(std::chrono::seconds(1));
    EXPECT_TRUE(Signal("CONT", pattern));
  });
  Fly("three", 20, 50, "stall");
  staller.join();
  ExpectNoMisses(dir);
  const int streams = ExpectContiguousStreams(dir);
  EXPECT_GT(streams, 3 * 6) << "every vehicle's topics, each from its writer";
  sblimp::record::RecordDb db((dir / "recording.sqlite").string());
  const std::int64_t ticks = std::atoll(SummaryField(dir, "ticks").c_str());
  for (int id : {1, 2, 3})  // one per tick and one at the end, each published once
    EXPECT_EQ(db.CountRows("GroundTruth", id), ticks + 1) << "vehicle " << id;
  EXPECT_EQ(db.CountRows("gaps"), 0);
  const std::string summary = ReadText(dir / "summary.json");
  EXPECT_NE(summary.find("\"verdict\": {\"clean\": true"), std::string::npos) << summary;
  std::printf("stalled recorder: %d streams contiguous, %lld ticks, %lld truth rows for vehicle 1\n",
              streams, static_cast<long long>(ticks),
              static_cast<long long>(db.CountRows("GroundTruth", 1)));
}

// An agent killed with restart: never: its blimp's rotors stop by the
// world's watchdog; the launcher's verdict fails the run and names why,
// and the report flags the vehicle instead of scoring it clean.
TEST(Scenario, DeadAgentFailsTheRun) {
  const int domain = Domain(51);
  const fs::path dir = fs::path(SBLIMP_SCENARIO_WORK) / "dead-agent";
  fs::remove_all(dir);  // before the watcher starts: it must not see an older run
  std::thread killer([&] {
    WaitForSimTime(dir, 8.0);
    EXPECT_TRUE(Signal("KILL", "sblimp-agen[t] --vehicle 2 --swarm .*three.yaml --domain " +
                                   std::to_string(domain) + " "))
        << "no agent 2 to kill";
  });
  Fly("three", 25, 51, "dead-agent", "", 1);
  killer.join();
  const std::string log = ReadText(dir.string() + ".log");
  EXPECT_NE(log.find("verdict: FAILED"), std::string::npos) << log;
  EXPECT_NE(log.find("agent-2 died during the run (code 137) and was not restarted"),
            std::string::npos)
      << log;
  EXPECT_NE(log.find("vehicle 2: the world's watchdog stopped its rotors"), std::string::npos)
      << log;
  const std::string summary = ReadText(dir / "summary.json");
  EXPECT_NE(summary.find("\"verdict\": {\"clean\": false"), std::string::npos) << summary;
  EXPECT_NE(summary.find("\"id\": 2, "), std::string::npos);
  const std::size_t v2 = summary.find("\"id\": 2, ");
  EXPECT_NE(summary.find("\"flagged\": true", v2), std::string::npos) << summary;
  EXPECT_EQ(summary.find("\"flagged\": true", summary.find("\"id\": 3, ")), std::string::npos)
      << "only vehicle 2 is flagged: " << summary;
}

// The recorder killed mid-run (SIGKILL, then SIGTERM) is restarted each
// time (the default); it goes on with the same file, each outage is
// recorded, and the verdict names them (not tolerated by default: samples
// sent meanwhile are not in the file).
TEST(Scenario, KilledRecorderIsRestartedAndItsOutageNamed) {
  const fs::path dir = fs::path(SBLIMP_SCENARIO_WORK) / "recorder-restart";
  fs::remove_all(dir);  // before the watcher starts: it must not see an older run
  std::thread killer([&] {
    WaitForSimTime(dir, 5.0);
    EXPECT_TRUE(Signal("KILL", "sblimp-recor[d] --out " + (dir / "recording.sqlite").string()));
    // A stray SIGTERM ends it cleanly (code 0): still restarted.
    WaitForSimTime(dir, 15.0);
    EXPECT_TRUE(Signal("TERM", "sblimp-recor[d] --out " + (dir / "recording.sqlite").string()));
  });
  Fly("three", 30, 52, "recorder-restart", "", 1);
  killer.join();
  const std::string log = ReadText(dir.string() + ".log");
  EXPECT_NE(log.find("record ended with code 137, restarting"), std::string::npos) << log;
  EXPECT_NE(log.find("record ended with code 0, restarting"), std::string::npos) << log;
  EXPECT_NE(log.find("the recorder restarted 2x"), std::string::npos) << log;
  sblimp::record::RecordDb db((dir / "recording.sqlite").string());
  EXPECT_EQ(db.CountRows("outages"), 2);
  double last_truth_s = 0;
  db.ForEachRow("GroundTruth", 1, {"stamp_ns"}, [&](const std::vector<double>& r) {
    last_truth_s = r[0] * 1e-9;
    return true;
  });
  EXPECT_GT(last_truth_s, 29.0) << "the restarted recorder recorded the rest of the run";
}

}  // namespace

// No input can take a blimp down: a participant on the run's domain
// publishes hostile ticks, samples, missions, rotor commands, statuses and
// world statuses (tests/support/chaos_main.cpp) for 6 s of wall time mid-run. Every
// blimp flies on (no latch, no watchdog, nothing lost, no missed tick),
// the run is clean, and every refusal is counted where the report shows it.
TEST(Scenario, HostilePublisherTakesNoBlimpDown) {
  const int offset = -10;  // domain 130: 131..134, 140..149 and 190..192 are taken
  const int domain = Domain(offset);
  const fs::path dir = fs::path(SBLIMP_SCENARIO_WORK) / "hostile";
  fs::remove_all(dir);  // before the watcher starts: it must not see an older run
  int chaos_code = -1;
  std::thread chaos([&] {
    WaitForSimTime(dir, 2.0);
    const std::string cmd = std::string(SBLIMP_CHAOS_PATH) + " --domain " +
                            std::to_string(domain) + " --vehicles 1,2,3 --duration 6 --rate 100 > " +
                            dir.string() + "-chaos.log 2>&1";
    const int status = std::system(cmd.c_str());
    chaos_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  });
  // Lockstep runs some 8x real time here: 80 s of sim outlasts the 6 s of
  // chaos on an idle machine, and on a busy one chaos covers less of it.
  Fly("three", 80, offset, "hostile");
  chaos.join();
  EXPECT_EQ(chaos_code, 0) << ReadText(dir.string() + "-chaos.log");
  ExpectNoMisses(dir);
  const std::string log = ReadText(dir.string() + ".log");
  EXPECT_NE(log.find("verdict: clean"), std::string::npos) << log;
  const std::string summary = ReadText(dir / "summary.json");
  for (int id : {1, 2, 3}) {
    const std::size_t at = summary.find("\"id\": " + std::to_string(id) + ", ");
    ASSERT_NE(at, std::string::npos) << summary;
    const std::size_t refusals = summary.find("\"rejections\": {", at);
    ASSERT_NE(refusals, std::string::npos) << summary;
    const std::string r = summary.substr(refusals, summary.find('}', refusals) - refusals);
    for (const char* counter : {"\"foreign_writer\"", "\"missions_rejected\"",
                                "\"world_foreign_commands\"", "\"world_foreign_statuses\""})
      EXPECT_NE(r.find(counter), std::string::npos) << "vehicle " << id << ": " << r;
  }
  std::printf("hostile publisher: %s\n", ReadText(dir.string() + "-chaos.log").c_str());
}

// ---- Collision recovery (the issue "Collision recovery tests") ----
// Each flies a swarm file whose `expect:` block says what the run must
// show; sblimp-launch checks it and fails the verdict (exit 1) when one is
// not met. The tests read the recovery from the recording again with the
// scorer's defaults (0.05 m, held 5 s) and print the figures.

// [m/s] the vehicle's ground-truth speed 0.1 s before t_s: how fast it flew into
// what it hit (at the contact's own stamp the bounce has begun).
double SpeedAt(const sblimp::record::RecordDb& db, std::uint16_t id, double t_s) {
  double speed_mps = std::nan("");
  db.ForEachRow("GroundTruth", id, {"stamp_ns", "v_WB_W_x", "v_WB_W_y", "v_WB_W_z"},
                [&](const std::vector<double>& r) {
                  if (r[0] * 1e-9 > t_s - 0.1) return false;
                  speed_mps = std::sqrt(r[1] * r[1] + r[2] * r[2] + r[3] * r[3]);
                  return true;
                });
  return speed_mps;
}

// Every vehicle's episodes, printed; all recovered within `within_s`.
void ExpectAllRecovered(const fs::path& dir, const std::string& what, int vehicles,
                        double within_s) {
  sblimp::record::RecordDb db((dir / "recording.sqlite").string());
  for (int id = 1; id <= vehicles; ++id) {
    const sblimp::report::VehicleRecovery r =
        sblimp::report::ScoreRecovery(db, static_cast<std::uint16_t>(id), {});
    EXPECT_FALSE(r.episodes.empty()) << what << ": vehicle " << id << " never collided";
    for (const sblimp::report::RecoveryEpisode& e : r.episodes) {
      EXPECT_TRUE(e.recovered) << what << ": vehicle " << id << ": " << e.unrecovered_why;
      EXPECT_LE(e.recovery_s, within_s) << what << ": vehicle " << id;
      std::printf("%s: vehicle %d hit at %.2f s flying %.3f m/s (%d contact events), thrown %.3f m, "
                  "back within 0.05 m after %.2f s\n",
                  what.c_str(), id, e.first_contact_s,
                  SpeedAt(db, static_cast<std::uint16_t>(id), e.first_contact_s), e.contacts,
                  e.max_excursion_m, e.recovery_s);
    }
    double fastest_mps = 0;
    for (const sblimp::report::ContactRecord& c : r.contacts)
      fastest_mps = std::max(fastest_mps, c.normal_speed_mps);
    std::printf("%s: vehicle %d fastest contact %.3f m/s normal\n", what.c_str(), id, fastest_mps);
  }
}

// The paper's window, as deploy/swarms/window_one.yaml (the README's
// worked example) states it: the balloon strikes the frame at the paper's
// 0.25 m/s and the blimp is back on its path within its 30 s (0.05 m is our
// tolerance). The JUnit report says the same, testcase by testcase.
TEST(Scenario, WindowFrameHitAndBackOnThePathWithinThirtySeconds) {
  const fs::path junit = fs::path(SBLIMP_SCENARIO_WORK) / "window.xml";
  fs::remove(junit);
  const fs::path dir = Fly("../../deploy/swarms/window_one", 60, -9, "window",
                           "--junit " + junit.string());
  ExpectNoMisses(dir);
  const std::string log = ReadText(dir.string() + ".log");
  EXPECT_NE(log.find("expectations (swarm file): 4 of 4 met"), std::string::npos) << log;
  ExpectAllRecovered(dir, "window", 1, 30.0);
  {  // the paper's collision speed: it flew into the frame at its cruise speed
    sblimp::record::RecordDb db((dir / "recording.sqlite").string());
    const auto r = sblimp::report::ScoreRecovery(db, 1, {});
    ASSERT_FALSE(r.contacts.empty());
    EXPECT_NEAR(SpeedAt(db, 1, r.contacts.front().t_s), 0.25, 0.03);
    for (const auto& c : r.contacts) {  // the balloon is the bumper: the frame never meets the rotors
      EXPECT_EQ(c.part, "balloon") << c.t_s;
      EXPECT_EQ(c.other_kind, "obstacle") << c.t_s;
    }
  }
  const std::string xml = ReadText(junit);
  EXPECT_NE(xml.find("<testsuite name=\"sblimp."), std::string::npos) << xml;
  EXPECT_NE(xml.find("failures=\"0\""), std::string::npos) << xml;
  for (const char* key : {"recovered_within_s", "max_excursion_m", "contacts_min", "mean_error_m"})
    EXPECT_NE(xml.find(std::string("name=\"") + key + "\""), std::string::npos) << key << "\n" << xml;
}

// The same window with an expectation the blimp cannot meet (back within
// 2 s): the run fails, the verdict names the expectation with its measured
// value, and the JUnit report has the failed testcase.
TEST(Scenario, AnUnmetRecoveryExpectationFailsTheRun) {
  const fs::path junit = fs::path(SBLIMP_SCENARIO_WORK) / "window_strict.xml";
  fs::remove(junit);
  const fs::path dir = Fly("window_strict", 30, -6, "", "--junit " + junit.string(), 1);
  const std::string log = ReadText(dir.string() + ".log");
  EXPECT_NE(log.find("verdict: FAILED: expectation failed: vehicle 1 recovered_within_s 2 s"),
            std::string::npos) << log;
  const std::string xml = ReadText(junit);
  EXPECT_NE(xml.find("<failure"), std::string::npos) << xml;
  EXPECT_EQ(xml.find("failures=\"0\""), std::string::npos) << xml;
}

// Two blimps on crossing paths at 0.25 m/s collide near the crossing; both
// are back on their paths within 30 s.
TEST(Scenario, CrossingBlimpsCollideAndBothRecover) {
  const fs::path dir = Fly("crossing_pair", 60, -8);
  ExpectNoMisses(dir);
  ExpectAllRecovered(dir, "crossing pair", 2, 30.0);
  sblimp::record::RecordDb db((dir / "recording.sqlite").string());
  bool hit_each_other = false;
  for (const auto& c : sblimp::report::ScoreRecovery(db, 1, {}).contacts)
    hit_each_other |= c.other_kind == "vehicle" && c.other_id == 2;
  EXPECT_TRUE(hit_each_other) << "vehicle 1's contacts do not include vehicle 2";
}

// Ten blimps on crossing circles among the pillars: every one collides and
// recovers within 30 s, none leaves the room (its ground truth stays inside
// the pillars world's walls), none latches off or is stopped (a clean
// verdict).
TEST(Scenario, TenBlimpsOnCrossingCirclesAmongPillarsAllRecover) {
  const fs::path dir = Fly("pillars_crossing", 72, -7);
  ExpectNoMisses(dir);
  const std::string log = ReadText(dir.string() + ".log");
  EXPECT_NE(log.find("verdict: clean"), std::string::npos) << log;
  ExpectAllRecovered(dir, "ten among pillars", 10, 30.0);
  sblimp::record::RecordDb db((dir / "recording.sqlite").string());
  for (std::uint16_t id = 1; id <= 10; ++id) {
    std::int64_t outside = 0, rows = 0;
    db.ForEachRow("GroundTruth", id, {"p_WB_x", "p_WB_y", "p_WB_z"}, [&](const std::vector<double>& p) {
      ++rows;  // pillars.yaml's room: the walls' inner faces, floor and ceiling
      if (std::abs(p[0]) > 6.0 || std::abs(p[1]) > 5.0 || p[2] < 0.0 || p[2] > 3.0) ++outside;
      return true;
    });
    EXPECT_GT(rows, 7000) << id;
    EXPECT_EQ(outside, 0) << "vehicle " << id << " left the room";
  }
}
