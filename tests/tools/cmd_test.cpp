// sblimp-cmd end to end: the binary's missions and e-stop reach in-process
// readers (also one that joins late) and it waits for the addressed agent's
// answer (a stand-in agent here: the agent's own answers are tested in
// tests/agents/agent_seam_test.cpp), echo prints what a writer sends, and bad
// arguments exit 2.

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <atomic>
#include <cstdio>
#include <cstring>
#include <future>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "../idl/dds_test_support.h"
#include "sblimp/agents/mission_topic.h"
#include "sblimp/dds/dds.h"

namespace sblimp {
namespace {

using namespace std::chrono_literals;
using dds::testing::TakeWithin;
using dds::testing::TestDomain;
using dds::testing::WaitUntil;

enum Offset : int {
  kLateReaderOffset = 0,
  kTwoVehiclesOffset,
  kEStopOffset,
  kEchoOffset,
  kEchoLatchedOffset,
  kNoReaderOffset,
  kLandHereOffset,
  kNoAgentOffset,
  kRefusedOffset,
};

// Answers every Mission and EmergencyStop as an agent does (CommandAck in
// the vehicle's partition): applied, or refused with `refusal`.
class AnsweringAgent {
 public:
  AnsweringAgent(dds_domainid_t domain, std::vector<std::uint16_t> vehicles,
                 const char* refusal = nullptr)
      : participant_(domain),
        mission_topic_(participant_),
        estop_topic_(participant_),
        ack_topic_(participant_),
        sub_(participant_, Partitions(vehicles)),
        vehicles_(std::move(vehicles)),
        refusal_(refusal) {
    for (std::uint16_t v : vehicles_) {
      pubs_.push_back(std::make_unique<dds::Publisher>(participant_, dds::VehiclePartition(v)));
      acks_.push_back(std::make_unique<dds::Writer<sblimp_CommandAck>>(
          *pubs_.back(), ack_topic_, dds::TopicQos<sblimp_CommandAck>(dds::RunMode::kLockstep)));
    }
    missions_.emplace(sub_, mission_topic_,
                      dds::TopicQos<sblimp_Mission>(dds::RunMode::kLockstep), 8,
                      [this](const sblimp_Mission& m, const dds_sample_info_t&) {
                        Answer(m.vehicle_id, sblimp_COMMAND_KIND_MISSION, m.mission_id,
                               m.header.stamp_ns);
                      });
    estops_.emplace(sub_, estop_topic_,
                    dds::TopicQos<sblimp_EmergencyStop>(dds::RunMode::kLockstep), 8,
                    [this](const sblimp_EmergencyStop& e, const dds_sample_info_t&) {
                      for (std::uint16_t v : vehicles_)
                        Answer(v, sblimp_COMMAND_KIND_EMERGENCY_STOP, e.engaged ? 1 : 0,
                               e.header.stamp_ns);
                    });
  }

