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

// Every option of the command line and its subcommands. CLI11 keeps
// pointers into it: it stays where main made it.
struct Cli {
  Common common;
  std::vector<double> at;
  double yaw_deg = 0.0;
  core::CircleSpec circle;
  std::vector<double> center3;
  std::string plane = "xy", direction = "ccw";
  core::HelixSpec helix;
  std::vector<double> center2;
  core::FigureEightSpec eight;
  double eight_speed = 0.0;
  CLI::Option* speed_opt = nullptr;
  CLI::Option* period_opt = nullptr;
  core::WaypointsSpec way;
  std::vector<std::vector<double>> points;
  std::vector<double> land_at;
  bool estop_all = false, estop_release = false;
  std::string reason;
  EchoOptions echo_options;
  long echo_count = 0;
  CLI::App* hover = nullptr;
  CLI::App* circ = nullptr;
  CLI::App* hel = nullptr;
  CLI::App* fig = nullptr;
  CLI::App* wps = nullptr;
  CLI::App* land = nullptr;
  CLI::App* stop = nullptr;
  CLI::App* estop = nullptr;
  CLI::App* echo = nullptr;
};

void AddCommonOptions(CLI::App& app, Cli& c) {
  app.add_option("--domain", c.common.domain, "DDS domain id (default 0)")->check(CLI::Range(0, 232));
  app.add_option("--vehicle", c.common.vehicles, "vehicle id(s), e.g. 3 or 1,2,3")
      ->delimiter(',')
      ->check(CLI::Range(0, 65535));
  app.add_option("--wait", c.common.wait_s, "latched writes: wait up to S s for readers (default 2)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--timeout", c.common.timeout_s,
                 "wait up to S s for the agents' answers (default 2)")
      ->check(CLI::Range(0.0, 3600.0));
}

// Options every mission subcommand has.
void AddMissionOptions(CLI::App* sub, Common& common) {
  sub->add_option("--mission-id", common.mission_id,
                  "mission id (default: tenths of a second since 2025, increasing)");
  if (std::string(sub->get_name()) != "helix")
    sub->add_option("--duration", common.duration_s, "fly for S s (0: until replaced)")
        ->check(CLI::NonNegativeNumber);
}

// hover, circle, helix.
void AddShapeCommands(CLI::App& app, Cli& c) {
  c.hover = app.add_subcommand("hover", "hold a point");
  c.hover->add_option("--at", c.at, "x y z [m]")->expected(3)->required();
  c.hover->add_option("--yaw-deg", c.yaw_deg, "yaw [deg]");
  AddMissionOptions(c.hover, c.common);

  c.circ = app.add_subcommand("circle", "constant-speed circle");
  c.circ->add_option("--radius", c.circle.radius_m, "[m]")->required();
  c.circ->add_option("--speed", c.circle.speed_mps, "[m/s]")->required();
  c.circ->add_option("--center", c.center3, "x y z [m] (default 0 0 0)")->expected(3);
  c.circ->add_option("--plane", c.plane, "xy (horizontal), xz or yz")
      ->check(CLI::IsMember({"xy", "xz", "yz"}));
  c.circ->add_option("--direction", c.direction, "ccw (e1 toward e2) or cw")
      ->check(CLI::IsMember({"ccw", "cw"}));
  c.circ->add_option("--yaw-deg", c.yaw_deg, "fixed yaw [deg]");
  AddMissionOptions(c.circ, c.common);

  c.hel = app.add_subcommand("helix", "horizontal circle climbing with a speed ramp");
  c.hel->add_option("--radius", c.helix.radius_m, "[m]")->required();
  c.hel->add_option("--center", c.center2, "x y [m] (default 0 0)")->expected(2);
  c.hel->add_option("--z-start", c.helix.z_start_m, "[m]")->required();
  c.hel->add_option("--z-end", c.helix.z_end_m, "[m]")->required();
  c.hel->add_option("--speed-start", c.helix.speed_start_mps, "[m/s]")->required();
  c.hel->add_option("--speed-end", c.helix.speed_end_mps, "[m/s]")->required();
  c.hel->add_option("--duration", c.helix.duration_s, "[s] > 0")->required();
  c.hel->add_option("--direction", c.direction, "ccw or cw")->check(CLI::IsMember({"ccw", "cw"}));
  c.hel->add_option("--yaw-deg", c.yaw_deg, "fixed yaw [deg]");
  AddMissionOptions(c.hel, c.common);
}

