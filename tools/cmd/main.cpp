// sblimp-cmd: `ros2 topic pub/echo` for sblimp.
//
//   sblimp-cmd [--domain N] --vehicle 3[,4,...] circle --radius 1 --speed 0.1 [--center x y z]
//   sblimp-cmd --vehicle 3 hover --at x y z [--yaw-deg D]
//   sblimp-cmd --vehicle 3 helix | figure-eight | waypoints --point x y z ... | land | stop
//   sblimp-cmd estop --all [--reason TEXT]      (EmergencyStop, partition "swarm", engaged)
//   sblimp-cmd estop --release
//   sblimp-cmd echo TOPIC [--vehicle N] [--count K] [--timeout S]   (one JSON line per sample)
//
// Latched writes (Mission, EmergencyStop) are transient local: the sample
// lives only as long as its writer, so the writers stay until the answers
// are in. A mission waits (up to --wait s) until its writer has matched a
// reader, is written, and then waits (up to --timeout s, default 2) for the
// addressed agents' CommandAck: applied, or refused and why. A recorder is
// not an answer. The e-stop is written at once (a reader that matches later
// still gets it), and then reports which vehicles acknowledged it.
// Exit codes: 0 applied by every addressed vehicle (e-stop: acknowledged by
// at least one), 3 some vehicle did not answer within --timeout ("no agent
// for vehicle N answered"), 4 some vehicle refused it, 1 runtime error, 2
// bad arguments.

#include <CLI/CLI.hpp>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "sblimp/agents/mission_topic.h"
#include "sblimp/dds/dds.h"
#include "sblimp/record/sample_json.h"

namespace {

using namespace std::chrono_literals;
using sblimp::agents::MissionOrder;
using sblimp::agents::MissionSample;
namespace dds = sblimp::dds;
namespace core = sblimp::core;

constexpr int kExitOk = 0;
constexpr int kExitRuntime = 1;
constexpr int kExitUsage = 2;
constexpr int kExitNotDelivered = 3;
constexpr int kExitRefused = 4;
constexpr double kDegToRad = 3.14159265358979323846 / 180.0;

std::atomic<bool> g_stop{false};
extern "C" void OnSignal(int) { g_stop.store(true); }

struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

std::chrono::nanoseconds Seconds(double s) {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::duration<double>(s));
}

std::int64_t WallNowNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

std::string Issuer() {
  char host[64] = {};
  if (gethostname(host, sizeof host - 1) != 0) std::strcpy(host, "unknown");
  return std::string("sblimp-cmd@") + host;
}

// Increasing across invocations without state: tenths of a second since
// 2025-01-01 UTC (fits uint32 until 2038).
std::uint32_t DefaultMissionId() {
  constexpr std::int64_t k2025_s = 1735689600;
  const std::int64_t tenths = (WallNowNs() / 100'000'000) - k2025_s * 10;
  return static_cast<std::uint32_t>(tenths > 0 ? tenths : 1);
}

void CopyText(char* dst, std::size_t capacity, const std::string& text) {
  std::snprintf(dst, capacity, "%s", text.c_str());
}

// Options shared by the mission subcommands.
struct Common {
  std::vector<std::uint16_t> vehicles;
  int domain = 0;
  double wait_s = 2.0;
  std::optional<std::uint32_t> mission_id;
  double duration_s = 0.0;
  double timeout_s = 2.0;  ///< [s] how long to wait for the agents' answers
};

// The agents' answers (CommandAck, every partition), read from before the
// command is written so that none is missed.
class Answers {
 public:
  explicit Answers(const dds::Participant& participant)
      : topic_(participant),
        sub_(participant, dds::kAllPartitions),
        reader_(sub_, topic_, dds::TopicQos<sblimp_CommandAck>(dds::RunMode::kLockstep)),
        buffer_(64) {}
  /// The answers to (kind, command stamp) so far, by vehicle.
  std::map<std::uint16_t, sblimp_CommandAck> Poll(sblimp_CommandKind kind, std::int64_t stamp_ns) {
    while (reader_.take(buffer_) > 0)
      for (const sblimp_CommandAck& a : buffer_) heard_.push_back(a);
    std::map<std::uint16_t, sblimp_CommandAck> answers;
    for (const sblimp_CommandAck& a : heard_)
      if (a.kind == kind && a.command_stamp_ns == stamp_ns) answers[a.vehicle_id] = a;
    return answers;
  }

