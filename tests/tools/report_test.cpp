// sblimp_report: scores of a recording made in-process (a Recorder and
// writers of GroundTruth, FullStateSetpoint, RotorCommand and ContactEvent
// in two vehicle partitions) with known errors; the table, JSON and sim
// summary on hand-made input; sblimp-report's exit codes and files.

#include "sblimp/report/report.h"

#include <gtest/gtest.h>
#include <sqlite3.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <memory>
#include <sstream>
#include <string>
#include <thread>

#include <sys/wait.h>
#include <unistd.h>

#include "../idl/dds_test_support.h"
#include "sblimp/dds/dds.h"
#include "sblimp/record/record_db.h"
#include "sblimp/record/recorder.h"

namespace sblimp::report {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;
using dds::testing::TestDomain;
using dds::testing::WaitUntil;

enum Offset : int { kScoreOffset = 0, kSettleOffset, kEmptyOffset, kCliOffset, kVerdictOffset };

// The synthetic run: 10 s at 100 Hz (stamps 0, 10 ms, ... 9.99 s).
constexpr int kTicks = 1000;
constexpr std::int64_t kTickNs = 10'000'000;
constexpr double kTol = 1e-9;

// Vehicle 1 flies the line p_ref = (0.1 t, 0, 1) 0.02 m beside it (+x) and
// 0.01 m/s faster sideways (+y), except tick 100 (1 s: 1 m off, inside
// the default settle time) and tick 800 (0.05 m off in z as well).
// Vehicle 2 flies its circle exactly; its setpoints of ticks k % 100 == 50
// are missing. Commands: vehicle 1 saturated (0.15 N) every tenth tick and
// disarmed from tick 990; vehicle 2 at u_min once (within 1e-9) and at
// u_max - 2e-9 (not saturated) once. Contacts: one between 1 and 2 (a row
// each), one of 1 with the ground.
constexpr double kOffset1_m = 0.02;
constexpr double kSideSpeed1_mps = 0.01;
constexpr double kSpikeZ_m = 0.05;
constexpr double kEarlySpike_m = 1.0;

struct Sample {
  double p[3];
  double v[3];
};

Sample Reference(std::uint16_t id, int k) {
  const double t = static_cast<double>(k) * 0.01;
  if (id == 1) return {{0.1 * t, 0.0, 1.0}, {0.1, 0.0, 0.0}};
  const double w = 0.2, r = 0.5;
  return {{r * std::cos(w * t), r * std::sin(w * t), 1.5}, {-r * w * std::sin(w * t), r * w * std::cos(w * t), 0.0}};
}

Sample Truth(std::uint16_t id, int k) {
  Sample s = Reference(id, k);
  if (id != 1) return s;
  s.p[0] += kOffset1_m;
  s.v[1] += kSideSpeed1_mps;
  if (k == 100) s.p[0] += kEarlySpike_m;
  if (k == 800) s.p[2] += kSpikeZ_m;
  return s;
}

std::string TempDir(const char* name) {
  const fs::path dir = fs::path(::testing::TempDir()) /
                       ("sblimp_report_" + std::string(name) + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir.string();
}

// Records the synthetic run into `path` over `domain`; `write` false
// records nothing (the empty run).
void MakeRecording(dds_domainid_t domain, const std::string& path, bool write = true) {
  record::RecorderOptions options;
  options.out_path = path;
  options.domain = domain;
  options.argv = "report_test";
  options.commit_period = 20ms;
  record::Recorder recorder(options);
  std::atomic<bool> stop{false};
  std::thread thread([&] { recorder.Run(stop); });
  // Stops the recorder (which closes the file) however this function ends.
  struct Join {
    std::atomic<bool>& stop;
    std::thread& thread;
    ~Join() {
      stop = true;
      thread.join();
    }
  } join{stop, thread};

  {
    dds::Participant world(domain);
    dds::Topic<sblimp_GroundTruth> truth_topic(world);
    dds::Topic<sblimp_FullStateSetpoint> ref_topic(world);
    dds::Topic<sblimp_RotorCommand> cmd_topic(world);
    dds::Topic<sblimp_ContactEvent> contact_topic(world);
    const auto mode = dds::RunMode::kLockstep;
    struct Vehicle {
      Vehicle(const dds::Participant& world, std::uint16_t vehicle_id, dds::Topic<sblimp_GroundTruth>& t,
              dds::Topic<sblimp_FullStateSetpoint>& r, dds::Topic<sblimp_RotorCommand>& c,
              dds::Topic<sblimp_ContactEvent>& e, dds::RunMode mode)
          : id(vehicle_id),
            pub(world, dds::VehiclePartition(vehicle_id)),
            truth(pub, t, dds::TopicQos<sblimp_GroundTruth>(mode)),
            ref(pub, r, dds::TopicQos<sblimp_FullStateSetpoint>(mode)),
            cmd(pub, c, dds::TopicQos<sblimp_RotorCommand>(mode)),
            contact(pub, e, dds::TopicQos<sblimp_ContactEvent>(mode)) {}
      std::uint16_t id;
      dds::Publisher pub;
      dds::Writer<sblimp_GroundTruth> truth;
      dds::Writer<sblimp_FullStateSetpoint> ref;
      dds::Writer<sblimp_RotorCommand> cmd;
      dds::Writer<sblimp_ContactEvent> contact;
    };
    std::vector<std::unique_ptr<Vehicle>> vehicles;
    for (std::uint16_t id : {std::uint16_t{1}, std::uint16_t{2}})
      vehicles.push_back(
          std::make_unique<Vehicle>(world, id, truth_topic, ref_topic, cmd_topic, contact_topic, mode));
    ASSERT_TRUE(WaitUntil([&] {
      for (const auto& v : vehicles)
        if (v->truth.matched_readers() != 1 || v->ref.matched_readers() != 1 ||
            v->cmd.matched_readers() != 1 || v->contact.matched_readers() != 1)
          return false;
      return true;
    }));
    if (!write) return;

    std::uint64_t rows = 0;
    for (int k = 0; k < kTicks; ++k) {
      const std::int64_t stamp = k * kTickNs;
      for (auto& v : vehicles) {
        const Sample truth = Truth(v->id, k), ref = Reference(v->id, k);
        sblimp_GroundTruth g{};
        g.vehicle_id = v->id;
        g.header.stamp_ns = stamp;
        g.p_WB = {truth.p[0], truth.p[1], truth.p[2]};
        g.v_WB_W = {truth.v[0], truth.v[1], truth.v[2]};
        g.q_WB.w = 1.0;
        ASSERT_EQ(v->truth.write(g), DDS_RETCODE_OK);
        ++rows;
        if (!(v->id == 2 && k % 100 == 50)) {
          sblimp_FullStateSetpoint s{};
          s.vehicle_id = v->id;
          s.header.stamp_ns = stamp;
          s.p_WB = {ref.p[0], ref.p[1], ref.p[2]};
          s.v_WB_W = {ref.v[0], ref.v[1], ref.v[2]};
          s.q_WB.w = 1.0;
          ASSERT_EQ(v->ref.write(s), DDS_RETCODE_OK);
          ++rows;
        }
        sblimp_RotorCommand c{};
        c.vehicle_id = v->id;
        c.header.stamp_ns = stamp;
        c.tick = static_cast<std::uint64_t>(k);
        for (double& u : c.thrust_N) u = 0.03;
        if (v->id == 1) {
          if (k % 10 == 0) c.thrust_N[2] = 0.15;
          c.armed = k < 990;
        } else {
          if (k == 600) c.thrust_N[1] = 5e-10;
          if (k == 700) c.thrust_N[3] = 0.15 - 2e-9;
          c.armed = true;
        }
        ASSERT_EQ(v->cmd.write(c), DDS_RETCODE_OK);
        ++rows;
      }
    }
    auto contact = [&](Vehicle& v, std::uint64_t id, sblimp_BodyKind other_kind, std::uint32_t other,
                       std::int64_t stamp) {
      sblimp_ContactEvent e{};
      e.vehicle_id = v.id;
      e.header.stamp_ns = stamp;
      e.contact_id = id;
      e.body_a = {sblimp_BODY_KIND_VEHICLE, v.id};
      e.body_b = {other_kind, other};
      e.normal_speed_mps = 0.1;
      ASSERT_EQ(v.contact.write(e), DDS_RETCODE_OK);
      ++rows;
    };
    contact(*vehicles[0], 7, sblimp_BODY_KIND_VEHICLE, 2, 300 * kTickNs);  // before settle: still counts
    contact(*vehicles[1], 7, sblimp_BODY_KIND_VEHICLE, 1, 300 * kTickNs);
    contact(*vehicles[0], 8, sblimp_BODY_KIND_GROUND, 0, 900 * kTickNs);
    ASSERT_TRUE(WaitUntil([&] { return recorder.rows() >= rows; }, 20s)) << recorder.rows() << " of " << rows;
  }
}

class ScoreTest : public ::testing::Test {
 protected:
  void Record(int offset, bool write = true) {
    dir_ = TempDir(::testing::UnitTest::GetInstance()->current_test_info()->name());
    path_ = dir_ + "/recording.sqlite";
    MakeRecording(TestDomain(offset), path_, write);
  }
  void TearDown() override {
    if (!dir_.empty() && !HasFailure()) fs::remove_all(dir_);
  }
  std::string dir_, path_;
};

TEST_F(ScoreTest, ErrorsSaturationAndContactsOfTwoVehiclesAfterSettle) {
  ASSERT_NO_FATAL_FAILURE(Record(kScoreOffset));
  const record::RecordDb db(path_);
  ASSERT_EQ(db.CountRows("GroundTruth"), 2 * kTicks);
  const RunScore run = ScoreRecording(db, ScoreOptions{});  // settle 5 s
  ASSERT_EQ(run.vehicles.size(), 2u);
  EXPECT_EQ(run.settle_s, 5.0);
  EXPECT_NEAR(run.sim_time_s, 9.99, kTol);
  EXPECT_FALSE(run.sim.has_value());

  // Ticks 500..999 are scored.
  const VehicleScore& v1 = run.vehicles[0];
  EXPECT_EQ(v1.id, 1);
  EXPECT_EQ(v1.samples, 500);
  const double spike = std::hypot(kOffset1_m, kSpikeZ_m);
  EXPECT_NEAR(v1.mean_position_error_m, (499 * kOffset1_m + spike) / 500, kTol);
  EXPECT_NEAR(v1.max_position_error_m, spike, kTol);
  EXPECT_NEAR(v1.rms_position_error_m, std::sqrt((499 * kOffset1_m * kOffset1_m + spike * spike) / 500), kTol);
  EXPECT_NEAR(v1.mean_velocity_error_mps, kSideSpeed1_mps, kTol);
  EXPECT_NEAR(v1.max_velocity_error_mps, kSideSpeed1_mps, kTol);
  EXPECT_NEAR(v1.max_speed_mps, std::hypot(0.1, kSideSpeed1_mps), kTol);
  EXPECT_EQ(v1.armed_commands, 490);  // disarmed from tick 990
  EXPECT_NEAR(v1.saturation_share, 49.0 / 490.0, kTol);
  EXPECT_EQ(v1.contacts, 2);
  EXPECT_NEAR(v1.duration_s, 4.99, kTol);

  const VehicleScore& v2 = run.vehicles[1];
  EXPECT_EQ(v2.id, 2);
  EXPECT_EQ(v2.samples, 495);  // 5 setpoints missing: joined on exact stamps only
  EXPECT_EQ(v2.mean_position_error_m, 0.0);
  EXPECT_EQ(v2.max_position_error_m, 0.0);
  EXPECT_EQ(v2.rms_position_error_m, 0.0);
  EXPECT_EQ(v2.max_velocity_error_mps, 0.0);
  EXPECT_NEAR(v2.max_speed_mps, 0.1, kTol);
  EXPECT_EQ(v2.armed_commands, 500);
  EXPECT_NEAR(v2.saturation_share, 1.0 / 500.0, kTol);  // u_min within 1e-9; u_max - 2e-9 is not
  EXPECT_EQ(v2.contacts, 1);

  const VehicleScore all = Totals(run);
  EXPECT_EQ(all.samples, 995);
  EXPECT_NEAR(all.mean_position_error_m, (499 * kOffset1_m + spike) / 995, kTol);
  EXPECT_NEAR(all.max_position_error_m, spike, kTol);
  EXPECT_NEAR(all.rms_position_error_m, std::sqrt((499 * kOffset1_m * kOffset1_m + spike * spike) / 995), kTol);
  EXPECT_EQ(all.armed_commands, 990);
  EXPECT_NEAR(all.saturation_share, 50.0 / 990.0, kTol);
  EXPECT_EQ(all.contacts, 3);
}

TEST_F(ScoreTest, SettleZeroScoresTheStartAndALongSettleLeavesNothing) {
  ASSERT_NO_FATAL_FAILURE(Record(kSettleOffset));
  const record::RecordDb db(path_);
  ScoreOptions from_start;
  from_start.settle_s = 0.0;
  const RunScore all = ScoreRecording(db, from_start);
  ASSERT_EQ(all.vehicles.size(), 2u);
  const VehicleScore& v1 = all.vehicles[0];
  EXPECT_EQ(v1.samples, kTicks);
  EXPECT_NEAR(v1.max_position_error_m, kOffset1_m + kEarlySpike_m, kTol);
  const double spike = std::hypot(kOffset1_m, kSpikeZ_m);
  EXPECT_NEAR(v1.mean_position_error_m, (998 * kOffset1_m + spike + kOffset1_m + kEarlySpike_m) / kTicks, kTol);
  EXPECT_EQ(v1.armed_commands, 990);
  EXPECT_NEAR(v1.saturation_share, 99.0 / 990.0, kTol);
  EXPECT_NEAR(v1.duration_s, 9.99, kTol);
  EXPECT_EQ(all.vehicles[1].samples, kTicks - 10);

  // 9.995 s: stamp 9.99 s is before it; nothing is measured but contacts.
  ScoreOptions late;
  late.settle_s = 9.995;
  const RunScore none = ScoreRecording(db, late);
  ASSERT_EQ(none.vehicles.size(), 2u);
  EXPECT_EQ(none.vehicles[0].samples, 0);
  EXPECT_TRUE(std::isnan(none.vehicles[0].mean_position_error_m));
  EXPECT_TRUE(std::isnan(none.vehicles[0].max_speed_mps));
  EXPECT_TRUE(std::isnan(none.vehicles[0].saturation_share));
  EXPECT_EQ(none.vehicles[0].contacts, 2);
  EXPECT_NE(SummaryJson(none).find("\"mean_position_error_m\": null"), std::string::npos);

  ScoreOptions negative;
  negative.settle_s = -1.0;
  EXPECT_THROW(ScoreRecording(db, negative), ReportError);
}

TEST_F(ScoreTest, AnEmptyRecordingHasNoVehicles) {
  ASSERT_NO_FATAL_FAILURE(Record(kEmptyOffset, false));
  const record::RecordDb db(path_);
  const RunScore run = ScoreRecording(db, ScoreOptions{});
  EXPECT_TRUE(run.vehicles.empty());
  EXPECT_EQ(run.sim_time_s, 0.0);
  EXPECT_NE(SummaryTable(run).find("no vehicle"), std::string::npos);
  const PlotResult plots = WritePlots(db, run, dir_ + "/plots");
  EXPECT_FALSE(plots.plotted);
  EXPECT_FALSE(plots.message.empty());
}

TEST(Score, AMissingRecordingIsAnError) {
  EXPECT_THROW(record::RecordDb db(::testing::TempDir() + "/no_such_recording.sqlite"), record::RecordError);
}

RunScore HandMade() {
  RunScore run;
  run.settle_s = 5.0;
  run.sim_time_s = 60.0;
  VehicleScore a;
  a.id = 3;
  a.samples = 100;
  a.mean_position_error_m = 0.01;
  a.max_position_error_m = 0.05;
  a.rms_position_error_m = 0.02;
  a.mean_velocity_error_mps = 0.001;
  a.max_velocity_error_mps = 0.004;
  a.max_speed_mps = 0.2;
  a.saturation_share = 0.5;
  a.armed_commands = 10;
  a.contacts = 1;
  a.duration_s = 55.0;
  VehicleScore b = a;
  b.id = 12;
  b.samples = 300;
  b.mean_position_error_m = 0.03;
  b.max_position_error_m = 0.07;
  b.rms_position_error_m = 0.04;
  b.saturation_share = 0.0;
  b.armed_commands = 30;
  b.contacts = 2;
  b.duration_s = 50.0;
  run.vehicles = {a, b};
  return run;
}

TEST(Totals, PoolByCountsAndTakeMaxima) {
  const VehicleScore t = Totals(HandMade());
  EXPECT_EQ(t.samples, 400);
  EXPECT_NEAR(t.mean_position_error_m, (100 * 0.01 + 300 * 0.03) / 400, kTol);
  EXPECT_NEAR(t.rms_position_error_m, std::sqrt((100 * 0.02 * 0.02 + 300 * 0.04 * 0.04) / 400), kTol);
  EXPECT_EQ(t.max_position_error_m, 0.07);
  EXPECT_NEAR(t.saturation_share, 5.0 / 40.0, kTol);
  EXPECT_EQ(t.contacts, 3);
  EXPECT_EQ(t.duration_s, 55.0);
}

TEST(Summary, TableHasARowPerVehicleAndTotals) {
  const std::string table = SummaryTable(HandMade());
  std::istringstream lines(table);
  std::string line;
  int rows = 0;
  bool totals = false;
  while (std::getline(lines, line)) {
    if (line.rfind("      3  ", 0) == 0 || line.rfind("     12  ", 0) == 0) ++rows;
    if (line.rfind("    all  ", 0) == 0) totals = true;
  }
  EXPECT_EQ(rows, 2) << table;
  EXPECT_TRUE(totals) << table;
  EXPECT_NE(table.find("0.0500"), std::string::npos) << table;  // v3's max error, m
  EXPECT_NE(table.find("50.00"), std::string::npos) << table;   // v3's saturation, %
}

TEST(Summary, JsonHasEveryFieldAndTheMergedSim) {
  RunScore run = HandMade();
  std::string json = SummaryJson(run);
  for (const char* field :
       {"\"id\": 3", "\"id\": 12", "\"samples\": 300", "\"mean_position_error_m\": 0.01", "\"max_position_error_m\"",
        "\"rms_position_error_m\"", "\"mean_velocity_error_mps\"", "\"max_velocity_error_mps\"", "\"max_speed_mps\"",
        "\"saturation_share\": 0.5", "\"contacts\": 2", "\"duration_s\": 55", "\"totals\"", "\"settle_s\": 5",
        "\"sim\": null"})
    EXPECT_NE(json.find(field), std::string::npos) << field << "\n" << json;
  SimSummary sim;
  sim.mode = "lockstep";
  sim.truth_digest = "00ff";
  sim.missed_ticks = 4;
  run.sim = sim;
  json = SummaryJson(run);
  EXPECT_NE(json.find("\"mode\": \"lockstep\""), std::string::npos) << json;
  EXPECT_NE(json.find("\"truth_digest\": \"00ff\""), std::string::npos) << json;
  EXPECT_NE(json.find("\"missed_ticks\": 4"), std::string::npos) << json;
}

TEST(SimSummaryReader, ReadsTheSimsFieldsAndSkipsTheRest) {
  const std::string path = TempDir("sim_summary") + "/sim_summary.json";
  {
    std::ofstream out(path);
    // As sblimp-sim writes it (SimRunSummary::Json), plus a field it may add one day.
    out << "{\n  \"mode\": \"lockstep\",\n  \"world\": \"arena\",\n  \"seed\": 18446744073709551615,\n"
           "  \"ticks\": 6000,\n  \"physics_steps\": 60000,\n  \"sim_time_s\": 60,\n"
           "  \"wall_time_s\": 12.5,\n  \"real_time_factor\": 4.8,\n  \"missed_ticks\": 3,\n"
           "  \"unknown_vehicle_commands\": 0,\n  \"contacts\": 2,\n  \"interrupted\": false,\n"
           "  \"truth_digest\": \"9e3779b97f4a7c15\",\n  \"future\": {\"a\": [1, 2.5e-3, null]},\n"
           "  \"vehicles\": [\n    {\"id\": 1, \"contacts\": 2, \"commands\": 5999, \"missed_ticks\": 1, "
           "\"late_commands\": 0, \"rejected_commands\": 0, \"ready_at_end\": true, \"late_join\": false, "
           "\"watchdog\": \"ok\"},\n    {\"id\": 2, \"contacts\": 0, \"commands\": 6000, \"missed_ticks\": 2}\n  ]\n}\n";
  }
  const SimSummary s = ReadSimSummary(path);
  EXPECT_EQ(s.mode, "lockstep");
  EXPECT_EQ(s.world, "arena");
  EXPECT_EQ(s.seed, std::numeric_limits<std::uint64_t>::max());
  EXPECT_EQ(s.ticks, 6000);
  EXPECT_EQ(s.sim_time_s, 60.0);
  EXPECT_EQ(s.real_time_factor, 4.8);
  EXPECT_EQ(s.missed_ticks, 3);
  EXPECT_EQ(s.contacts, 2);
  EXPECT_EQ(s.truth_digest, "9e3779b97f4a7c15");
  ASSERT_EQ(s.vehicles.size(), 2u);
  EXPECT_EQ(s.vehicles[1].id, 2);
  EXPECT_EQ(s.vehicles[1].commands, 6000);
  EXPECT_EQ(s.vehicles[0].missed_ticks, 1);

  { std::ofstream(path) << "{\"mode\": \"lockstep\", "; }
  EXPECT_THROW(ReadSimSummary(path), ReportError);
  EXPECT_THROW(ReadSimSummary(path + ".missing"), ReportError);
  fs::remove_all(fs::path(path).parent_path());
}

// sblimp-report itself, by its exit status.
int RunReport(const std::string& args, const std::string& log) {
  const std::string cmd = std::string(SBLIMP_REPORT_PATH) + " " + args + " > '" + log + "' 2>&1";
  const int status = std::system(cmd.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string ReadAll(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(ReportCli, BadArgumentsAndMissingRecordingsExitTwo) {
  const std::string dir = TempDir("cli_bad");
  const std::string log = dir + "/../sblimp_report_cli_bad.log";
  EXPECT_EQ(RunReport("", log), 2);
  EXPECT_EQ(RunReport("'" + dir + "/no_such_dir'", log), 2);
  EXPECT_NE(ReadAll(log).find("not a directory"), std::string::npos) << ReadAll(log);
  EXPECT_EQ(RunReport("'" + dir + "'", log), 2);  // a folder without a recording
  EXPECT_NE(ReadAll(log).find("no recording"), std::string::npos) << ReadAll(log);
  EXPECT_EQ(RunReport("'" + dir + "' --settle -1", log), 2);
  EXPECT_EQ(RunReport("'" + dir + "' --settle abc", log), 2);
  { std::ofstream(dir + "/recording.sqlite") << "not a database"; }
  EXPECT_EQ(RunReport("'" + dir + "'", log), 2);
  EXPECT_NE(ReadAll(log).find("not an SQLite file"), std::string::npos) << ReadAll(log);
  // An SQLite file, but no recording (no meta table).
  fs::remove(dir + "/recording.sqlite");
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open((dir + "/recording.sqlite").c_str(), &db), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(db, "CREATE TABLE other(x)", nullptr, nullptr, nullptr), SQLITE_OK);
  sqlite3_close(db);
  EXPECT_EQ(RunReport("'" + dir + "'", log), 2);
  EXPECT_NE(ReadAll(log).find("no recording"), std::string::npos) << ReadAll(log);
  EXPECT_FALSE(fs::exists(dir + "/summary.json"));
  EXPECT_EQ(RunReport("--help", log), 0);
  fs::remove_all(dir);
  fs::remove(log);
}

TEST(ReportCli, WritesSummaryAndPlotsOfARunFolder) {
  const std::string dir = TempDir("cli_run");
  ASSERT_NO_FATAL_FAILURE(MakeRecording(TestDomain(kCliOffset), dir + "/recording.sqlite"));
  {
    std::ofstream(dir + "/sim_summary.json")
        << "{\"mode\": \"lockstep\", \"real_time_factor\": 3.5, \"missed_ticks\": 0, "
           "\"truth_digest\": \"abcdef\", \"vehicles\": []}";
  }
  const std::string log = dir + "/report.log";
  ASSERT_EQ(RunReport("'" + dir + "' --settle 2", log), 0) << ReadAll(log);
  const std::string out = ReadAll(log);
  EXPECT_NE(out.find("    all  "), std::string::npos) << out;
  EXPECT_NE(out.find("abcdef"), std::string::npos) << out;
  const std::string json = ReadAll(dir + "/summary.json");
  EXPECT_NE(json.find("\"settle_s\": 2"), std::string::npos) << json;
  EXPECT_NE(json.find("\"samples\": 800"), std::string::npos) << json;  // vehicle 1, ticks 200..999
  EXPECT_NE(json.find("\"real_time_factor\": 3.5"), std::string::npos) << json;
  EXPECT_TRUE(fs::exists(dir + "/plots/plots.gp"));
  EXPECT_TRUE(fs::exists(dir + "/plots/path_v1.dat"));
  EXPECT_TRUE(fs::exists(dir + "/plots/path_v2.dat"));
  if (std::system("command -v gnuplot > /dev/null 2>&1") == 0) {
    EXPECT_GT(fs::file_size(dir + "/plots/paths_top_down.png"), 1000u);
    EXPECT_GT(fs::file_size(dir + "/plots/position_error.png"), 1000u);
  } else {
    EXPECT_NE(out.find("plots skipped"), std::string::npos) << out;
  }
  // Left in place when SBLIMP_REPORT_KEEP is set, to look at the plots.
  if (std::getenv("SBLIMP_REPORT_KEEP") == nullptr) fs::remove_all(dir);
}

// The verdict of a recorded run with everything that should fail it: a
// dead agent whose blimp the watchdog stopped, a latched supervisor, lost
// samples, a recorder outage; the tolerated misses are only noted.
TEST(Verdict, NamesEveryReasonAndFlagsTheVehicles) {
  const std::string dir = TempDir("verdict");
  const std::string path = dir + "/recording.sqlite";
  ASSERT_NO_FATAL_FAILURE(MakeRecording(TestDomain(kVerdictOffset), path));
  {
    sqlite3* db = nullptr;
    ASSERT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
    for (const char* sql :
         {"INSERT INTO gaps VALUES ('GroundTruth', 1, 'w', 10, 13, 0)",
          "INSERT INTO VehicleStatus (recv_ns, writer, stamp_ns, vehicle_id, state, reason) VALUES "
          "(0, 'a', 5000000000, 2, 4, 'geofence')",
          "INSERT INTO VehicleStatus (recv_ns, writer, stamp_ns, vehicle_id, state, reason) VALUES "
          "(0, 'a', 6000000000, 2, 4, 'later')",
          "INSERT INTO outages VALUES (1000000000, 3500000000, 'recorder restarted')"})
      ASSERT_EQ(sqlite3_exec(db, sql, nullptr, nullptr, nullptr), SQLITE_OK) << sql;
    sqlite3_close(db);
  }
  static_assert(sblimp_SUPERVISOR_STATE_MOTORS_OFF_LATCHED == 4);
  record::RecordDb db(path);
  RunScore score = ScoreRecording(db, ScoreOptions{});
  SimSummary sim;
  sim.mode = "lockstep";
  sim.sim_time_s = 9.99;
  sim.missed_ticks = 2;
  SimSummary::Vehicle v1;
  v1.id = 1;
  v1.events = {{0.0, "agent ready"}, {0.0, "watchdog commanded"}, {4.0, "agent gone"},
               {4.5, "watchdog level_hover"}, {6.0, "watchdog locked"}};
  SimSummary::Vehicle v2;
  v2.id = 2;
  v2.events = {{0.0, "agent ready"}};
  sim.vehicles = {v1, v2};
  score.sim = sim;
  LaunchRecord launch;
  launch.missed_ticks_max = 5;
  launch.children = {{"record", 0, false, 0}, {"agent-1", 0, true, 137}, {"agent-2", 1, false, 0}};
  // Through its file, as sblimp-launch hands it over.
  { std::ofstream(dir + "/launch.json") << LaunchJson(launch); }
  score.launch = ReadLaunchRecord(dir + "/launch.json");
  ASSERT_EQ(score.launch->children.size(), 3u);
  EXPECT_TRUE(score.launch->children[1].ended_early);
  EXPECT_EQ(score.launch->children[1].exit_code, 137);

  JudgeRun(db, &score);
  const Verdict& v = score.verdict;
  EXPECT_FALSE(v.clean);
  const std::string line = v.Line();
  for (const char* reason :
       {"agent-1 died during the run (code 137) and was not restarted",
        "vehicle 1: the world's watchdog stopped its rotors at 6.00 s (agent lost at 4.00 s)",
        "vehicle 1: its agent was lost at 4.00 s and never came back",
        "vehicle 2: its supervisor latched the motors off at 5.00 s (geofence)",
        "3 samples lost from the recording (GroundTruth 3; tolerated 0)",
        "the recorder restarted 1x: 2.50 s not recorded (tolerated 0)"})
    EXPECT_NE(line.find(reason), std::string::npos) << reason << "\n" << line;
  EXPECT_EQ(v.reasons.size(), 6u) << line;
  EXPECT_NE(line.find("2 missed lockstep ticks (tolerated 5)"), std::string::npos) << line;
  EXPECT_NE(line.find("agent-2 restarted 1x"), std::string::npos) << line;
  ASSERT_EQ(score.vehicles.size(), 2u);
  const VehicleTimeline& t1 = score.vehicles[0].timeline;
  EXPECT_EQ(t1.agent_lost_s, 4.0);
  EXPECT_TRUE(std::isnan(t1.agent_back_s));
  EXPECT_EQ(t1.watchdog_hold_s, 4.5);
  EXPECT_EQ(t1.watchdog_stop_s, 6.0);
  EXPECT_EQ(t1.lost_samples, 3);
  EXPECT_TRUE(score.vehicles[1].timeline.flagged());
  EXPECT_EQ(score.vehicles[1].timeline.latched_reason, "geofence");
  const std::string table = SummaryTable(score);
  EXPECT_EQ(line.rfind("verdict: FAILED: ", 0), 0u) << line;
  EXPECT_NE(table.find("GroundTruth"), std::string::npos) << table;
  const std::string json = SummaryJson(score);
  EXPECT_NE(json.find("\"verdict\": {\"clean\": false"), std::string::npos) << json;
  EXPECT_NE(json.find("\"watchdog_stop_s\": 6,"), std::string::npos) << json;

  // The same recording with a tolerance for everything it lost, no launch
  // record and a clean world: only what the recording itself shows.
  RunScore plain = ScoreRecording(db, ScoreOptions{});
  JudgeRun(db, &plain);
  EXPECT_FALSE(plain.verdict.clean);  // the gap, the latch and the outage stay
  EXPECT_EQ(plain.verdict.reasons.size(), 3u) << plain.verdict.Line();
  fs::remove_all(dir);
}

}  // namespace
}  // namespace sblimp::report