 private:
  static std::vector<std::string> Partitions(const std::vector<std::uint16_t>& vehicles) {
    std::vector<std::string> p{dds::kSwarmPartition};
    for (std::uint16_t v : vehicles) p.push_back(dds::VehiclePartition(v));
    return p;
  }
  void Answer(std::uint16_t vehicle, sblimp_CommandKind kind, std::uint32_t id,
              std::int64_t stamp) {
    for (std::size_t i = 0; i < vehicles_.size(); ++i) {
      if (vehicles_[i] != vehicle) continue;
      sblimp_CommandAck a{};
      a.vehicle_id = vehicle;
      a.kind = kind;
      a.command_id = id;
      a.command_stamp_ns = stamp;
      a.applied = refusal_ == nullptr;
      if (refusal_ != nullptr) {
        std::snprintf(a.field, sizeof a.field, "circle.radius_m");
        std::snprintf(a.reason, sizeof a.reason, "%s", refusal_);
      }
      acks_[i]->write(a);
    }
  }
  dds::Participant participant_;
  dds::Topic<sblimp_Mission> mission_topic_;
  dds::Topic<sblimp_EmergencyStop> estop_topic_;
  dds::Topic<sblimp_CommandAck> ack_topic_;
  dds::Subscriber sub_;
  std::vector<std::uint16_t> vehicles_;
  const char* refusal_;
  std::vector<std::unique_ptr<dds::Publisher>> pubs_;
  std::vector<std::unique_ptr<dds::Writer<sblimp_CommandAck>>> acks_;
  // Last, so they go first (their callbacks use the writers above).
  std::optional<dds::ListenerReader<sblimp_Mission>> missions_;
  std::optional<dds::ListenerReader<sblimp_EmergencyStop>> estops_;
};

// Runs sblimp-cmd with `args`; returns its exit code (-1 if it did not exit).
// With `with_stderr`, `out` gets stderr too.
int RunCmd(const std::string& args, std::string* out = nullptr, bool with_stderr = false) {
  const std::string command =
      std::string(SBLIMP_CMD_PATH) + " " + args + (with_stderr ? " 2>&1" : " 2>/dev/null");
  std::FILE* pipe = popen(command.c_str(), "r");
  if (pipe == nullptr) return -1;
  char buf[4096];
  std::size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, pipe)) > 0)
    if (out != nullptr) out->append(buf, n);
  const int status = pclose(pipe);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string Domain(int offset) { return "--domain " + std::to_string(TestDomain(offset)); }

std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> lines;
  std::size_t start = 0;
  for (std::size_t end; (end = text.find('\n', start)) != std::string::npos; start = end + 1)
    lines.push_back(text.substr(start, end - start));
  return lines;
}

TEST(CmdMission, CircleReachesAnAgentThatJoinsLate) {
  const int offset = kLateReaderOffset;
  auto code = std::async(std::launch::async, [&] {
    return RunCmd(Domain(offset) +
                  " --wait 8 --timeout 10 --vehicle 3 circle --radius 0.8 --speed 0.2 --center 0 0 1 "
                  "--plane xz --mission-id 7");
  });
  std::this_thread::sleep_for(300ms);  // the command is up and waiting
  AnsweringAgent answers(TestDomain(offset), {3});
  dds::Participant agent(TestDomain(offset));
  dds::Topic<sblimp_Mission> topic(agent);
  dds::Subscriber in(agent, {dds::VehiclePartition(3), dds::kSwarmPartition});
  dds::Reader<sblimp_Mission> reader(in, topic, dds::TopicQos<sblimp_Mission>(dds::RunMode::kLockstep));
  dds::SampleBuffer<sblimp_Mission> buffer(4);
  ASSERT_EQ(TakeWithin(agent, reader, buffer, 10s), 1u);
  EXPECT_EQ(code.get(), 0);
  agents::MissionOrder order;
  const core::Status status = agents::FromMission(buffer[0], 3, &order);
  ASSERT_TRUE(status.ok()) << status.field() << ": " << status.reason();
  EXPECT_EQ(order.mission_id, 7u);
  const auto& spec = std::get<core::CircleSpec>(std::get<core::TrajectorySpec>(order.action));
  EXPECT_EQ(spec.radius_m, 0.8);
  EXPECT_EQ(spec.speed_mps, 0.2);
  EXPECT_EQ(spec.plane, core::CirclePlane::kXZ);
  EXPECT_EQ(spec.center_W_m.z(), 1.0);
}

