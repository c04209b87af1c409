// sblimp-agent's DDS shell in process: the lockstep start. An agent says
// it is ready only once its RotorCommand writer is matched to a reader of
// the participant whose SensorTick it hears (the world), so its first
// answer is not written before the world can receive it. A recorder's
// RotorCommand reader does not count. An agent that hears ticks from two
// worlds at once serves only the first and counts the other's as foreign;
// a world that is gone hands over to the next.

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <optional>
#include <string>
#include <thread>

#include "../idl/dds_test_support.h"
#include "fake_world.h"
#include "sblimp/agents/agent_node.h"
#include "sblimp/dds/dds.h"
#include "sblimp/dds/domain_claim.h"

namespace sblimp::agents {
namespace {

using dds::testing::TestDomain;
using dds::testing::WaitUntil;
using testing::FakeWorld;

enum Offset : int { kStartOffset = 0, kTwoWorldsOffset = 1, kNewWorldOffset = 2 };

bool SawReady(dds::Reader<sblimp_VehicleStatus>& statuses, std::uint16_t id) {
  dds::SampleBuffer<sblimp_VehicleStatus> buffer(16);
  bool ready = false;
  while (statuses.take(buffer) > 0)
    for (const sblimp_VehicleStatus& s : buffer) ready = ready || (s.vehicle_id == id && s.ready);
  return ready;
}

TEST(AgentStart, AnnouncesReadyOnlyOnceTheWorldCanHearItsAnswers) {
  AgentOptions options =
      AgentOptionsFromFiles(std::string(SBLIMP_SWARMS_DIR) + "/empty_one.yaml", 1);
  options.mode = dds::RunMode::kLockstep;
  const std::uint16_t id = options.vehicle_id;
  const dds::RunMode mode = dds::RunMode::kLockstep;

  const dds_domainid_t domain = TestDomain(kStartOffset);
  dds::Participant world_side(domain);
  dds::Participant recorder_side(domain);
  dds::Participant agent_side(domain);
  // The world's SensorTick writer, which the agent hears from the start.
  dds::Topic<sblimp_SensorTick> sensor_tick_topic(world_side);
  dds::Publisher world_pub(world_side, dds::VehiclePartition(id));
  dds::Writer<sblimp_SensorTick> sensor_ticks(world_pub, sensor_tick_topic,
                                              dds::TopicQos<sblimp_SensorTick>(mode));
  // A recorder hears statuses and commands.
  dds::Topic<sblimp_VehicleStatus> recorder_status_topic(recorder_side);
  dds::Topic<sblimp_RotorCommand> recorder_command_topic(recorder_side);
  dds::Subscriber recorder_sub(recorder_side, dds::kAllPartitions);
  dds::Reader<sblimp_VehicleStatus> statuses(recorder_sub, recorder_status_topic,
                                             dds::TopicQos<sblimp_VehicleStatus>(mode));
  dds::Reader<sblimp_RotorCommand> recorded_commands(recorder_sub, recorder_command_topic,
                                                     dds::TopicQos<sblimp_RotorCommand>(mode));

  AgentNode agent(agent_side, options);
  ASSERT_TRUE(WaitUntil([&] {
    return sensor_ticks.matched_readers() == 1 && recorded_commands.matched_writers() == 1 &&
           statuses.matched_writers() == 1;
  }));
  std::atomic<bool> stop{false};
  std::thread run([&] { (void)agent.Run(stop); });

  // The world has no RotorCommand reader yet: no announcement.
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  EXPECT_FALSE(SawReady(statuses, id)) << "ready before the world could hear the answers";

  dds::Topic<sblimp_RotorCommand> world_command_topic(world_side);
  dds::Subscriber world_sub(world_side, dds::kAllPartitions);
  dds::Reader<sblimp_RotorCommand> commands(world_sub, world_command_topic,
                                            dds::TopicQos<sblimp_RotorCommand>(mode));
  EXPECT_TRUE(WaitUntil([&] { return SawReady(statuses, id); })) << "never announced ready";
  stop = true;
  run.join();
}

TEST(AgentStart, TicksFromASecondWorldAreRefusedAndCountedWhileTheFirstFliesOn) {
  AgentOptions options =
      AgentOptionsFromFiles(std::string(SBLIMP_SWARMS_DIR) + "/empty_one.yaml", 1);
  options.mode = dds::RunMode::kLockstep;
  const std::uint16_t id = options.vehicle_id;
  const dds_domainid_t domain = TestDomain(kTwoWorldsOffset);
  FakeWorld first(domain, id), second(domain, id);
  dds::Participant agent_side(domain);
  AgentNode agent(agent_side, options);
  ASSERT_TRUE(WaitUntil([&] {
    return first.ticks.matched_readers() == 1 && second.ticks.matched_readers() == 1 &&
           first.commands.matched_writers() == 1 && second.commands.matched_writers() == 1;
  }));
  std::atomic<bool> stop{false}, ended{false};
  AgentRunSummary summary;
  std::thread run([&] {
    summary = agent.Run(stop);
    ended = true;
  });
  first.Tick(0);
  EXPECT_TRUE(WaitUntil([&] { return first.Answered(0); }))
      << "the first world's tick not served";
  second.Tick(7);
  first.Tick(1);
  EXPECT_TRUE(WaitUntil([&] { return first.Answered(1); }))
      << "the first world stopped being served after a second world's tick";
  EXPECT_FALSE(ended.load()) << "a second world's tick took the agent down";
  stop = true;
  run.join();
  EXPECT_EQ(summary.rejections.foreign_writer, 1u);
  EXPECT_EQ(summary.ticks, 2u);
  EXPECT_FALSE(second.Answered(7)) << "a second world's tick was served";
}

TEST(AgentStart, AWorldThatIsGoneHandsOverToTheNext) {
  AgentOptions options =
      AgentOptionsFromFiles(std::string(SBLIMP_SWARMS_DIR) + "/empty_one.yaml", 1);
  options.mode = dds::RunMode::kLockstep;
  const std::uint16_t id = options.vehicle_id;
  const dds_domainid_t domain = TestDomain(kNewWorldOffset);
  std::optional<FakeWorld> first(std::in_place, domain, id);
  dds::Participant agent_side(domain);
  AgentNode agent(agent_side, options);
  ASSERT_TRUE(WaitUntil([&] {
    return first->ticks.matched_readers() == 1 && first->commands.matched_writers() == 1;
  }));
  std::atomic<bool> stop{false}, ended{false};
  std::thread run([&] {
    (void)agent.Run(stop);
    ended = true;
  });
  first->Tick(0);
  EXPECT_TRUE(WaitUntil([&] { return first->Answered(0); }));
  first.reset();  // the world ends
  FakeWorld next(domain, id);
  ASSERT_TRUE(WaitUntil([&] {
    return next.ticks.matched_readers() == 1 && next.commands.matched_writers() == 1;
  }));
  next.Tick(1);
  EXPECT_TRUE(WaitUntil([&] { return next.Answered(1); })) << "the new world not served";
  EXPECT_FALSE(ended.load()) << "refused a world that came after the last one ended";
  stop = true;
  run.join();
}

}  // namespace
}  // namespace sblimp::agents