 private:
  dds::Topic<sblimp_CommandAck> topic_;
  dds::Subscriber sub_;
  dds::Reader<sblimp_CommandAck> reader_;
  dds::SampleBuffer<sblimp_CommandAck> buffer_;
  std::vector<sblimp_CommandAck> heard_;  // every answer since the start (a few)
};

// ---- Latched publishing --------------------------------------------------

// Writes each sample in its partition and, while the writers still hold
// them, returns `after_write()`: the exit code. With `await_readers` it
// first waits (up to --wait) until every writer has matched a reader.
template <typename T, typename AfterWrite>
int PublishLatched(const dds::Participant& participant, const std::vector<std::string>& partitions,
                   std::vector<T*> samples, const Common& common, const char* what,
                   bool await_readers, AfterWrite&& after_write) {
  dds::Topic<T> topic(participant);
  const dds::Qos qos = dds::TopicQos<T>(dds::RunMode::kLockstep);
  std::vector<std::unique_ptr<dds::Publisher>> publishers;
  std::vector<std::unique_ptr<dds::Writer<T>>> writers;
  for (const std::string& partition : partitions) {
    publishers.push_back(std::make_unique<dds::Publisher>(participant, partition));
    writers.push_back(std::make_unique<dds::Writer<T>>(*publishers.back(), topic, qos));
  }
  const auto give_up = std::chrono::steady_clock::now() + Seconds(common.wait_s);
  auto all_matched = [&] {
    for (const auto& w : writers)
      if (w->matched_readers() < 1) return false;
    return true;
  };
  while (await_readers && !all_matched() && std::chrono::steady_clock::now() < give_up &&
         !g_stop.load())
    std::this_thread::sleep_for(5ms);

  for (std::size_t i = 0; i < writers.size(); ++i) {
    samples[i]->header.stamp_ns = WallNowNs();
    const dds_return_t rc = writers[i]->write(*samples[i]);
    if (rc != DDS_RETCODE_OK) {
      std::fprintf(stderr, "sblimp-cmd: writing %s in %s failed (%d)\n", what,
                   partitions[i].c_str(), static_cast<int>(rc));
      return kExitRuntime;
    }
  }
  return after_write();
}

// Waits up to --timeout for every vehicle's answer to its sample; prints
// each. The exit code: 0 all applied, 4 one refused, 3 one never answered.
int AwaitMissionAnswers(Answers& answers, const std::vector<std::uint16_t>& vehicles,
                        const std::vector<sblimp_Mission*>& samples, const Common& common) {
  const auto give_up = std::chrono::steady_clock::now() + Seconds(common.timeout_s);
  std::map<std::uint16_t, sblimp_CommandAck> got;
  auto collect = [&] {
    for (std::size_t i = 0; i < vehicles.size(); ++i) {
      const auto heard = answers.Poll(sblimp_COMMAND_KIND_MISSION, samples[i]->header.stamp_ns);
      const auto it = heard.find(vehicles[i]);
      if (it != heard.end() && it->second.command_id == samples[i]->mission_id)
        got[vehicles[i]] = it->second;
    }
    return got.size() == vehicles.size();
  };
  while (!collect() && std::chrono::steady_clock::now() < give_up && !g_stop.load())
    std::this_thread::sleep_for(10ms);
  int code = kExitOk;
  for (std::uint16_t v : vehicles) {
    const auto it = got.find(v);
    if (it == got.end()) {
      std::fprintf(stderr,
                   "sblimp-cmd: no agent for vehicle %u answered within %.1f s (is it running, "
                   "and its world ticking, on domain %d?)\n",
                   static_cast<unsigned>(v), common.timeout_s, common.domain);
      code = std::max(code, kExitNotDelivered);
    } else if (!it->second.applied) {
      std::fprintf(stderr, "sblimp-cmd: vehicle %u refused mission %u: %s: %s\n",
                   static_cast<unsigned>(v), it->second.command_id, it->second.field,
                   it->second.reason);
      code = code == kExitNotDelivered ? code : kExitRefused;
    } else {
      std::fprintf(stderr, "sblimp-cmd: vehicle %u applied mission %u\n",
                   static_cast<unsigned>(v), it->second.command_id);
    }
  }
  return code;
}