// figure-eight, waypoints, land, stop.
void AddPathCommands(CLI::App& app, Cli& c) {
  c.fig = app.add_subcommand("figure-eight", "horizontal lemniscate (half-height = radius/2)");
  c.fig->add_option("--radius", c.eight.half_width_m, "half-width [m]")->required();
  c.speed_opt = c.fig->add_option("--speed", c.eight_speed, "mean path speed [m/s]");
  c.period_opt = c.fig->add_option("--period", c.eight.period_s, "one figure [s]");
  c.speed_opt->excludes(c.period_opt);
  c.fig->add_option("--center", c.center3, "x y z [m] (default 0 0 0)")->expected(3);
  c.fig->add_option("--yaw-deg", c.yaw_deg, "fixed yaw [deg]");
  AddMissionOptions(c.fig, c.common);

  c.wps = app.add_subcommand("waypoints", "straight segments at a cruise speed");
  c.wps->add_option("--point", c.points, "x y z [m], repeat in order")->expected(3)->required();
  c.wps->add_option("--speed", c.way.cruise_speed_mps, "cruise speed [m/s]")->required();
  c.wps->add_option("--yaw-deg", c.yaw_deg, "fixed yaw [deg]");
  AddMissionOptions(c.wps, c.common);

  c.land = app.add_subcommand("land", "descend to the floor, then motors off");
  c.land->add_option("--at", c.land_at, "x y [m] (default: where the vehicle is, from its estimate)")
      ->expected(2);
  AddMissionOptions(c.land, c.common);

  c.stop = app.add_subcommand("stop", "stop in place, then motors off");
  AddMissionOptions(c.stop, c.common);
}

void AddEstopAndEcho(CLI::App& app, Cli& c) {
  c.estop = app.add_subcommand("estop", "swarm emergency stop (partition \"swarm\")");
  auto* all_opt = c.estop->add_flag("--all", c.estop_all, "engage: every vehicle cuts its motors");
  auto* release_opt = c.estop->add_flag("--release", c.estop_release, "release a previous stop");
  all_opt->excludes(release_opt);
  c.estop->add_option("--reason", c.reason, "free text (128 chars)");

  c.echo = app.add_subcommand("echo", "print samples of a topic, one JSON line each");
  c.echo->add_option("topic", c.echo_options.topic, "one of: " + EchoTopicList())->required();
  c.echo->add_option("--count", c.echo_count, "exit after K samples")->check(CLI::PositiveNumber);
  c.echo->add_option("--timeout", c.echo_options.timeout_s, "exit after S s (0: never)")
      ->check(CLI::NonNegativeNumber);
}

int RunEcho(Cli& c) {
  const auto it = EchoTopics().find(c.echo_options.topic);
  if (it == EchoTopics().end())
    throw UsageError("unknown topic '" + c.echo_options.topic + "'; one of: " + EchoTopicList());
  if (c.common.vehicles.size() > 1) throw UsageError("echo takes at most one --vehicle");
  if (!c.common.vehicles.empty()) c.echo_options.vehicle = c.common.vehicles.front();
  if (c.echo_count > 0) c.echo_options.count = c.echo_count;
  c.echo_options.domain = c.common.domain;
  return it->second(c.echo_options);
}

int RunEstop(const Cli& c) {
  if (!c.estop_all && !c.estop_release) throw UsageError("estop needs --all or --release");
  if (!c.common.vehicles.empty()) throw UsageError("estop is swarm-wide: --vehicle does not apply");
  if (c.reason.size() > 128) throw UsageError("--reason is longer than 128 characters");
  sblimp_EmergencyStop sample{};
  sample.engaged = c.estop_all;
  CopyText(sample.issuer, sizeof sample.issuer, Issuer());
  CopyText(sample.reason, sizeof sample.reason, c.reason);
  dds::Participant participant(static_cast<dds_domainid_t>(c.common.domain));
  Answers answers(participant);
  std::fprintf(stderr, "sblimp-cmd: e-stop %s\n", c.estop_all ? "ENGAGED" : "released");
  return PublishLatched<sblimp_EmergencyStop>(
      participant, {dds::kSwarmPartition}, {&sample}, c.common, "EmergencyStop", false,
      [&] { return AwaitEstopAnswers(answers, sample, c.common); });
}