TEST(CmdMission, StopToTwoVehiclesWithOneId) {
  const int offset = kTwoVehiclesOffset;
  dds::Participant agents(TestDomain(offset));
  dds::Topic<sblimp_Mission> topic(agents);
  const dds::Qos qos = dds::TopicQos<sblimp_Mission>(dds::RunMode::kLockstep);
  dds::Subscriber in1(agents, dds::VehiclePartition(1));
  dds::Subscriber in2(agents, dds::VehiclePartition(2));
  dds::Reader<sblimp_Mission> r1(in1, topic, qos);
  dds::Reader<sblimp_Mission> r2(in2, topic, qos);
  AnsweringAgent answers(TestDomain(offset), {1, 2});
  std::string out;
  EXPECT_EQ(RunCmd(Domain(offset) + " --vehicle 1,2 stop --mission-id 42", &out, true), 0) << out;
  EXPECT_NE(out.find("vehicle 1 applied mission 42"), std::string::npos) << out;
  EXPECT_NE(out.find("vehicle 2 applied mission 42"), std::string::npos) << out;
  dds::SampleBuffer<sblimp_Mission> buffer(4);
  for (auto* reader : {&r1, &r2}) {
    ASSERT_EQ(TakeWithin(agents, *reader, buffer), 1u);
    agents::MissionOrder order;
    ASSERT_TRUE(agents::FromMission(buffer[0], &order).ok());
    EXPECT_EQ(order.mission_id, 42u);
    EXPECT_TRUE(std::holds_alternative<agents::StopAction>(order.action));
    EXPECT_EQ(order.vehicle_id, reader == &r1 ? 1 : 2);
  }
}

TEST(CmdEStop, EngageThenRelease) {
  const int offset = kEStopOffset;
  dds::Participant agent(TestDomain(offset));
  dds::Topic<sblimp_EmergencyStop> topic(agent);
  dds::Subscriber in(agent, {dds::VehiclePartition(3), dds::kSwarmPartition});
  dds::Reader<sblimp_EmergencyStop> reader(
      in, topic, dds::TopicQos<sblimp_EmergencyStop>(dds::RunMode::kLockstep));
  dds::SampleBuffer<sblimp_EmergencyStop> buffer(4);
  AnsweringAgent answers(TestDomain(offset), {3, 4});

  std::string out;
  EXPECT_EQ(RunCmd(Domain(offset) + " estop --all --reason 'operator says stop'", &out, true), 0);
  EXPECT_NE(out.find("e-stop ENGAGED acknowledged by 2 vehicle(s): 3, 4"), std::string::npos)
      << out;
  ASSERT_EQ(TakeWithin(agent, reader, buffer), 1u);
  EXPECT_TRUE(buffer[0].engaged);
  EXPECT_STREQ(buffer[0].reason, "operator says stop");
  EXPECT_EQ(std::strncmp(buffer[0].issuer, "sblimp-cmd@", 11), 0) << buffer[0].issuer;

  EXPECT_EQ(RunCmd(Domain(offset) + " estop --release"), 0);
  ASSERT_EQ(TakeWithin(agent, reader, buffer), 1u);
  EXPECT_FALSE(buffer[0].engaged);
}

TEST(CmdEcho, PrintsOneJsonLinePerSampleOfTheVehicle) {
  const int offset = kEchoOffset;
  auto run = std::async(std::launch::async, [&] {
    std::string out;
    const int code = RunCmd(Domain(offset) + " echo state --vehicle 3 --count 2 --timeout 15", &out);
    return std::make_pair(code, out);
  });
  dds::Participant agent(TestDomain(offset));
  dds::Topic<sblimp_StateEstimate> topic(agent);
  const dds::Qos qos = dds::TopicQos<sblimp_StateEstimate>(dds::RunMode::kLockstep);
  dds::Publisher v3(agent, dds::VehiclePartition(3));
  dds::Publisher v4(agent, dds::VehiclePartition(4));
  dds::Writer<sblimp_StateEstimate> w3(v3, topic, qos);
  dds::Writer<sblimp_StateEstimate> w4(v4, topic, qos);
  // Keep writing until echo has its two samples and exits.
  for (int k = 0; run.wait_for(20ms) != std::future_status::ready && k < 1000; ++k) {
    sblimp_StateEstimate s{};
    s.vehicle_id = 4;
    s.tick = static_cast<std::uint64_t>(k);
    w4.write(s);
    s.vehicle_id = 3;
    s.p_WB = {1.25, -2.5, 0.75};
    w3.write(s);
  }
  const auto [code, out] = run.get();
  EXPECT_EQ(code, 0);
  const auto lines = Lines(out);
  ASSERT_EQ(lines.size(), 2u) << out;
  for (const std::string& line : lines) {
    EXPECT_EQ(line.front(), '{');
    EXPECT_EQ(line.back(), '}');
    EXPECT_NE(line.find("\"topic\":\"StateEstimate\""), std::string::npos) << line;
    EXPECT_NE(line.find("\"vehicle_id\":3,"), std::string::npos) << line;
    EXPECT_NE(line.find("\"p_WB\":{\"x\":1.25,\"y\":-2.5,\"z\":0.75}"), std::string::npos) << line;
  }
}