// The e-stop's acknowledgements: until --timeout, or 0.5 s after the last
// new one. 0 when at least one vehicle acknowledged it, 3 when none did.
int AwaitEstopAnswers(Answers& answers, const sblimp_EmergencyStop& sample, const Common& common) {
  constexpr auto kQuietAfterLast = 500ms;
  const auto give_up = std::chrono::steady_clock::now() + Seconds(common.timeout_s);
  std::size_t seen = 0;
  auto last_new = std::chrono::steady_clock::now();
  while (std::chrono::steady_clock::now() < give_up && !g_stop.load()) {
    const std::size_t n =
        answers.Poll(sblimp_COMMAND_KIND_EMERGENCY_STOP, sample.header.stamp_ns).size();
    if (n > seen) {
      seen = n;
      last_new = std::chrono::steady_clock::now();
    }
    if (seen > 0 && std::chrono::steady_clock::now() - last_new > kQuietAfterLast) break;
    std::this_thread::sleep_for(10ms);
  }
  const auto heard = answers.Poll(sblimp_COMMAND_KIND_EMERGENCY_STOP, sample.header.stamp_ns);
  std::string list;
  for (const auto& [vehicle, ack] : heard) list += (list.empty() ? "" : ", ") + std::to_string(vehicle);
  if (heard.empty()) {
    std::fprintf(stderr, "sblimp-cmd: no vehicle acknowledged the e-stop within %.1f s\n",
                 common.timeout_s);
    return kExitNotDelivered;
  }
  std::fprintf(stderr, "sblimp-cmd: e-stop %s acknowledged by %zu vehicle(s): %s\n",
               sample.engaged ? "ENGAGED" : "release", heard.size(), list.c_str());
  return kExitOk;
}

// ---- Missions --------------------------------------------------------------

// The latest StateEstimate x, y of each vehicle (for `land` without --at).
std::map<std::uint16_t, std::pair<double, double>> CurrentXY(
    const dds::Participant& participant, const std::vector<std::uint16_t>& vehicles,
    double wait_s) {
  dds::Topic<sblimp_StateEstimate> topic(participant);
  std::vector<std::string> partitions;
  for (std::uint16_t v : vehicles) partitions.push_back(dds::VehiclePartition(v));
  dds::Subscriber sub(participant, partitions);
  dds::Reader<sblimp_StateEstimate> reader(
      sub, topic, dds::TopicQos<sblimp_StateEstimate>(dds::RunMode::kLockstep));
  dds::SampleBuffer<sblimp_StateEstimate> buffer(64);
  dds::WaitSet waitset(participant);
  waitset.attach(reader, 0);
  std::map<std::uint16_t, std::pair<double, double>> xy;
  const auto give_up = std::chrono::steady_clock::now() + Seconds(wait_s);
  while (xy.size() < vehicles.size() && std::chrono::steady_clock::now() < give_up &&
         !g_stop.load()) {
    waitset.wait(50ms);
    reader.take(buffer);
    for (const auto& s : buffer)
      if (std::isfinite(s.p_WB.x) && std::isfinite(s.p_WB.y))
        xy[s.vehicle_id] = {s.p_WB.x, s.p_WB.y};
  }
  return xy;
}