// The trajectory of the parsed shape subcommand (hover .. waypoints), or
// nullopt when the subcommand is not one of them.
std::optional<core::TrajectorySpec> ParsedTrajectory(Cli& c) {
  if (c.hover->parsed()) {
    core::HoverSpec s;
    s.p_W_m = Eigen::Vector3d(c.at[0], c.at[1], c.at[2]);
    s.yaw_rad = c.yaw_deg * kDegToRad;
    return core::TrajectorySpec(s);
  }
  if (c.circ->parsed()) {
    if (!c.center3.empty())
      c.circle.center_W_m = Eigen::Vector3d(c.center3[0], c.center3[1], c.center3[2]);
    c.circle.plane = c.plane == "xz"   ? core::CirclePlane::kXZ
                     : c.plane == "yz" ? core::CirclePlane::kYZ
                                       : core::CirclePlane::kXY;
    c.circle.direction = Direction(c.direction);
    c.circle.yaw = FixedYaw(c.yaw_deg);
    return core::TrajectorySpec(c.circle);
  }
  if (c.hel->parsed()) {
    if (!c.center2.empty()) c.helix.center_xy_W_m = Eigen::Vector2d(c.center2[0], c.center2[1]);
    c.helix.direction = Direction(c.direction);
    c.helix.yaw = FixedYaw(c.yaw_deg);
    return core::TrajectorySpec(c.helix);
  }
  if (c.fig->parsed()) {
    if (c.speed_opt->count() == 0 && c.period_opt->count() == 0)
      throw UsageError("figure-eight needs --speed or --period");
    if (!c.center3.empty())
      c.eight.center_W_m = Eigen::Vector3d(c.center3[0], c.center3[1], c.center3[2]);
    c.eight.half_height_m = 0.5 * c.eight.half_width_m;
    if (c.speed_opt->count() > 0) {
      if (!(c.eight_speed > 0.0)) throw UsageError("--speed must be > 0");
      c.eight.period_s =
          sblimp::agents::FigureEightPerimeter_m(c.eight.half_width_m, c.eight.half_height_m) /
          c.eight_speed;
    }
    c.eight.yaw = FixedYaw(c.yaw_deg);
    return core::TrajectorySpec(c.eight);
  }
  if (c.wps->parsed()) {
    for (const auto& p : c.points) c.way.points_W_m.emplace_back(p[0], p[1], p[2]);
    c.way.yaw = FixedYaw(c.yaw_deg);
    return core::TrajectorySpec(c.way);
  }
  return std::nullopt;
}

int RunLand(const Cli& c) {
  const Common& common = c.common;
  if (common.vehicles.empty()) throw UsageError("--vehicle is required for a mission");
  std::map<std::uint16_t, std::pair<double, double>> xy;
  if (c.land_at.empty()) {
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
    const auto p = c.land_at.empty() ? xy.at(v) : std::make_pair(c.land_at[0], c.land_at[1]);
    return MissionOrder{0, 0, sblimp::agents::LandAction{p.first, p.second}, 0.0};
  });
}

int RunParsed(Cli& c) {
  if (c.echo->parsed()) return RunEcho(c);
  if (c.estop->parsed()) return RunEstop(c);
  if (const auto trajectory = ParsedTrajectory(c)) {
    return SendMissions(c.common, [&](std::uint16_t) {
      return MissionOrder{0, 0, *trajectory, 0.0};
    });
  }
  if (c.land->parsed()) return RunLand(c);
  if (c.stop->parsed()) {
    return SendMissions(c.common, [&](std::uint16_t) {
      return MissionOrder{0, 0, sblimp::agents::StopAction{}, 0.0};
    });
  }
  return kExitUsage;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"sblimp-cmd: send missions and the swarm e-stop, echo any sblimp topic"};
  app.require_subcommand(1);
  app.fallthrough();
  Cli cli;
  AddCommonOptions(app, cli);
  AddShapeCommands(app, cli);
  AddPathCommands(app, cli);
  AddEstopAndEcho(app, cli);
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
    return RunParsed(cli);
  } catch (const UsageError& e) {
    std::fprintf(stderr, "sblimp-cmd: %s\n", e.what());
    return kExitUsage;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "sblimp-cmd: %s\n", e.what());
    return kExitRuntime;
  }
}
