// sblimp-sim's DDS shell in process.
//  - What it writes per tick, in lockstep with no agent (so it never
//    waits). The SensorTick goes out first; the per-sample topics must then
//    carry exactly its samples under the same Header.seq, and the Tick must
//    list exactly those seqs (plus the ground truth), or the recorder's
//    copy and the agent's input would disagree.
//  - The start: a vehicle whose agent says ready is waited for until that
//    agent's tick reader is matched too (another participant's reader, a
//    recorder's, does not count), so the agent sees tick 0.

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cstring>
#include <map>
#include <string>
#include <thread>
#include <vector>

#include "../../idl/dds_test_support.h"
#include "sblimp/config/swarm_config.h"
#include "sblimp/dds/dds.h"
#include "sblimp/physics/simulation.h"
#include "sblimp/physics/world_config.h"
#include "sim_node.h"
#include "sim_topics.h"

namespace sblimp::sim {
namespace {

using dds::testing::TestDomain;
using dds::testing::WaitUntil;

// Domains 105, 106 and 109 (107-108 are world_guard_test's).
enum Offset : int { kSensorTickOffset = 0, kReadyOffset = 1, kRecorderOffset = 4 };

// Every sample of one topic in one vehicle's partition, taken until `count`
// arrived or patience ran out.
template <typename T>
std::vector<T> TakeAll(dds::Reader<T>& reader, std::size_t count) {
  std::vector<T> all;
  dds::SampleBuffer<T> buffer(64);
  WaitUntil([&] {
    while (reader.take(buffer) > 0)
      for (const T& s : buffer) {
        T copy;
        std::memcpy(&copy, &s, sizeof copy);  // flat types: no sequences
        all.push_back(copy);
      }
    return all.size() >= count;
  });
  return all;
}

bool SameMocap(const sblimp_MocapPose& a, const sblimp_MocapPose& b) {
  return a.header.seq == b.header.seq && a.header.stamp_ns == b.header.stamp_ns &&
         a.vehicle_id == b.vehicle_id && a.p_WB.x == b.p_WB.x && a.p_WB.y == b.p_WB.y &&
         a.p_WB.z == b.p_WB.z && a.q_WB.w == b.q_WB.w && a.q_WB.x == b.q_WB.x &&
         a.q_WB.y == b.q_WB.y && a.q_WB.z == b.q_WB.z && a.capture_ns == b.capture_ns &&
         a.frame_number == b.frame_number && a.tracking_valid == b.tracking_valid &&
         a.marker_error_m == b.marker_error_m;
}

bool SameImu(const sblimp_Imu& a, const sblimp_Imu& b) {
  return a.header.seq == b.header.seq && a.header.stamp_ns == b.header.stamp_ns &&
         a.vehicle_id == b.vehicle_id && a.gyro_B.x == b.gyro_B.x && a.gyro_B.y == b.gyro_B.y &&
         a.gyro_B.z == b.gyro_B.z && a.accel_B.x == b.accel_B.x &&
         a.accel_B.y == b.accel_B.y && a.accel_B.z == b.accel_B.z;
}

// The seam's ContactEvent names each body's part as the world does; an
// obstacle's part is NONE.
TEST(SimNodeTopics, ContactEventCarriesThePartsOfBothBodies) {
  physics::ContactEvent c;
  c.a = {physics::BodyRef::Kind::kBlimp, 4};
  c.b = {physics::BodyRef::Kind::kBlimp, 9};
  c.part_a = physics::VehiclePart::kGondola;
  c.part_b = physics::VehiclePart::kBalloon;
  c.closing_speed_mps = 0.25;
  sblimp_ContactEvent s{};
  ToContactEvent(4, 11, 1'000'000, c, &s);
  EXPECT_EQ(s.body_a.kind, sblimp_BODY_KIND_VEHICLE);
  EXPECT_EQ(s.body_b.id, 9u);
  EXPECT_EQ(s.part_a, sblimp_VEHICLE_PART_GONDOLA);
  EXPECT_EQ(s.part_b, sblimp_VEHICLE_PART_BALLOON);
  EXPECT_EQ(s.normal_speed_mps, 0.25);
  // Blimp 9's report of the same contact: it is body_a, with its own part,
  // and the normal points at it.
  c.normal_W = Eigen::Vector3d(1, 0, 0);
  ToContactEvent(9, 11, 1'000'000, c, &s);
  EXPECT_EQ(s.vehicle_id, 9u);
  EXPECT_EQ(s.body_a.id, 9u);
  EXPECT_EQ(s.body_b.id, 4u);
  EXPECT_EQ(s.part_a, sblimp_VEHICLE_PART_BALLOON);
  EXPECT_EQ(s.part_b, sblimp_VEHICLE_PART_GONDOLA);
  EXPECT_EQ(s.normal_W.x, -1.0);
  EXPECT_EQ(s.normal_speed_mps, 0.25);
  c.b = {physics::BodyRef::Kind::kObstacle, 0};
  c.part_b = physics::VehiclePart::kNone;
  ToContactEvent(4, 12, 1'000'000, c, &s);
  EXPECT_EQ(s.body_b.kind, sblimp_BODY_KIND_OBSTACLE);
  EXPECT_EQ(s.part_b, sblimp_VEHICLE_PART_NONE);
}

TEST(SimNodeTopics, SensorTickSamplesAreThePerSampleTopicsAndTheTickListsThem) {
  const config::SwarmConfig swarm =
      config::LoadSwarmConfig(std::string(SBLIMP_SWARMS_DIR) + "/empty_one.yaml");
  const physics::WorldConfig world = physics::LoadWorldConfig(swarm.world_path);
  physics::Simulation simulation(world, physics::SimulatedBlimps(swarm), 7);
  ASSERT_GE(simulation.num_vehicles(), 1u);
  const auto id = static_cast<std::uint16_t>(physics::SimulatedBlimps(swarm).front().id);

  const dds_domainid_t domain = TestDomain(kSensorTickOffset);
  dds::Participant world_side(domain);
  dds::Participant agent_side(domain);
  const dds::RunMode mode = dds::RunMode::kLockstep;
  dds::Topic<sblimp_SensorTick> sensor_tick_topic(agent_side);
  dds::Topic<sblimp_Tick> tick_topic(agent_side);
  dds::Topic<sblimp_MocapPose> mocap_topic(agent_side);
  dds::Topic<sblimp_Imu> imu_topic(agent_side);
  dds::Subscriber sub(agent_side, dds::VehiclePartition(id));
  // Keep-all, as the recorder reads: every sample of the run stays.
  dds::Reader<sblimp_SensorTick> sensor_ticks(
      sub, sensor_tick_topic, dds::RecorderQos(dds::TopicQos<sblimp_SensorTick>(mode)));
  dds::Reader<sblimp_Tick> ticks(sub, tick_topic,
                                 dds::RecorderQos(dds::TopicQos<sblimp_Tick>(mode)));
  dds::Reader<sblimp_MocapPose> mocap(sub, mocap_topic,
                                      dds::RecorderQos(dds::TopicQos<sblimp_MocapPose>(mode)));
  dds::Reader<sblimp_Imu> imu(sub, imu_topic, dds::RecorderQos(dds::TopicQos<sblimp_Imu>(mode)));

  SimNodeOptions options;
  options.mode = SimMode::kLockstep;
  options.ready_timeout = std::chrono::milliseconds(0);  // no agent: never waits
  SimNode node(world_side, simulation, options);
  ASSERT_TRUE(WaitUntil([&] {
    return sensor_ticks.matched_writers() == 1 && ticks.matched_writers() == 1 &&
           mocap.matched_writers() == 1 && imu.matched_writers() == 1;
  }));
  const std::atomic<bool> stop{false};
  const SimRunSummary summary = node.Run(200'000'000, stop);  // 0.2 s: 20 ticks
  ASSERT_GE(summary.ticks, 20u);

  // The SensorTicks, with their sequences copied out of the loan.
  std::vector<std::uint64_t> tick_of;
  std::vector<std::vector<sblimp_MocapPose>> inline_mocap;
  std::vector<std::vector<sblimp_Imu>> inline_imu;
  dds::SampleBuffer<sblimp_SensorTick> buffer(64);
  WaitUntil([&] {
    while (sensor_ticks.take(buffer) > 0)
      for (const sblimp_SensorTick& t : buffer) {
        EXPECT_EQ(t.vehicle_id, id);
        tick_of.push_back(t.tick_index);
        inline_mocap.emplace_back(t.mocap._buffer, t.mocap._buffer + t.mocap._length);
        inline_imu.emplace_back(t.imu._buffer, t.imu._buffer + t.imu._length);
      }
    return tick_of.size() >= summary.ticks;
  });
  ASSERT_GE(tick_of.size(), summary.ticks);

  std::size_t n_mocap = 0, n_imu = 0;
  for (std::size_t k = 0; k < tick_of.size(); ++k) {
    EXPECT_EQ(tick_of[k], k) << "SensorTicks in order, none lost";
    n_mocap += inline_mocap[k].size();
    n_imu += inline_imu[k].size();
  }
  EXPECT_GT(n_mocap, 0u);
  EXPECT_GT(n_imu, 4 * tick_of.size()) << "500 Hz IMU at 100 Hz control";

  const std::vector<sblimp_MocapPose> mocap_all = TakeAll(mocap, n_mocap);
  const std::vector<sblimp_Imu> imu_all = TakeAll(imu, n_imu);
  ASSERT_EQ(mocap_all.size(), n_mocap);
  ASSERT_EQ(imu_all.size(), n_imu);
  std::map<std::uint64_t, sblimp_MocapPose> mocap_by_seq;
  for (const auto& m : mocap_all) mocap_by_seq[m.header.seq] = m;
  std::map<std::uint64_t, sblimp_Imu> imu_by_seq;
  for (const auto& m : imu_all) imu_by_seq[m.header.seq] = m;

  // Each inline sample is on its own topic, same seq, same content.
  for (std::size_t k = 0; k < tick_of.size(); ++k) {
    for (const auto& m : inline_mocap[k]) {
      ASSERT_TRUE(mocap_by_seq.count(m.header.seq)) << "tick " << k;
      EXPECT_TRUE(SameMocap(m, mocap_by_seq[m.header.seq])) << "tick " << k;
    }
    for (const auto& m : inline_imu[k]) {
      ASSERT_TRUE(imu_by_seq.count(m.header.seq)) << "tick " << k;
      EXPECT_TRUE(SameImu(m, imu_by_seq[m.header.seq])) << "tick " << k;
    }
  }

  // Each Tick lists those seqs, in the order written, then the truth.
  std::map<std::uint64_t, std::vector<std::pair<int, std::uint64_t>>> listed_by_tick;
  dds::SampleBuffer<sblimp_Tick> tick_buffer(64);
  WaitUntil([&] {
    while (ticks.take(tick_buffer) > 0)
      for (const sblimp_Tick& t : tick_buffer) {
        auto& listed = listed_by_tick[t.tick_index];
        for (std::uint32_t i = 0; i < t.samples._length; ++i) {
          std::int32_t kind = 0;  // an enum from a topic: read as bits
          std::memcpy(&kind, &t.samples._buffer[i].kind, sizeof kind);
          listed.emplace_back(kind, t.samples._buffer[i].seq);
        }
      }
    return listed_by_tick.size() >= tick_of.size();
  });
  for (std::size_t k = 0; k < tick_of.size(); ++k) {
    ASSERT_TRUE(listed_by_tick.count(k)) << "tick " << k;
    std::vector<std::pair<int, std::uint64_t>> listed = listed_by_tick[k], expected;
    for (const auto& m : inline_mocap[k])
      expected.emplace_back(sblimp_SAMPLE_KIND_MOCAP_POSE, m.header.seq);
    for (const auto& m : inline_imu[k]) expected.emplace_back(sblimp_SAMPLE_KIND_IMU, m.header.seq);
    ASSERT_EQ(listed.size(), expected.size() + 1) << "tick " << k;
    EXPECT_EQ(listed.back().first, sblimp_SAMPLE_KIND_GROUND_TRUTH) << "tick " << k;
    listed.pop_back();
    EXPECT_EQ(listed, expected) << "tick " << k;
  }
}


TEST(SimNodeStart, AReadyAgentIsWaitedForUntilItsTickReaderIsMatched) {
  const config::SwarmConfig swarm =
      config::LoadSwarmConfig(std::string(SBLIMP_SWARMS_DIR) + "/empty_one.yaml");
  const physics::WorldConfig world = physics::LoadWorldConfig(swarm.world_path);
  physics::Simulation simulation(world, physics::SimulatedBlimps(swarm), 7);
  const auto id = static_cast<std::uint16_t>(physics::SimulatedBlimps(swarm).front().id);
  const dds::RunMode mode = dds::RunMode::kLockstep;

  const dds_domainid_t domain = TestDomain(kReadyOffset);
  dds::Participant world_side(domain);
  dds::Participant recorder_side(domain);
  dds::Participant agent_side(domain);
  // A recorder's SensorTick reader: matched from the start, and not the agent's.
  dds::Topic<sblimp_SensorTick> recorder_topic(recorder_side);
  dds::Subscriber recorder_sub(recorder_side, dds::VehiclePartition(id));
  dds::Reader<sblimp_SensorTick> recorded(
      recorder_sub, recorder_topic, dds::RecorderQos(dds::TopicQos<sblimp_SensorTick>(mode)));
  // The agent says ready before it has any tick reader.
  dds::Topic<sblimp_VehicleStatus> status_topic(agent_side);
  dds::Publisher agent_pub(agent_side, dds::VehiclePartition(id));
  dds::Writer<sblimp_VehicleStatus> status(agent_pub, status_topic,
                                           dds::TopicQos<sblimp_VehicleStatus>(mode));
  sblimp_VehicleStatus ready{};
  ready.vehicle_id = id;
  ready.ready = true;
  ASSERT_EQ(status.write(ready), DDS_RETCODE_OK);

  SimNodeOptions options;
  options.mode = SimMode::kLockstep;
  options.ready_timeout = std::chrono::milliseconds(10'000);
  options.tick_timeout = std::chrono::milliseconds(20);  // nobody answers
  SimNode node(world_side, simulation, options);
  ASSERT_TRUE(WaitUntil([&] { return recorded.matched_writers() == 1; }));
  const std::atomic<bool> stop{false};
  SimRunSummary summary;
  std::thread run([&] { summary = node.Run(30'000'000, stop); });  // 3 ticks

  // Long enough for the status to be seen: no tick yet.
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  dds::SampleBuffer<sblimp_SensorTick> buffer(8);
  EXPECT_EQ(recorded.take(buffer), 0) << "the world started before the agent could hear it";

  // The agent's reader appears: the world starts, and tick 0 reaches it.
  dds::Topic<sblimp_SensorTick> agent_topic(agent_side);
  dds::Subscriber agent_sub(agent_side, dds::VehiclePartition(id));
  dds::Reader<sblimp_SensorTick> agent_ticks(agent_sub, agent_topic,
                                             dds::TopicQos<sblimp_SensorTick>(mode));
  run.join();
  EXPECT_EQ(summary.ticks, 3u);
  std::vector<std::uint64_t> seen;
  WaitUntil([&] {
    while (agent_ticks.take(buffer) > 0)
      for (const sblimp_SensorTick& t : buffer) seen.push_back(t.tick_index);
    return seen.size() >= 3;
  });
  ASSERT_FALSE(seen.empty());
  EXPECT_EQ(seen.front(), 0u) << "the agent missed the first tick";
  EXPECT_EQ(summary.missed_ticks, 3) << "one miss per tick: the agent never answers";
}

// With await_recorder the world starts only once a reader of every
// partition (a recorder) is matched to each of its writers, so a recording
// whose discovery is slow (packet loss) still starts at tick 0.
TEST(SimNodeStart, AwaitsTheRecorderOnEveryWriter) {
  const config::SwarmConfig swarm =
      config::LoadSwarmConfig(std::string(SBLIMP_SWARMS_DIR) + "/empty_one.yaml");
  const physics::WorldConfig world = physics::LoadWorldConfig(swarm.world_path);
  physics::Simulation simulation(world, physics::SimulatedBlimps(swarm), 7);
  const dds::RunMode mode = dds::RunMode::kRealtime;
  const dds_domainid_t domain = TestDomain(kRecorderOffset);
  dds::Participant world_side(domain);
  dds::Participant recorder_side(domain);

  SimNodeOptions options;
  options.mode = SimMode::kRealtime;
  options.await_recorder = true;
  options.ready_timeout = std::chrono::milliseconds(20'000);
  SimNode node(world_side, simulation, options);
  const std::atomic<bool> stop{false};
  SimRunSummary summary;
  std::atomic<bool> done{false};
  std::thread run([&] {
    summary = node.Run(30'000'000, stop);  // 3 ticks
    done = true;
  });
  std::this_thread::sleep_for(std::chrono::milliseconds(1000));
  EXPECT_FALSE(done.load()) << "the world ran without its recorder";

  // The recorder's readers, all partitions, one topic after the other: the
  // world waits for the last one.
  dds::Subscriber all(recorder_side, dds::kAllPartitions);
  dds::Topic<sblimp_GroundTruth> truth_topic(recorder_side);
  dds::Reader<sblimp_GroundTruth> truth(all, truth_topic,
                                        dds::RecorderQos(dds::TopicQos<sblimp_GroundTruth>(mode)));
  dds::Topic<sblimp_Tick> tick_topic(recorder_side);
  dds::Reader<sblimp_Tick> ticks(all, tick_topic, dds::RecorderQos(dds::TopicQos<sblimp_Tick>(mode)));
  dds::Topic<sblimp_MocapPose> mocap_topic(recorder_side);
  dds::Reader<sblimp_MocapPose> mocap(all, mocap_topic,
                                      dds::RecorderQos(dds::TopicQos<sblimp_MocapPose>(mode)));
  dds::Topic<sblimp_Imu> imu_topic(recorder_side);
  dds::Reader<sblimp_Imu> imu(all, imu_topic, dds::RecorderQos(dds::TopicQos<sblimp_Imu>(mode)));
  dds::Topic<sblimp_ContactEvent> contact_topic(recorder_side);
  dds::Reader<sblimp_ContactEvent> contacts(
      all, contact_topic, dds::RecorderQos(dds::TopicQos<sblimp_ContactEvent>(mode)));
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  EXPECT_FALSE(done.load()) << "the world started before the recorder read SimStatus";
  dds::Topic<sblimp_SimStatus> status_topic(recorder_side);
  dds::Reader<sblimp_SimStatus> status(all, status_topic,
                                       dds::RecorderQos(dds::TopicQos<sblimp_SimStatus>(mode)));
  run.join();
  EXPECT_EQ(summary.ticks, 3u);
  const std::vector<sblimp_GroundTruth> recorded = TakeAll(truth, 4);
  ASSERT_FALSE(recorded.empty());
  EXPECT_EQ(recorded.front().header.stamp_ns, 0) << "the recording missed tick 0";
}

}  // namespace
}  // namespace sblimp::sim