int SendMissions(const Common& common, const std::function<MissionOrder(std::uint16_t)>& make) {
  if (common.vehicles.empty()) throw UsageError("--vehicle is required for a mission");
  std::vector<MissionSample> samples;
  std::vector<std::string> partitions;
  const std::uint32_t id = common.mission_id.value_or(DefaultMissionId());
  for (std::uint16_t v : common.vehicles) {
    MissionOrder order = make(v);
    order.vehicle_id = v;
    order.mission_id = id;
    order.duration_s = common.duration_s;
    if (std::holds_alternative<core::TrajectorySpec>(order.action) &&
        std::holds_alternative<core::HelixSpec>(std::get<core::TrajectorySpec>(order.action)))
      order.duration_s = 0.0;  // the helix carries its own
    MissionSample sample;
    const core::Status status = sblimp::agents::ToMission(order, &sample);
    if (!status)
      throw UsageError(std::string("mission refused: ") + status.field() + ": " + status.reason());
    samples.push_back(std::move(sample));
    partitions.push_back(dds::VehiclePartition(v));
  }
  dds::Participant participant(static_cast<dds_domainid_t>(common.domain));
  Answers answers(participant);
  std::vector<sblimp_Mission*> pointers;
  for (auto& s : samples) pointers.push_back(&s.mission);
  const char* kind = sblimp::agents::MissionKindName(samples.front().mission);
  std::fprintf(stderr, "sblimp-cmd: mission %u (%s) for %zu vehicle(s)\n", id, kind,
               samples.size());
  return PublishLatched<sblimp_Mission>(participant, partitions, pointers, common, "Mission",
                                        true, [&] {
                                          return AwaitMissionAnswers(answers, common.vehicles,
                                                                     pointers, common);
                                        });
}

// ---- Echo ------------------------------------------------------------------

struct EchoOptions {
  std::string topic;
  std::optional<std::uint16_t> vehicle;
  std::optional<long> count;
  double timeout_s = 0.0;  // 0: until SIGINT
  int domain = 0;
};

template <typename T>
int Echo(const EchoOptions& o) {
  dds::Participant participant(static_cast<dds_domainid_t>(o.domain));
  dds::Topic<T> topic(participant);
  // Never back-pressure a world: sensor topics best effort (matches every
  // writer), the rest with their profile (latched: the current value).
  const dds::Qos qos = dds::TopicQos<T>(dds::RunMode::kRealtime);
  const std::string partition =
      (o.vehicle && sblimp::record::HasVehicleId<T>::value) ? dds::VehiclePartition(*o.vehicle)
                                                            : std::string(dds::kAllPartitions);
  dds::Subscriber sub(participant, partition);
  dds::Reader<T> reader(sub, topic, qos);
  dds::SampleBuffer<T> buffer(64);
  dds::WaitSet waitset(participant);
  waitset.attach(reader, 0);
  long printed = 0;
  const bool bounded = o.timeout_s > 0.0;
  const auto give_up = std::chrono::steady_clock::now() + Seconds(o.timeout_s);
  while (!g_stop.load()) {
    if (bounded && std::chrono::steady_clock::now() >= give_up) break;
    waitset.wait(50ms);
    if (reader.take(buffer) <= 0) continue;
    for (const T& sample : buffer) {
      if constexpr (sblimp::record::HasVehicleId<T>::value) {
        if (o.vehicle && sample.vehicle_id != *o.vehicle) continue;
      }
      const std::string line = sblimp::record::ToJson(sample);
      std::fwrite(line.data(), 1, line.size(), stdout);
      std::fputc('\n', stdout);
      std::fflush(stdout);
      if (o.count && ++printed >= *o.count) return kExitOk;
    }
  }
  if (o.count && printed < *o.count) {
    std::fprintf(stderr, "sblimp-cmd: echo %s: %ld of %ld sample(s) before the timeout\n",
                 o.topic.c_str(), printed, *o.count);
    return kExitRuntime;
  }
  return kExitOk;
}

using EchoFn = int (*)(const EchoOptions&);
const std::map<std::string, EchoFn>& EchoTopics() {
  static const std::map<std::string, EchoFn> topics = {
      {"tick", &Echo<sblimp_Tick>},
      {"mocap", &Echo<sblimp_MocapPose>},
      {"imu", &Echo<sblimp_Imu>},
      {"truth", &Echo<sblimp_GroundTruth>},
      {"contact", &Echo<sblimp_ContactEvent>},
      {"rotor", &Echo<sblimp_RotorCommand>},
      {"velocity", &Echo<sblimp_VelocitySetpoint>},
      {"fullstate", &Echo<sblimp_FullStateSetpoint>},
      {"state", &Echo<sblimp_StateEstimate>},
      {"onboard", &Echo<sblimp_OnboardEstimate>},
      {"link", &Echo<sblimp_LinkStatus>},
      {"battery", &Echo<sblimp_Battery>},
      {"mission", &Echo<sblimp_Mission>},
      {"status", &Echo<sblimp_VehicleStatus>},
      {"estop", &Echo<sblimp_EmergencyStop>},
      {"sim", &Echo<sblimp_SimStatus>},
      {"ack", &Echo<sblimp_CommandAck>},
  };
  return topics;
}

