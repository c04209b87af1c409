// sblimp-agent's seam against hostile input, in process: no tick, sample
// or mission that any participant on the domain can send takes the blimp
// down. Time and order come from the world the agent handshook with; every
// mission addressed to it is answered, applied or refused and why, and one
// sender's mission ids never order another's.

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cstring>
#include <string>
#include <thread>
#include <vector>

#include "../idl/dds_test_support.h"
#include "fake_world.h"
#include "sblimp/agents/agent_node.h"
#include "sblimp/agents/mission_topic.h"
#include "sblimp/dds/dds.h"

namespace sblimp::agents {
namespace {

using dds::testing::TestDomain;
using dds::testing::WaitUntil;
using testing::FakeWorld;
using testing::kPeriod_ns;

enum Offset : int { kFarTickOffset = 0, kStrayOffset = 1, kMissionOffset = 2 };

constexpr std::int64_t kFarFuture_ns = 590'000'000'000'000'000;  // the 5.9e17 ns

AgentOptions OneBlimp() {
  AgentOptions options =
      AgentOptionsFromFiles(std::string(SBLIMP_SWARMS_DIR) + "/empty_one.yaml", 1);
  options.mode = dds::RunMode::kLockstep;
  return options;
}

// Runs the agent on a thread until the test ends.
struct Running {
  explicit Running(AgentNode& agent) : thread([&] { summary = agent.Run(stop); }) {}
  AgentRunSummary Stop() {
    stop = true;
    thread.join();
    return summary;
  }
  std::atomic<bool> stop{false};
  AgentRunSummary summary;
  std::thread thread;
};

TEST(AgentSeam, AFarFutureTickOrSampleIsRefusedAndTheNextGoodTickFlies) {
  const AgentOptions options = OneBlimp();
  const dds_domainid_t domain = TestDomain(kFarTickOffset);
  FakeWorld world(domain, options.vehicle_id);
  dds::Participant agent_side(domain);
  AgentNode agent(agent_side, options);
  ASSERT_TRUE(WaitUntil([&] {
    return world.ticks.matched_readers() == 1 && world.commands.matched_writers() == 1;
  }));
  Running run(agent);
  world.Tick(0);
  ASSERT_TRUE(WaitUntil([&] { return world.Answered(0); }));
  world.Tick(1, kFarFuture_ns);  // the tick
  world.Tick(1);
  EXPECT_TRUE(WaitUntil([&] { return world.Answered(1); })) << "the good tick after it not served";
  world.Tick(2, -1, kFarFuture_ns);  // a good tick carrying a far-future IMU sample
  world.Tick(3);
  world.Tick(3);  // the same tick again
  world.Tick(2);  // an old one
  EXPECT_TRUE(WaitUntil([&] { return world.Answered(3); }));
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  const AgentRunSummary s = run.Stop();
  EXPECT_EQ(s.ticks, 4u) << "ticks 0, 1, 2, 3 served once each";
  EXPECT_EQ(s.rejections.out_of_window, 2u) << "the far tick and the far IMU sample";
  EXPECT_EQ(s.rejections.duplicate, 1u);
  EXPECT_EQ(s.rejections.out_of_order, 1u);
  EXPECT_EQ(s.rejections.stale_input, 0u) << "the flight computer never saw time go back";
}

TEST(AgentSeam, AStrayTickPublisherIsNotTheWorld) {
  const AgentOptions options = OneBlimp();
  const dds_domainid_t domain = TestDomain(kStrayOffset);
  // Ticks only, no RotorCommand reader: it never handshook with the agent.
  dds::Participant stray(domain);
  dds::Topic<sblimp_SensorTick> stray_topic(stray);
  dds::Publisher stray_pub(stray, dds::VehiclePartition(options.vehicle_id));
  dds::Writer<sblimp_SensorTick> stray_ticks(
      stray_pub, stray_topic, dds::TopicQos<sblimp_SensorTick>(dds::RunMode::kLockstep));
  FakeWorld world(domain, options.vehicle_id);
  dds::Participant agent_side(domain);
  AgentNode agent(agent_side, options);
  ASSERT_TRUE(WaitUntil([&] {
    return world.ticks.matched_readers() == 1 && world.commands.matched_writers() == 1 &&
           stray_ticks.matched_readers() == 1;
  }));
  Running run(agent);
  sblimp_SensorTick t{};
  t.vehicle_id = options.vehicle_id;
  t.tick_index = 0;
  t.t_ns = kFarFuture_ns;
  t.dt_ns = kPeriod_ns;
  ASSERT_EQ(stray_ticks.write(t), DDS_RETCODE_OK);  // first, before the world's
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  world.Tick(0);
  world.Tick(1);
  EXPECT_TRUE(WaitUntil([&] { return world.Answered(1); })) << "the world's ticks not served";
  const AgentRunSummary s = run.Stop();
  EXPECT_EQ(s.rejections.foreign_writer, 1u);
  EXPECT_EQ(s.ticks, 2u);
}

// A sender of missions, as sblimp-cmd is: latched Mission writer.
struct Sender {
  Sender(dds_domainid_t domain, std::uint16_t vehicle)
      : participant(domain),
        topic(participant),
        pub(participant, dds::VehiclePartition(vehicle)),
        writer(pub, topic, dds::TopicQos<sblimp_Mission>(dds::RunMode::kLockstep)),
        id(vehicle) {}
  void Send(std::uint32_t mission_id, const core::TrajectorySpec& spec, std::int64_t stamp_ns) {
    MissionSample m;
    // Encoded by hand where ToMission would refuse the spec itself.
    if (!ToMission(id, mission_id, spec, &m)) {
      const auto& c = std::get<core::CircleSpec>(spec);
      m.mission.vehicle_id = id;
      m.mission.mission_id = mission_id;
      m.mission.kind = sblimp_MISSION_KIND_CIRCLE;
      m.mission.centre_W = sblimp_Vec3{c.center_W_m.x(), c.center_W_m.y(), c.center_W_m.z()};
      m.mission.normal_W = sblimp_Vec3{0, 0, 1};
      m.mission.radius_m = c.radius_m;
      m.mission.speed_start_mps = m.mission.speed_end_mps = c.speed_mps;
    }
    m.mission.header.stamp_ns = stamp_ns;
    ASSERT_EQ(writer.write(m.mission), DDS_RETCODE_OK);
  }
  dds::Participant participant;
  dds::Topic<sblimp_Mission> topic;
  dds::Publisher pub;
  dds::Writer<sblimp_Mission> writer;
  std::uint16_t id;
};

TEST(AgentSeam, MissionsAreOrderedPerSenderBoundedAndAnswered) {
  const AgentOptions options = OneBlimp();
  const dds_domainid_t domain = TestDomain(kMissionOffset);
  FakeWorld world(domain, options.vehicle_id);
  Sender hostile(domain, options.vehicle_id), operator_(domain, options.vehicle_id);
  dds::Participant listener(domain);
  dds::Topic<sblimp_CommandAck> ack_topic(listener);
  dds::Subscriber ack_sub(listener, dds::kAllPartitions);
  dds::Reader<sblimp_CommandAck> acks(ack_sub, ack_topic,
                                      dds::TopicQos<sblimp_CommandAck>(dds::RunMode::kLockstep));
  dds::Participant agent_side(domain);
  AgentNode agent(agent_side, options);
  ASSERT_TRUE(WaitUntil([&] {
    return world.ticks.matched_readers() == 1 && world.commands.matched_writers() == 1 &&
           hostile.writer.matched_readers() >= 1 && operator_.writer.matched_readers() >= 1 &&
           acks.matched_writers() == 1;
  }));
  Running run(agent);
  std::uint64_t k = 0;
  world.Tick(k++);
  // The answer to (mission_id, stamp), ticking the world while waiting.
  dds::SampleBuffer<sblimp_CommandAck> buffer(16);
  std::vector<sblimp_CommandAck> heard;
  auto answer = [&](std::uint32_t mission_id, std::int64_t stamp) -> const sblimp_CommandAck* {
    const sblimp_CommandAck* found = nullptr;
    WaitUntil([&] {
      world.Tick(k++);
      while (acks.take(buffer) > 0)
        for (const sblimp_CommandAck& a : buffer) heard.push_back(a);
      for (const sblimp_CommandAck& a : heard)
        if (a.command_id == mission_id && a.command_stamp_ns == stamp) found = &a;
      if (found == nullptr) std::this_thread::sleep_for(std::chrono::milliseconds(20));
      return found != nullptr;
    });
    return found;
  };
  core::HoverSpec here;
  here.p_W_m = Eigen::Vector3d(1, 0, 1);
  // The capture: a huge mission_id from another writer.
  hostile.Send(0x7fffff00, here, 1);
  const sblimp_CommandAck* a = answer(0x7fffff00, 1);
  ASSERT_NE(a, nullptr);
  EXPECT_TRUE(a->applied);
  operator_.Send(5, here, 2);
  a = answer(5, 2);
  ASSERT_NE(a, nullptr) << "the operator's mission was never answered";
  EXPECT_TRUE(a->applied) << a->field << ": " << a->reason;
  // The live mission: far out of the table.
  core::CircleSpec huge;
  huge.center_W_m = Eigen::Vector3d(0, 0, 1);
  huge.radius_m = 1e9;
  huge.speed_mps = 1e300;
  operator_.Send(6, huge, 3);
  a = answer(6, 3);
  ASSERT_NE(a, nullptr);
  EXPECT_FALSE(a->applied);
  EXPECT_STREQ(a->field, "circle.radius_m");
  EXPECT_STREQ(a->reason, "above 100 m");
  // In the table but out of the fence ([-3, 3] x [-3, 3] x [-1, 3]).
  core::CircleSpec wide;
  wide.center_W_m = Eigen::Vector3d(0, 0, 1);
  wide.radius_m = 4.0;
  operator_.Send(7, wide, 4);
  a = answer(7, 4);
  ASSERT_NE(a, nullptr);
  EXPECT_FALSE(a->applied);
  EXPECT_STREQ(a->field, "geofence");
  // Older than this sender's last.
  operator_.Send(4, here, 5);
  a = answer(4, 5);
  ASSERT_NE(a, nullptr);
  EXPECT_FALSE(a->applied);
  EXPECT_STREQ(a->field, "mission.mission_id");
  const AgentRunSummary s = run.Stop();
  EXPECT_EQ(s.missions_applied, 3) << "the file's, the hostile one and the operator's";
  EXPECT_EQ(s.rejections.missions_rejected, 3u);
  EXPECT_EQ(s.final_state == "", false);
}

}  // namespace
}  // namespace sblimp::agents