TEST(CmdEcho, GetsTheLatchedEStopAndTimesOutWithoutCount) {
  const int offset = kEchoLatchedOffset;
  dds::Participant world(TestDomain(offset));
  dds::Topic<sblimp_EmergencyStop> topic(world);
  dds::Publisher swarm(world, dds::kSwarmPartition);
  dds::Writer<sblimp_EmergencyStop> writer(
      swarm, topic, dds::TopicQos<sblimp_EmergencyStop>(dds::RunMode::kLockstep));
  sblimp_EmergencyStop stop{};
  stop.engaged = true;
  std::strcpy(stop.reason, "latched");
  ASSERT_EQ(writer.write(stop), DDS_RETCODE_OK);
  std::string out;
  EXPECT_EQ(RunCmd(Domain(offset) + " echo estop --count 1 --timeout 15", &out), 0);
  const auto lines = Lines(out);
  ASSERT_EQ(lines.size(), 1u) << out;
  EXPECT_NE(lines[0].find("\"engaged\":true"), std::string::npos);
  EXPECT_NE(lines[0].find("\"reason\":\"latched\""), std::string::npos);
  // Nothing on imu: --count 1 is not met before --timeout -> 1; no count -> 0.
  EXPECT_EQ(RunCmd(Domain(offset) + " echo imu --count 1 --timeout 0.3"), 1);
  EXPECT_EQ(RunCmd(Domain(offset) + " echo imu --timeout 0.3"), 0);
}

TEST(CmdMission, NoReaderExits3) {
  std::string out;
  EXPECT_EQ(RunCmd(Domain(kNoReaderOffset) + " --wait 0.2 --timeout 0.2 --vehicle 9 hover --at 0 0 1",
                   &out, true),
            3);
  EXPECT_NE(out.find("no agent for vehicle 9 answered"), std::string::npos) << out;
  EXPECT_EQ(RunCmd(Domain(kNoReaderOffset) + " --timeout 0.2 estop --all", &out, true), 3);
  EXPECT_NE(out.find("no vehicle acknowledged the e-stop"), std::string::npos) << out;
}

// The issue's vehicle 4242: a reader of its partition that is not its agent
// (a recorder) is no answer.
TEST(CmdMission, ARecorderIsNoAnswer) {
  const int offset = kNoAgentOffset;
  dds::Participant recorder(TestDomain(offset));
  dds::Topic<sblimp_Mission> topic(recorder);
  dds::Subscriber all(recorder, dds::kAllPartitions);
  dds::Reader<sblimp_Mission> reader(all, topic,
                                     dds::TopicQos<sblimp_Mission>(dds::RunMode::kLockstep));
  std::string out;
  EXPECT_EQ(RunCmd(Domain(offset) + " --timeout 0.5 --vehicle 4242 hover --at 0 0 1", &out, true),
            3);
  EXPECT_NE(out.find("no agent for vehicle 4242 answered within 0.5 s"), std::string::npos) << out;
}

TEST(CmdMission, ARefusalIsPrintedWithItsReasonAndExits4) {
  const int offset = kRefusedOffset;
  AnsweringAgent answers(TestDomain(offset), {2}, "above 100 m");
  std::string out;
  EXPECT_EQ(RunCmd(Domain(offset) + " --vehicle 2 circle --radius 50 --speed 0.1 --mission-id 9",
                   &out, true),
            4);
  EXPECT_NE(out.find("vehicle 2 refused mission 9: circle.radius_m: above 100 m"),
            std::string::npos)
      << out;
}