std::string EchoTopicList() {
  std::string list;
  for (const auto& [name, fn] : EchoTopics()) list += (list.empty() ? "" : ", ") + name;
  return list;
}

core::YawSpec FixedYaw(double yaw_deg) { return {core::YawMode::kFixed, yaw_deg * kDegToRad}; }

core::TurnDirection Direction(const std::string& d) {
  return d == "cw" ? core::TurnDirection::kNegative : core::TurnDirection::kPositive;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"sblimp-cmd: send missions and the swarm e-stop, echo any sblimp topic"};
  app.require_subcommand(1);
  app.fallthrough();
  Common common;
  app.add_option("--domain", common.domain, "DDS domain id (default 0)")->check(CLI::Range(0, 232));
  app.add_option("--vehicle", common.vehicles, "vehicle id(s), e.g. 3 or 1,2,3")
      ->delimiter(',')
      ->check(CLI::Range(0, 65535));
  app.add_option("--wait", common.wait_s, "latched writes: wait up to S s for readers (default 2)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--timeout", common.timeout_s,
                 "wait up to S s for the agents' answers (default 2)")
      ->check(CLI::Range(0.0, 3600.0));

  // Mission subcommands and their options.
  auto mission_options = [&](CLI::App* sub) {
    sub->add_option("--mission-id", common.mission_id,
                    "mission id (default: tenths of a second since 2025, increasing)");
    if (std::string(sub->get_name()) != "helix")
      sub->add_option("--duration", common.duration_s, "fly for S s (0: until replaced)")
          ->check(CLI::NonNegativeNumber);
  };

  std::vector<double> at;
  double yaw_deg = 0.0;
  auto* hover = app.add_subcommand("hover", "hold a point");
  hover->add_option("--at", at, "x y z [m]")->expected(3)->required();
  hover->add_option("--yaw-deg", yaw_deg, "yaw [deg]");
  mission_options(hover);

  core::CircleSpec circle;
  std::vector<double> center3;
  std::string plane = "xy", direction = "ccw";
  auto* circ = app.add_subcommand("circle", "constant-speed circle");
  circ->add_option("--radius", circle.radius_m, "[m]")->required();
  circ->add_option("--speed", circle.speed_mps, "[m/s]")->required();
  circ->add_option("--center", center3, "x y z [m] (default 0 0 0)")->expected(3);
  circ->add_option("--plane", plane, "xy (horizontal), xz or yz")
      ->check(CLI::IsMember({"xy", "xz", "yz"}));
  circ->add_option("--direction", direction, "ccw (e1 toward e2) or cw")
      ->check(CLI::IsMember({"ccw", "cw"}));
  circ->add_option("--yaw-deg", yaw_deg, "fixed yaw [deg]");
  mission_options(circ);

  core::HelixSpec helix;
  std::vector<double> center2;
  auto* hel = app.add_subcommand("helix", "horizontal circle climbing with a speed ramp");
  hel->add_option("--radius", helix.radius_m, "[m]")->required();
  hel->add_option("--center", center2, "x y [m] (default 0 0)")->expected(2);
  hel->add_option("--z-start", helix.z_start_m, "[m]")->required();
  hel->add_option("--z-end", helix.z_end_m, "[m]")->required();
  hel->add_option("--speed-start", helix.speed_start_mps, "[m/s]")->required();
  hel->add_option("--speed-end", helix.speed_end_mps, "[m/s]")->required();
  hel->add_option("--duration", helix.duration_s, "[s] > 0")->required();
  hel->add_option("--direction", direction, "ccw or cw")->check(CLI::IsMember({"ccw", "cw"}));
  hel->add_option("--yaw-deg", yaw_deg, "fixed yaw [deg]");
  mission_options(hel);

  core::FigureEightSpec eight;
  double eight_speed = 0.0;
  auto* fig = app.add_subcommand("figure-eight", "horizontal lemniscate (half-height = radius/2)");
  fig->add_option("--radius", eight.half_width_m, "half-width [m]")->required();
  auto* speed_opt = fig->add_option("--speed", eight_speed, "mean path speed [m/s]");
  auto* period_opt = fig->add_option("--period", eight.period_s, "one figure [s]");
  speed_opt->excludes(period_opt);
  fig->add_option("--center", center3, "x y z [m] (default 0 0 0)")->expected(3);
  fig->add_option("--yaw-deg", yaw_deg, "fixed yaw [deg]");
  mission_options(fig);

  core::WaypointsSpec way;
  std::vector<std::vector<double>> points;
  auto* wps = app.add_subcommand("waypoints", "straight segments at a cruise speed");
  wps->add_option("--point", points, "x y z [m], repeat in order")->expected(3)->required();
  wps->add_option("--speed", way.cruise_speed_mps, "cruise speed [m/s]")->required();
  wps->add_option("--yaw-deg", yaw_deg, "fixed yaw [deg]");
  mission_options(wps);

  std::vector<double> land_at;
  auto* land = app.add_subcommand("land", "descend to the floor, then motors off");
  land->add_option("--at", land_at, "x y [m] (default: where the vehicle is, from its estimate)")
      ->expected(2);
  mission_options(land);

  auto* stop = app.add_subcommand("stop", "stop in place, then motors off");
  mission_options(stop);

  bool estop_all = false, estop_release = false;
  std::string reason;
  auto* estop = app.add_subcommand("estop", "swarm emergency stop (partition \"swarm\")");
  auto* all_opt = estop->add_flag("--all", estop_all, "engage: every vehicle cuts its motors");
  auto* release_opt = estop->add_flag("--release", estop_release, "release a previous stop");
  all_opt->excludes(release_opt);
  estop->add_option("--reason", reason, "free text (128 chars)");

  EchoOptions echo_options;
  long echo_count = 0;
  auto* echo = app.add_subcommand("echo", "print samples of a topic, one JSON line each");
  echo->add_option("topic", echo_options.topic, "one of: " + EchoTopicList())->required();
  echo->add_option("--count", echo_count, "exit after K samples")->check(CLI::PositiveNumber);
  echo->add_option("--timeout", echo_options.timeout_s, "exit after S s (0: never)")
      ->check(CLI::NonNegativeNumber);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? kExitOk : kExitUsage;
  }

  struct sigaction action {};
  action.sa_handler = OnSignal;
  sigemptyset(&action.sa_mask);
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);

  try {
    if (echo->parsed()) {
      const auto it = EchoTopics().find(echo_options.topic);
      if (it == EchoTopics().end())
        throw UsageError("unknown topic '" + echo_options.topic + "'; one of: " + EchoTopicList());
      if (common.vehicles.size() > 1) throw UsageError("echo takes at most one --vehicle");
      if (!common.vehicles.empty()) echo_options.vehicle = common.vehicles.front();
      if (echo_count > 0) echo_options.count = echo_count;
      echo_options.domain = common.domain;
      return it->second(echo_options);
    }
    if (estop->parsed()) {
      if (!estop_all && !estop_release) throw UsageError("estop needs --all or --release");
      if (!common.vehicles.empty())
        throw UsageError("estop is swarm-wide: --vehicle does not apply");
      if (reason.size() > 128) throw UsageError("--reason is longer than 128 characters");
      sblimp_EmergencyStop sample{};
      sample.engaged = estop_all;
      CopyText(sample.issuer, sizeof sample.issuer, Issuer());
      CopyText(sample.reason, sizeof sample.reason, reason);
      dds::Participant participant(static_cast<dds_domainid_t>(common.domain));
      Answers answers(participant);
      std::fprintf(stderr, "sblimp-cmd: e-stop %s\n", estop_all ? "ENGAGED" : "released");
      return PublishLatched<sblimp_EmergencyStop>(
          participant, {dds::kSwarmPartition}, {&sample}, common, "EmergencyStop", false,
          [&] { return AwaitEstopAnswers(answers, sample, common); });
    }
    if (hover->parsed()) {
      return SendMissions(common, [&](std::uint16_t) {
        core::HoverSpec s;
        s.p_W_m = Eigen::Vector3d(at[0], at[1], at[2]);
        s.yaw_rad = yaw_deg * kDegToRad;
        return MissionOrder{0, 0, core::TrajectorySpec(s), 0.0};
      });
    }
    if (circ->parsed()) {
      if (!center3.empty()) circle.center_W_m = Eigen::Vector3d(center3[0], center3[1], center3[2]);
      circle.plane = plane == "xz"   ? core::CirclePlane::kXZ
                     : plane == "yz" ? core::CirclePlane::kYZ
                                     : core::CirclePlane::kXY;
      circle.direction = Direction(direction);
      circle.yaw = FixedYaw(yaw_deg);
      return SendMissions(common, [&](std::uint16_t) {
        return MissionOrder{0, 0, core::TrajectorySpec(circle), 0.0};
      });
    }
    if (hel->parsed()) {
      if (!center2.empty()) helix.center_xy_W_m = Eigen::Vector2d(center2[0], center2[1]);
      helix.direction = Direction(direction);
      helix.yaw = FixedYaw(yaw_deg);
      return SendMissions(common, [&](std::uint16_t) {
        return MissionOrder{0, 0, core::TrajectorySpec(helix), 0.0};
      });
    }
    if (fig->parsed()) {
      if (speed_opt->count() == 0 && period_opt->count() == 0)
        throw UsageError("figure-eight needs --speed or --period");
      if (!center3.empty()) eight.center_W_m = Eigen::Vector3d(center3[0], center3[1], center3[2]);
      eight.half_height_m = 0.5 * eight.half_width_m;
      if (speed_opt->count() > 0) {
        if (!(eight_speed > 0.0)) throw UsageError("--speed must be > 0");
        eight.period_s =
            sblimp::agents::FigureEightPerimeter_m(eight.half_width_m, eight.half_height_m) /
            eight_speed;
      }
      eight.yaw = FixedYaw(yaw_deg);
      return SendMissions(common, [&](std::uint16_t) {
        return MissionOrder{0, 0, core::TrajectorySpec(eight), 0.0};
      });
    }
    if (wps->parsed()) {
      for (const auto& p : points) way.points_W_m.emplace_back(p[0], p[1], p[2]);
      way.yaw = FixedYaw(yaw_deg);
      return SendMissions(common, [&](std::uint16_t) {
        return MissionOrder{0, 0, core::TrajectorySpec(way), 0.0};
      });
    }
    if (land->parsed()) {
      if (common.vehicles.empty()) throw UsageError("--vehicle is required for a mission");
      std::map<std::uint16_t, std::pair<double, double>> xy;
      if (land_at.empty()) {
        dds::Participant participant(static_cast<dds_domainid_t>(common.domain));
        xy = CurrentXY(participant, common.vehicles, common.wait_s);
        for (std::uint16_t v : common.vehicles)
          if (xy.count(v) == 0) {
            std::fprintf(stderr,
                         "sblimp-cmd: no StateEstimate from vehicle %u within %.1f s; pass "
                         "--at X Y\n",
                         static_cast<unsigned>(v), common.wait_s);
            return kExitRuntime;
          }
      }
      return SendMissions(common, [&](std::uint16_t v) {
        const auto p = land_at.empty() ? xy.at(v) : std::make_pair(land_at[0], land_at[1]);
        return MissionOrder{0, 0, sblimp::agents::LandAction{p.first, p.second}, 0.0};
      });
    }
    if (stop->parsed()) {
      return SendMissions(common, [&](std::uint16_t) {
        return MissionOrder{0, 0, sblimp::agents::StopAction{}, 0.0};
      });
    }
  } catch (const UsageError& e) {
    std::fprintf(stderr, "sblimp-cmd: %s\n", e.what());
    return kExitUsage;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "sblimp-cmd: %s\n", e.what());
    return kExitRuntime;
  }
  return kExitUsage;
}
