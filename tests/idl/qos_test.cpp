// The QoS profiles have the properties their names promise, read back from
// the entities DDS built with them (dds_get_qos).

#include <gtest/gtest.h>

#include "dds_test_support.h"
#include "sblimp/dds/dds.h"

namespace sblimp::dds {
namespace {

using namespace std::chrono_literals;
using testing::TestDomain;
using testing::WaitUntil;

enum Offset : int {
  kCommandOffset = 0,
  kSensorOffset,
  kStateOffset,
  kLatchedOffset,
  kRecorderOffset,
  kRecorderMatchOffset,
  kDeadlineOffset,
  kTopicTableOffset,
};

struct Policies {
  dds_reliability_kind_t reliability = DDS_RELIABILITY_BEST_EFFORT;
  dds_durability_kind_t durability = DDS_DURABILITY_VOLATILE;
  dds_history_kind_t history = DDS_HISTORY_KEEP_LAST;
  std::int32_t depth = -1;
  dds_duration_t deadline = DDS_INFINITY;  // the default when unset
};

Policies Read(const Qos& qos) {
  Policies p;
  dds_duration_t max_blocking = 0;
  EXPECT_TRUE(dds_qget_reliability(qos.get(), &p.reliability, &max_blocking));
  EXPECT_TRUE(dds_qget_durability(qos.get(), &p.durability));
  EXPECT_TRUE(dds_qget_history(qos.get(), &p.history, &p.depth));
  (void)dds_qget_deadline(qos.get(), &p.deadline);  // false when unset
  return p;
}

// The policies a writer and a reader built from `profile` actually have.
template <typename T>
std::pair<Policies, Policies> BuiltWith(const Participant& participant, const Qos& profile) {
  Topic<T> topic(participant);
  Writer<T> writer(participant, topic, profile);
  Reader<T> reader(participant, topic, profile);
  return {Read(Qos::Of(writer.handle())), Read(Qos::Of(reader.handle()))};
}

TEST(Qos, CommandIsReliableKeepLastOneWithDeadline) {
  Participant participant(TestDomain(kCommandOffset));
  const auto [command_writer, command_reader] =
      BuiltWith<sblimp_RotorCommand>(participant, CommandQos());
  for (const Policies& p : {command_writer, command_reader}) {
    EXPECT_EQ(p.reliability, DDS_RELIABILITY_RELIABLE);
    EXPECT_EQ(p.durability, DDS_DURABILITY_VOLATILE);
    EXPECT_EQ(p.deadline, DDS_MSECS(100));
  }
  EXPECT_EQ(command_reader.history, DDS_HISTORY_KEEP_LAST);
  EXPECT_EQ(command_reader.depth, 1);
  EXPECT_EQ(command_writer.history, DDS_HISTORY_KEEP_ALL) << "a reliable writer loses nothing";
  const auto [writer, reader] = BuiltWith<sblimp_RotorCommand>(participant, CommandQos(20ms));
  EXPECT_EQ(writer.deadline, DDS_MSECS(20));
}

TEST(Qos, SensorIsBestEffortInRealTimeAndReliableInLockstep) {
  Participant participant(TestDomain(kSensorOffset));
  const auto [rt_writer, rt_reader] =
      BuiltWith<sblimp_Imu>(participant, SensorQos(RunMode::kRealtime));
  const auto [ls_writer, ls_reader] =
      BuiltWith<sblimp_Imu>(participant, SensorQos(RunMode::kLockstep));
  EXPECT_EQ(rt_writer.reliability, DDS_RELIABILITY_BEST_EFFORT);
  EXPECT_EQ(rt_reader.reliability, DDS_RELIABILITY_BEST_EFFORT);
  EXPECT_EQ(ls_writer.reliability, DDS_RELIABILITY_RELIABLE);
  EXPECT_EQ(ls_reader.reliability, DDS_RELIABILITY_RELIABLE);
  for (const Policies& p : {rt_writer, rt_reader, ls_writer, ls_reader}) {
    EXPECT_EQ(p.durability, DDS_DURABILITY_VOLATILE);
    EXPECT_EQ(p.deadline, DDS_INFINITY);
  }
  for (const Policies& p : {rt_writer, rt_reader, ls_reader}) {
    EXPECT_EQ(p.history, DDS_HISTORY_KEEP_LAST);
    EXPECT_EQ(p.depth, kSensorDepth);
  }
  // Lockstep's reliable writer keeps every sample until each reader has it.
  EXPECT_EQ(ls_writer.history, DDS_HISTORY_KEEP_ALL);
}

TEST(Qos, StateIsReliableVolatileKeepLastOne) {
  Participant participant(TestDomain(kStateOffset));
  const auto [writer, reader] = BuiltWith<sblimp_StateEstimate>(participant, StateQos());
  for (const Policies& p : {writer, reader}) {
    EXPECT_EQ(p.reliability, DDS_RELIABILITY_RELIABLE);
    EXPECT_EQ(p.durability, DDS_DURABILITY_VOLATILE);
    EXPECT_EQ(p.deadline, DDS_INFINITY);
  }
  EXPECT_EQ(reader.history, DDS_HISTORY_KEEP_LAST);
  EXPECT_EQ(reader.depth, 1);
  EXPECT_EQ(writer.history, DDS_HISTORY_KEEP_ALL);
}

TEST(Qos, LatchedIsReliableTransientLocalKeepLastOne) {
  Participant participant(TestDomain(kLatchedOffset));
  const auto [writer, reader] = BuiltWith<sblimp_Mission>(participant, LatchedQos());
  for (const Policies& p : {writer, reader}) {
    EXPECT_EQ(p.reliability, DDS_RELIABILITY_RELIABLE);
    EXPECT_EQ(p.durability, DDS_DURABILITY_TRANSIENT_LOCAL);
  }
  EXPECT_EQ(reader.history, DDS_HISTORY_KEEP_LAST);
  EXPECT_EQ(reader.depth, 1);
  // The writer keeps every unacknowledged sample, and the last one per
  // instance for late joiners (pubsub_test: LateJoiningReaderGetsTheLastSample).
  EXPECT_EQ(writer.history, DDS_HISTORY_KEEP_ALL);
  Topic<sblimp_Mission> topic(participant);
  Writer<sblimp_Mission> latched(participant, topic, LatchedQos());
  dds_duration_t cleanup = 0;
  dds_history_kind_t kept = DDS_HISTORY_KEEP_ALL;
  std::int32_t depth = 0, max_samples = 0, max_instances = 0, per_instance = 0;
  ASSERT_TRUE(dds_qget_durability_service(Qos::Of(latched.handle()).get(), &cleanup, &kept, &depth,
                                          &max_samples, &max_instances, &per_instance));
  EXPECT_EQ(kept, DDS_HISTORY_KEEP_LAST);
  EXPECT_EQ(depth, 1);
}

TEST(Qos, RecorderKeepsAllWithTheWritersReliabilityAndDurability) {
  Participant participant(TestDomain(kRecorderOffset));
  const auto [unused_w1, sensor] =
      BuiltWith<sblimp_Imu>(participant, RecorderQos(SensorQos(RunMode::kRealtime)));
  EXPECT_EQ(sensor.reliability, DDS_RELIABILITY_BEST_EFFORT);
  EXPECT_EQ(sensor.history, DDS_HISTORY_KEEP_ALL);
  const auto [unused_w2, latched] =
      BuiltWith<sblimp_Mission>(participant, RecorderQos(LatchedQos()));
  EXPECT_EQ(latched.reliability, DDS_RELIABILITY_RELIABLE);
  EXPECT_EQ(latched.durability, DDS_DURABILITY_TRANSIENT_LOCAL);
  EXPECT_EQ(latched.history, DDS_HISTORY_KEEP_ALL);
  const auto [unused_w3, command] =
      BuiltWith<sblimp_RotorCommand>(participant, RecorderQos(CommandQos()));
  EXPECT_EQ(command.reliability, DDS_RELIABILITY_RELIABLE);
  EXPECT_EQ(command.deadline, DDS_INFINITY) << "no deadline: the recorder tolerates silence";
}

// Why RecorderQos copies the writer's reliability: a reliable reader does
// not match a best-effort writer.
TEST(Qos, RecorderMatchesBestEffortSensorWriterWhereReliableReaderCannot) {
  const dds_domainid_t domain = TestDomain(kRecorderMatchOffset);
  Participant world(domain);
  Participant recorder(domain);
  Topic<sblimp_Imu> out_topic(world);
  Topic<sblimp_Imu> in_topic(recorder);
  Publisher out(world, VehiclePartition(3));
  Subscriber in(recorder, kAllPartitions);
  const Qos sensor = SensorQos(RunMode::kRealtime);
  Writer<sblimp_Imu> writer(out, out_topic, sensor);
  Reader<sblimp_Imu> recording(in, in_topic, RecorderQos(sensor));
  Qos reliable_keep_all = RecorderQos(sensor);
  dds_qset_reliability(reliable_keep_all.get(), DDS_RELIABILITY_RELIABLE, DDS_MSECS(100));
  Reader<sblimp_Imu> naive(in, in_topic, reliable_keep_all);

  EXPECT_TRUE(WaitUntil([&] { return recording.matched_writers() == 1; }));
  EXPECT_TRUE(WaitUntil([&] {
    dds_requested_incompatible_qos_status_t status{};
    return dds_get_requested_incompatible_qos_status(naive.handle(), &status) == DDS_RETCODE_OK &&
           status.total_count >= 1 && status.last_policy_id == DDS_RELIABILITY_QOS_POLICY_ID;
  })) << "the reliable reader should report the reliability mismatch";
  EXPECT_EQ(naive.matched_writers(), 0);
}

TEST(Qos, CommandReaderNoticesASilentWriter) {
  const dds_domainid_t domain = TestDomain(kDeadlineOffset);
  Participant agent(domain);
  Participant world(domain);
  Topic<sblimp_RotorCommand> out_topic(agent);
  Topic<sblimp_RotorCommand> in_topic(world);
  Writer<sblimp_RotorCommand> writer(agent, out_topic, CommandQos(50ms));
  Reader<sblimp_RotorCommand> reader(world, in_topic, CommandQos(50ms));
  ASSERT_TRUE(WaitUntil([&] { return writer.matched_readers() == 1; }));
  sblimp_RotorCommand command{};
  command.vehicle_id = 3;
  ASSERT_EQ(writer.write(command), DDS_RETCODE_OK);
  // The writer then falls silent: the deadline fires after about 50 ms.
  EXPECT_TRUE(WaitUntil([&] {
    dds_requested_deadline_missed_status_t status{};
    return dds_get_requested_deadline_missed_status(reader.handle(), &status) == DDS_RETCODE_OK &&
           status.total_count >= 1;
  }));
}

TEST(Qos, EachTopicUsesTheProfileOfItsRole) {
  Participant participant(TestDomain(kTopicTableOffset));
  EXPECT_EQ(Read(TopicQos<sblimp_Imu>(RunMode::kRealtime)).reliability,
            DDS_RELIABILITY_BEST_EFFORT);
  EXPECT_EQ(Read(TopicQos<sblimp_Tick>(RunMode::kLockstep)).reliability, DDS_RELIABILITY_RELIABLE);
  EXPECT_EQ(Read(TopicQos<sblimp_RotorCommand>(RunMode::kRealtime)).deadline, DDS_MSECS(100));
  EXPECT_EQ(Read(TopicQos<sblimp_VelocitySetpoint>(RunMode::kRealtime)).deadline, DDS_MSECS(100));
  EXPECT_EQ(Read(TopicQos<sblimp_StateEstimate>(RunMode::kRealtime)).reliability,
            DDS_RELIABILITY_RELIABLE);
  for (const Qos& latched : {TopicQos<sblimp_Mission>(RunMode::kRealtime),
                             TopicQos<sblimp_VehicleStatus>(RunMode::kRealtime),
                             TopicQos<sblimp_EmergencyStop>(RunMode::kRealtime),
                             TopicQos<sblimp_SimStatus>(RunMode::kRealtime)}) {
    EXPECT_EQ(Read(latched).durability, DDS_DURABILITY_TRANSIENT_LOCAL);
  }
  EXPECT_EQ(RunModeOf(sblimp_SIM_MODE_LOCKSTEP), RunMode::kLockstep);
  EXPECT_EQ(RunModeOf(sblimp_SIM_MODE_FREERUN), RunMode::kRealtime);
}

}  // namespace
}  // namespace sblimp::dds
