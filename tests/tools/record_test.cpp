// sblimp_record: a recording made in-process while writers in two vehicle
// partitions (and "swarm") publish reads back with the right rows, values,
// writers and the seq gap.

#include "sblimp/record/recorder.h"

#include <gtest/gtest.h>
#include <sqlite3.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <thread>
#include <vector>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include "../idl/dds_test_support.h"
#include "sblimp/dds/dds.h"
#include "sblimp/record/record_db.h"
#include "sblimp/record/sample_json.h"

namespace sblimp::record {
namespace {

using namespace std::chrono_literals;
using dds::testing::TestDomain;
using dds::testing::WaitUntil;

enum Offset : int { kTwoVehiclesOffset = 0, kRealtimeOffset, kManyVehiclesOffset, kCliOffset, kAppendOffset };

std::string TempFile(const char* name) {
  const std::string path = ::testing::TempDir() + "sblimp_record_" + name + "_" +
                           std::to_string(::getpid()) + ".sqlite";
  std::remove(path.c_str());
  return path;
}

// Runs a Recorder on its own thread until destroyed.
class RecorderThread {
 public:
  explicit RecorderThread(RecorderOptions options)
      : recorder_(std::move(options)), thread_([this] { recorder_.Run(stop_); }) {}
  ~RecorderThread() { Stop(); }
  void Stop() {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
  }
  Recorder& recorder() { return recorder_; }