TEST(CmdMission, LandWithoutAtLandsWhereTheEstimateIs) {
  const int offset = kLandHereOffset;
  AnsweringAgent answers(TestDomain(offset), {5});
  auto code = std::async(std::launch::async, [&] {
    return RunCmd(Domain(offset) + " --wait 8 --vehicle 5 land --mission-id 3");
  });
  dds::Participant agent(TestDomain(offset));
  dds::Topic<sblimp_StateEstimate> state_topic(agent);
  dds::Topic<sblimp_Mission> mission_topic(agent);
  dds::Publisher out(agent, dds::VehiclePartition(5));
  dds::Subscriber in(agent, dds::VehiclePartition(5));
  dds::Writer<sblimp_StateEstimate> state(
      out, state_topic, dds::TopicQos<sblimp_StateEstimate>(dds::RunMode::kLockstep));
  dds::Reader<sblimp_Mission> missions(in, mission_topic,
                                       dds::TopicQos<sblimp_Mission>(dds::RunMode::kLockstep));
  dds::SampleBuffer<sblimp_Mission> buffer(4);
  dds::WaitSet waitset(agent);
  waitset.attach(missions, 0);
  bool got = false;
  for (int k = 0; k < 500 && !got; ++k) {
    sblimp_StateEstimate s{};
    s.vehicle_id = 5;
    s.p_WB = {1.5, -0.5, 2.0};
    state.write(s);
    waitset.wait(20ms);
    got = missions.take(buffer) > 0;
  }
  ASSERT_TRUE(got);
  EXPECT_EQ(code.get(), 0);
  agents::MissionOrder order;
  ASSERT_TRUE(agents::FromMission(buffer[0], 5, &order).ok());
  const auto& land = std::get<agents::LandAction>(order.action);
  EXPECT_EQ(land.x_W_m, 1.5);
  EXPECT_EQ(land.y_W_m, -0.5);
}

TEST(CmdArguments, BadArgumentsExit2) {
  const std::string d = Domain(kNoReaderOffset);
  const char* cases[] = {
      "",                                                     // no subcommand
      "bogus",                                                // unknown subcommand
      "--vehicle 3 circle --radius",                          // missing value
      "--vehicle 3 circle --speed 0.1",                       // missing --radius
      "circle --radius 1 --speed 0.1",                        // no --vehicle
      "--vehicle 3 circle --radius -1 --speed 0.1",           // refused by the seam
      "--vehicle 3 circle --radius 1e9 --speed 0.1",          // refused by the mission table
      "--vehicle 3 hover --at 1e300 0 1",                     // refused by the mission table
      "--vehicle 3 circle --radius 1 --speed 0.1 --plane xq", // bad choice
      "--vehicle 3 hover --at 1 2",                           // two of three numbers
      "--vehicle 3 hover --at 1 2 nan",                       // refused: not finite
      "--vehicle 3 helix --radius 1 --z-start 0 --z-end 1 --speed-start 0.1 "
      "--speed-end 0.2 --duration -5",                        // negative helix duration
      "--vehicle 3 waypoints --speed 0.1",                    // no point
      "--vehicle 3 figure-eight --radius 1",                  // neither speed nor period
      "--vehicle 70000 stop",                                 // id out of range
      "--domain 300 --vehicle 1 stop",                        // domain out of range
      "estop",                                                // neither --all nor --release
      "estop --all --release",                                // both
      "--vehicle 3 estop --all",                              // e-stop is swarm-wide
      "echo",                                                 // no topic
      "echo bogus",                                           // unknown topic
      "echo state --count 0",                                 // count must be > 0
  };
  for (const char* args : cases) EXPECT_EQ(RunCmd(d + " " + args), 2) << "args: " << args;
  EXPECT_EQ(RunCmd("--help"), 0);
}

}  // namespace
}  // namespace sblimp