 private:
  std::atomic<bool> stop_{false};
  Recorder recorder_;
  std::thread thread_;
};

sblimp_GroundTruth Truth(std::uint16_t vehicle, std::int64_t stamp_ns, double x) {
  sblimp_GroundTruth s{};
  s.vehicle_id = vehicle;
  s.header.stamp_ns = stamp_ns;
  s.p_WB = {x, 2.0 * x, 1.0};
  s.q_WB = {1.0, 0.0, 0.0, 0.0};
  s.thrust_N[0] = 0.01;
  s.thrust_N[3] = 0.04;
  s.buoyancy_N = 0.5;
  s.wind_W = {0.1, 0.0, 0.0};
  return s;
}

TEST(Recorder, TwoVehiclesSeveralTopicsAndAGap) {
  const dds_domainid_t domain = TestDomain(kTwoVehiclesOffset);
  const std::string path = TempFile("two");
  RecorderOptions options;
  options.out_path = path;
  options.domain = domain;
  options.argv = "record_test";
  options.commit_period = 20ms;
  auto rec = std::make_unique<RecorderThread>(options);

  using dds::Publisher;
  using dds::RunMode;
  dds::Participant world(domain);
  Publisher v1(world, dds::VehiclePartition(1));
  Publisher v2(world, dds::VehiclePartition(2));
  Publisher swarm(world, dds::kSwarmPartition);
  dds::Topic<sblimp_GroundTruth> truth_topic(world);
  dds::Topic<sblimp_MocapPose> mocap_topic(world);
  dds::Topic<sblimp_StateEstimate> state_topic(world);
  dds::Topic<sblimp_Mission> mission_topic(world);
  dds::Topic<sblimp_EmergencyStop> estop_topic(world);
  const auto sensor = dds::TopicQos<sblimp_GroundTruth>(RunMode::kLockstep);
  dds::Writer<sblimp_GroundTruth> truth1(v1, truth_topic, sensor);
  dds::Writer<sblimp_GroundTruth> truth2(v2, truth_topic, sensor);
  dds::Writer<sblimp_MocapPose> mocap1(v1, mocap_topic, sensor);
  dds::Writer<sblimp_StateEstimate> state2(v2, state_topic,
                                           dds::TopicQos<sblimp_StateEstimate>(RunMode::kLockstep));
  dds::Writer<sblimp_Mission> mission1(v1, mission_topic,
                                       dds::TopicQos<sblimp_Mission>(RunMode::kLockstep));
  dds::Writer<sblimp_EmergencyStop> estop(swarm, estop_topic,
                                          dds::TopicQos<sblimp_EmergencyStop>(RunMode::kLockstep));
  ASSERT_TRUE(WaitUntil([&] {
    return truth1.matched_readers() == 1 && truth2.matched_readers() == 1 &&
           mocap1.matched_readers() == 1 && state2.matched_readers() == 1 &&
           mission1.matched_readers() == 1 && estop.matched_readers() == 1;
  }));

  for (int i = 0; i < 5; ++i) {
    sblimp_GroundTruth s = Truth(1, 1000 * (i + 1), 0.1 * i);
    ASSERT_EQ(truth1.write(s), DDS_RETCODE_OK);
  }
  // Vehicle 2: seq 1, 2, then 5 (3 and 4 lost).
  for (std::uint64_t seq : {1u, 2u, 5u}) {
    sblimp_GroundTruth s = Truth(2, static_cast<std::int64_t>(seq) * 1000, -1.0 * static_cast<double>(seq));
    s.header.seq = seq;
    ASSERT_EQ(truth2.write_as_is(s), DDS_RETCODE_OK);
  }
  for (int i = 0; i < 3; ++i) {
    sblimp_MocapPose pose{};
    pose.vehicle_id = 1;
    pose.header.stamp_ns = 500 + i;
    pose.frame_number = static_cast<std::uint32_t>(100 + i);
    pose.tracking_valid = (i != 1);
    pose.q_WB.w = 1.0;
    ASSERT_EQ(mocap1.write(pose), DDS_RETCODE_OK);
  }
  sblimp_StateEstimate state{};
  state.vehicle_id = 2;
  state.tick = 77;
  state.covariance_diag[12] = 0.25;
  state.status = sblimp_ESTIMATOR_STATUS_OK;
  ASSERT_EQ(state2.write(state), DDS_RETCODE_OK);
  sblimp_Waypoint points[2] = {{{0, 0, 1}, 0.0, 0.0}, {{1, 0, 1}, 0.5, 0.0}};
  sblimp_Mission mission{};
  mission.vehicle_id = 1;
  mission.mission_id = 9;
  mission.kind = sblimp_MISSION_KIND_WAYPOINTS;
  mission.speed_start_mps = mission.speed_end_mps = 0.2;
  dds::BorrowSequence(mission.waypoints, points, 2);
  ASSERT_EQ(mission1.write(mission), DDS_RETCODE_OK);
  sblimp_EmergencyStop stop{};
  stop.engaged = true;
  std::strcpy(stop.issuer, "record_test");
  std::strcpy(stop.reason, "say \"stop\"");
  ASSERT_EQ(estop.write(stop), DDS_RETCODE_OK);

  constexpr std::uint64_t kRows = 5 + 3 + 3 + 1 + 1 + 1;
  ASSERT_TRUE(WaitUntil([&] { return rec->recorder().rows() >= kRows; }))
      << rec->recorder().rows();
  rec->Stop();
  EXPECT_EQ(rec->recorder().stats().rows, kRows);
  EXPECT_EQ(rec->recorder().stats().gaps, 1u);
  rec.reset();

  RecordDb db(path);
  EXPECT_EQ(db.CountRows("GroundTruth"), 8);
  EXPECT_EQ(db.CountRows("sblimp_GroundTruth", 1), 5);
  EXPECT_EQ(db.CountRows("GroundTruth", 2), 3);
  EXPECT_EQ(db.CountRows("MocapPose", 1), 3);
  EXPECT_EQ(db.CountRows("MocapPose", 2), 0);
  EXPECT_EQ(db.CountRows("StateEstimate"), 1);
  EXPECT_EQ(db.CountRows("Mission"), 1);
  EXPECT_EQ(db.CountRows("EmergencyStop"), 1);
  EXPECT_EQ(db.CountRows("Imu"), 0);
  EXPECT_EQ(db.CountRows("NoSuchTopic"), 0);
  EXPECT_EQ(db.Topics().size(), 17u);
  EXPECT_EQ(db.CountRowsPerTopic().at("GroundTruth"), 8);
  EXPECT_EQ(db.Vehicles("GroundTruth"), (std::vector<std::uint16_t>{1, 2}));

  // Values, in stamp order.
  std::vector<GroundTruthRow> rows;
  db.ForEachGroundTruth(1, [&](const GroundTruthRow& r) {
    rows.push_back(r);
    return true;
  });
  ASSERT_EQ(rows.size(), 5u);
  for (std::size_t i = 0; i < rows.size(); ++i) {
    EXPECT_EQ(rows[i].vehicle_id, 1);
    EXPECT_EQ(rows[i].seq, i + 1);
    EXPECT_EQ(rows[i].stamp_ns, static_cast<std::int64_t>(1000 * (i + 1)));
    EXPECT_DOUBLE_EQ(rows[i].p_WB[0], 0.1 * static_cast<double>(i));
    EXPECT_DOUBLE_EQ(rows[i].p_WB[1], 0.2 * static_cast<double>(i));
    EXPECT_EQ(rows[i].q_WB[0], 1.0);
    EXPECT_EQ(rows[i].thrust_N[3], 0.04);
    EXPECT_EQ(rows[i].buoyancy_N, 0.5);
    EXPECT_EQ(rows[i].wind_W[0], 0.1);
    EXPECT_GT(rows[i].recv_ns, 0);
  }
  int seen = 0;
  db.ForEachGroundTruth(2, [&](const GroundTruthRow&) { return ++seen < 2; });
  EXPECT_EQ(seen, 2);  // stopped early

  std::vector<std::vector<double>> poses;
  db.ForEachRow("MocapPose", 1, {"frame_number", "tracking_valid", "q_WB_w"},
                [&](const std::vector<double>& r) {
                  poses.push_back(r);
                  return true;
                });
  ASSERT_EQ(poses.size(), 3u);
  EXPECT_EQ(poses[1], (std::vector<double>{101, 0, 1}));
  EXPECT_THROW(db.ForEachRow("MocapPose", 1, {"no_such_column"},
                             [](const std::vector<double>&) { return true; }),
               RecordError);
  std::vector<double> st;
  db.ForEachRow("StateEstimate", std::nullopt, {"tick", "covariance_diag_12", "status"},
                [&](const std::vector<double>& r) {
                  st = r;
                  return true;
                });
  EXPECT_EQ(st, (std::vector<double>{77, 0.25, sblimp_ESTIMATOR_STATUS_OK}));

  // The gap, and only that one.
  const std::vector<GapRow> gaps = db.Gaps();
  ASSERT_EQ(gaps.size(), 1u);
  EXPECT_EQ(gaps[0].topic, "GroundTruth");
  ASSERT_TRUE(gaps[0].vehicle.has_value());
  EXPECT_EQ(*gaps[0].vehicle, 2);
  EXPECT_EQ(gaps[0].expected_seq, 3u);
  EXPECT_EQ(gaps[0].got_seq, 5u);

  // Text columns, the unkeyed topic's NULL vehicle, the writers.
  sqlite3* h = db.handle();
  sqlite3_stmt* q = nullptr;
  ASSERT_EQ(sqlite3_prepare_v2(h, "SELECT vehicle_id IS NULL, issuer, reason, engaged FROM EmergencyStop",
                               -1, &q, nullptr),
            SQLITE_OK);
  ASSERT_EQ(sqlite3_step(q), SQLITE_ROW);
  EXPECT_EQ(sqlite3_column_int(q, 0), 1);
  EXPECT_STREQ(reinterpret_cast<const char*>(sqlite3_column_text(q, 1)), "record_test");
  EXPECT_STREQ(reinterpret_cast<const char*>(sqlite3_column_text(q, 2)), "say \"stop\"");
  EXPECT_EQ(sqlite3_column_int(q, 3), 1);
  sqlite3_finalize(q);
  ASSERT_EQ(sqlite3_prepare_v2(h, "SELECT waypoints, mission_id FROM Mission", -1, &q, nullptr),
            SQLITE_OK);
  ASSERT_EQ(sqlite3_step(q), SQLITE_ROW);
  EXPECT_STREQ(reinterpret_cast<const char*>(sqlite3_column_text(q, 0)),
               "[{\"p_W\":{\"x\":0,\"y\":0,\"z\":1},\"yaw_rad\":0,\"hold_s\":0},"
               "{\"p_W\":{\"x\":1,\"y\":0,\"z\":1},\"yaw_rad\":0.5,\"hold_s\":0}]");
  EXPECT_EQ(sqlite3_column_int(q, 1), 9);
  sqlite3_finalize(q);
  ASSERT_EQ(sqlite3_prepare_v2(h, "SELECT COUNT(DISTINCT writer) FROM GroundTruth", -1, &q, nullptr),
            SQLITE_OK);
  ASSERT_EQ(sqlite3_step(q), SQLITE_ROW);
  EXPECT_EQ(sqlite3_column_int(q, 0), 2);
  sqlite3_finalize(q);

  const auto meta = db.Meta();
  EXPECT_EQ(meta.at("domain"), std::to_string(domain));
  EXPECT_EQ(meta.at("mode"), "lockstep");
  EXPECT_EQ(meta.at("argv"), "record_test");
  EXPECT_EQ(meta.at("rows"), std::to_string(kRows));
  EXPECT_EQ(meta.at("gaps"), "1");
  EXPECT_LE(std::stoll(meta.at("start_ns")), std::stoll(meta.at("end_ns")));
  std::remove(path.c_str());
}

TEST(Recorder, RealtimeModeMatchesBestEffortSensorWriters) {
  const dds_domainid_t domain = TestDomain(kRealtimeOffset);
  const std::string path = TempFile("realtime");
  RecorderOptions options;
  options.out_path = path;
  options.domain = domain;
  options.mode = dds::RunMode::kRealtime;
  auto rec = std::make_unique<RecorderThread>(options);

  dds::Participant world(domain);
  dds::Publisher v7(world, dds::VehiclePartition(7));
  dds::Topic<sblimp_Imu> topic(world);
  dds::Writer<sblimp_Imu> imu(v7, topic, dds::TopicQos<sblimp_Imu>(dds::RunMode::kRealtime));
  ASSERT_TRUE(WaitUntil([&] { return imu.matched_readers() == 1; }));
  sblimp_Imu s{};
  s.vehicle_id = 7;
  s.accel_B.z = 9.81;
  ASSERT_EQ(imu.write(s), DDS_RETCODE_OK);
  ASSERT_TRUE(WaitUntil([&] { return rec->recorder().rows() >= 1; }));
  rec.reset();
  RecordDb db(path);
  EXPECT_EQ(db.CountRows("Imu", 7), 1);
  EXPECT_EQ(db.Meta().at("mode"), "realtime");
  std::remove(path.c_str());
}

TEST(Recorder, KeepsUpWithManyVehiclesAndLosesNothing) {
  const dds_domainid_t domain = TestDomain(kManyVehiclesOffset);
  const std::string path = TempFile("many");
  RecorderOptions options;
  options.out_path = path;
  options.domain = domain;
  auto rec = std::make_unique<RecorderThread>(options);

  // 50 vehicles, 100 GroundTruth samples each, written as fast as possible
  // (a second of a 50-vehicle, 100 Hz world in a burst).
  constexpr int kVehicles = 50;
  constexpr int kSamples = 100;
  dds::Participant world(domain);
  dds::Topic<sblimp_GroundTruth> topic(world);
  const auto qos = dds::TopicQos<sblimp_GroundTruth>(dds::RunMode::kLockstep);
  std::vector<std::unique_ptr<dds::Publisher>> pubs;
  std::vector<std::unique_ptr<dds::Writer<sblimp_GroundTruth>>> writers;
  for (int v = 0; v < kVehicles; ++v) {
    pubs.push_back(std::make_unique<dds::Publisher>(world, dds::VehiclePartition(static_cast<std::uint16_t>(v))));
    writers.push_back(std::make_unique<dds::Writer<sblimp_GroundTruth>>(*pubs.back(), topic, qos));
  }
  ASSERT_TRUE(WaitUntil([&] {
    for (auto& w : writers)
      if (w->matched_readers() != 1) return false;
    return true;
  }));
  for (int k = 0; k < kSamples; ++k) {
    for (int v = 0; v < kVehicles; ++v) {
      sblimp_GroundTruth s = Truth(static_cast<std::uint16_t>(v), std::int64_t{k} * 10'000'000, k);
      ASSERT_EQ(writers[static_cast<std::size_t>(v)]->write(s), DDS_RETCODE_OK);
    }
  }
  constexpr std::uint64_t kRows = kVehicles * kSamples;
  EXPECT_TRUE(WaitUntil([&] { return rec->recorder().rows() >= kRows; }, 20s))
      << rec->recorder().rows();
  rec.reset();
  RecordDb db(path);
  EXPECT_EQ(db.CountRows("GroundTruth"), static_cast<std::int64_t>(kRows));
  EXPECT_TRUE(db.Gaps().empty());
  std::remove(path.c_str());
}

// The binary: SIGTERM commits what it holds and closes the file cleanly.
TEST(RecordCli, SigtermFlushesAndClosesTheFile) {
  const dds_domainid_t domain = TestDomain(kCliOffset);
  const std::string path = TempFile("cli");
  const std::string domain_text = std::to_string(domain);
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    execl(SBLIMP_RECORD_PATH, SBLIMP_RECORD_PATH, "--out", path.c_str(), "--domain",
          domain_text.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  dds::Participant world(domain);
  dds::Topic<sblimp_SimStatus> topic(world);
  dds::Publisher swarm(world, dds::kSwarmPartition);
  dds::Writer<sblimp_SimStatus> writer(swarm, topic,
                                       dds::TopicQos<sblimp_SimStatus>(dds::RunMode::kLockstep));
  sblimp_SimStatus status{};
  status.mode = sblimp_SIM_MODE_LOCKSTEP;
  status.vehicle_count = 12;
  std::strcpy(status.world, "arena.yaml");
  ASSERT_EQ(writer.write(status), DDS_RETCODE_OK);  // latched: reaches it whenever it joins
  ASSERT_TRUE(WaitUntil([&] { return writer.matched_readers() == 1; }, 10s));
  std::this_thread::sleep_for(300ms);  // a commit period or three
  ASSERT_EQ(kill(pid, SIGTERM), 0);
  int wstatus = 0;
  ASSERT_EQ(waitpid(pid, &wstatus, 0), pid);
  ASSERT_TRUE(WIFEXITED(wstatus));
  EXPECT_EQ(WEXITSTATUS(wstatus), 0);

  RecordDb db(path);
  EXPECT_EQ(db.CountRows("SimStatus"), 1);
  std::vector<double> row;
  db.ForEachRow("SimStatus", std::nullopt, {"mode", "vehicle_count"},
                [&](const std::vector<double>& r) {
                  row = r;
                  return true;
                });
  EXPECT_EQ(row, (std::vector<double>{sblimp_SIM_MODE_LOCKSTEP, 12}));
  EXPECT_NE(db.Meta().at("argv").find("--domain " + domain_text), std::string::npos);
  EXPECT_EQ(db.Meta().count("end_ns"), 1u);
  std::remove(path.c_str());
}

TEST(Recorder, RefusesToOverwriteAndReadsOnlyRecordings) {
  const std::string path = TempFile("exists");
  {
    std::FILE* f = std::fopen(path.c_str(), "w");
    ASSERT_NE(f, nullptr);
    std::fputs("not a database", f);
    std::fclose(f);
  }
  RecorderOptions options;
  options.out_path = path;
  options.domain = TestDomain(kTwoVehiclesOffset);
  EXPECT_THROW(Recorder recorder(options), RecordError);
  EXPECT_THROW(RecordDb db(path), RecordError);
  std::remove(path.c_str());
}

// A restarted recorder goes on with its file: the rows of before stay,
// the time between is an outage, and the totals add up.
TEST(Recorder, AppendKeepsTheRowsAndRecordsTheOutage) {
  const dds_domainid_t domain = TestDomain(kAppendOffset);
  const std::string path = TempFile("append");
  RecorderOptions options;
  options.out_path = path;
  options.domain = domain;
  dds::Participant world(domain);
  dds::Topic<sblimp_GroundTruth> topic(world);
  dds::Publisher pub(world, dds::VehiclePartition(1));
  dds::Writer<sblimp_GroundTruth> writer(pub, topic, dds::TopicQos<sblimp_GroundTruth>(dds::RunMode::kLockstep));
  auto record_two = [&](std::int64_t first_stamp) {
    RecorderThread r(options);
    ASSERT_TRUE(WaitUntil([&] { return writer.matched_readers() == 1; }));
    for (std::int64_t k = 0; k < 2; ++k) {
      sblimp_GroundTruth g = Truth(1, first_stamp + k, 0.1);
      ASSERT_EQ(writer.write(g), DDS_RETCODE_OK);
    }
    ASSERT_TRUE(WaitUntil([&] { return r.recorder().rows() >= 2; }));
  };
  record_two(0);
  EXPECT_THROW(Recorder again(options), RecordError) << "neither --force nor --append";
  options.append = true;
  record_two(100);
  RecordDb db(path);
  EXPECT_EQ(db.CountRows("GroundTruth", 1), 4);
  const auto meta = db.Meta();
  EXPECT_EQ(meta.at("restarts"), "1");
  EXPECT_EQ(meta.at("rows"), "4");
  EXPECT_EQ(meta.at("gaps"), "0") << "the writer's seq 3 after the restart is no gap: the outage says it";
  EXPECT_EQ(meta.count("start_ns"), 1u);
  sqlite3* raw = db.handle();
  sqlite3_stmt* q = nullptr;
  ASSERT_EQ(sqlite3_prepare_v2(raw, "SELECT start_ns, end_ns, why FROM outages", -1, &q, nullptr), SQLITE_OK);
  ASSERT_EQ(sqlite3_step(q), SQLITE_ROW);
  EXPECT_LT(sqlite3_column_int64(q, 0), sqlite3_column_int64(q, 1));
  EXPECT_STREQ(reinterpret_cast<const char*>(sqlite3_column_text(q, 2)), "recorder restarted");
  EXPECT_EQ(sqlite3_step(q), SQLITE_DONE);
  sqlite3_finalize(q);
  EXPECT_EQ(db.Topics().size(), 17u) << "outages is no topic";
  std::remove(path.c_str());
}

// A recording from before ContactEvent gained part_a and part_b (appended
// to the IDL): --append adds the two columns, the old row keeps its values
// and reads NULL there, and a new sample lands with its parts.
TEST(Recorder, AppendToAnOlderSchemaAddsTheAppendedColumns) {
  const dds_domainid_t domain = TestDomain(kAppendOffset);
  const std::string path = TempFile("older_schema");
  {
    sqlite3* old = nullptr;
    ASSERT_EQ(sqlite3_open(path.c_str(), &old), SQLITE_OK);
    const char* sql =
        "CREATE TABLE ContactEvent (recv_ns INTEGER NOT NULL, source_ns INTEGER, writer TEXT "
        "NOT NULL, seq INTEGER, stamp_ns INTEGER, vehicle_id INTEGER, contact_id INTEGER, "
        "body_a_kind INTEGER, body_a_id INTEGER, body_b_kind INTEGER, body_b_id INTEGER, "
        "point_W_x REAL, point_W_y REAL, point_W_z REAL, normal_W_x REAL, normal_W_y REAL, "
        "normal_W_z REAL, normal_speed_mps REAL, impulse_Ns REAL);"
        "INSERT INTO ContactEvent VALUES (1, 1, 'w', 1, 5, 3, 7, 0, 3, 1, 0, 0, 0, 0, 0, 0, 1, "
        "0.2, 0.01);";
    ASSERT_EQ(sqlite3_exec(old, sql, nullptr, nullptr, nullptr), SQLITE_OK);
    sqlite3_close(old);
  }
  RecorderOptions options;
  options.out_path = path;
  options.domain = domain;
  options.append = true;
  dds::Participant world(domain);
  dds::Topic<sblimp_ContactEvent> topic(world);
  dds::Publisher pub(world, dds::VehiclePartition(3));
  dds::Writer<sblimp_ContactEvent> writer(
      pub, topic, dds::TopicQos<sblimp_ContactEvent>(dds::RunMode::kLockstep));
  {
    RecorderThread r(options);
    ASSERT_TRUE(WaitUntil([&] { return writer.matched_readers() == 1; }));
    sblimp_ContactEvent e{};
    e.vehicle_id = 3;
    e.contact_id = 8;
    e.body_a = {sblimp_BODY_KIND_VEHICLE, 3};
    e.body_b = {sblimp_BODY_KIND_OBSTACLE, 0};
    e.part_a = sblimp_VEHICLE_PART_GONDOLA;
    e.part_b = sblimp_VEHICLE_PART_NONE;
    ASSERT_EQ(writer.write(e), DDS_RETCODE_OK);
    ASSERT_TRUE(WaitUntil([&] { return r.recorder().rows() >= 1; }));
  }
  RecordDb db(path);
  EXPECT_EQ(db.CountRows("ContactEvent", 3), 2);
  sqlite3_stmt* q = nullptr;
  ASSERT_EQ(sqlite3_prepare_v2(db.handle(),
                               "SELECT contact_id, normal_speed_mps, part_a, part_b FROM "
                               "ContactEvent ORDER BY contact_id",
                               -1, &q, nullptr),
            SQLITE_OK);
  ASSERT_EQ(sqlite3_step(q), SQLITE_ROW);  // the older row
  EXPECT_EQ(sqlite3_column_int64(q, 0), 7);
  EXPECT_DOUBLE_EQ(sqlite3_column_double(q, 1), 0.2);
  EXPECT_EQ(sqlite3_column_type(q, 2), SQLITE_NULL);
  EXPECT_EQ(sqlite3_column_type(q, 3), SQLITE_NULL);
  ASSERT_EQ(sqlite3_step(q), SQLITE_ROW);  // the new one
  EXPECT_EQ(sqlite3_column_int64(q, 0), 8);
  EXPECT_EQ(sqlite3_column_int64(q, 2), sblimp_VEHICLE_PART_GONDOLA);
  EXPECT_EQ(sqlite3_column_int64(q, 3), sblimp_VEHICLE_PART_NONE);
  EXPECT_EQ(sqlite3_step(q), SQLITE_DONE);
  sqlite3_finalize(q);
  std::remove(path.c_str());
}

TEST(SampleJson, EscapesTextAndPrintsNonFiniteAsNull) {
  sblimp_EmergencyStop stop{};
  std::strcpy(stop.reason, "a\"b\\c\n");
  stop.header.seq = 3;
  EXPECT_EQ(ToJson(stop),
            "{\"topic\":\"EmergencyStop\",\"header\":{\"stamp_ns\":0,\"seq\":3},"
            "\"engaged\":false,\"issuer\":\"\",\"reason\":\"a\\\"b\\\\c\\n\"}");
  sblimp_RotorCommand cmd{};
  cmd.vehicle_id = 4;
  cmd.thrust_N[1] = std::nan("");
  cmd.thrust_N[2] = 0.125;
  EXPECT_EQ(ToJson(cmd),
            "{\"topic\":\"RotorCommand\",\"vehicle_id\":4,\"header\":{\"stamp_ns\":0,\"seq\":0},"
            "\"tick\":0,\"thrust_N\":[0,null,0.125,0],\"armed\":false}");
}

}  // namespace
}  // namespace sblimp::record
