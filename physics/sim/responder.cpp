// sblimp-responder: the smallest agent that honours the lockstep contract,
// for sblimp-sim's tests and its lockstep-over-DDS benchmark.
//
//   sblimp-responder --vehicles 1-50 [--domain N] [--mode lockstep|realtime]
//
// For each vehicle (one participant, a subscriber and publisher per vehicle
// partition) it announces VehicleStatus{ready}, and for every Tick it waits
// until it holds the MocapPose samples the tick lists, then answers
// RotorCommand{tick}: equal thrusts, the level hover thrust plus a
// proportional term on the height error to --height (from the newest
// listed pose), so the answers depend on the samples and a lost or
// reordered sample would change the run. It exits on SIGINT/SIGTERM or when
// --idle seconds pass without a tick, printing ticks answered per vehicle.
//
// In lockstep a vehicle is announced ready only once the world can hear
// it and it can hear the world (as sblimp-agent does): its RotorCommand
// writer is matched to a reader of the participant whose Tick it reads,
// and that participant's MocapPose writer is matched to its mocap reader.
// An answer written before the first match is lost (a tick_timeout miss).
#include <CLI/CLI.hpp>

#include <algorithm>
#include <atomic>
#include <csignal>
#include <cstdio>
#include <deque>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "sblimp/core/params.h"
#include "sblimp/dds/dds.h"
#include "sblimp/core/onboard.h"

namespace {

std::atomic<bool> g_stop{false};
extern "C" void OnSignal(int) { g_stop.store(true); }

using namespace sblimp;

struct Vehicle {
  Vehicle(const dds::Participant& p, std::uint16_t vehicle_id, dds::RunMode mode,
          const dds::Topic<sblimp_Tick>& tick_topic,
          const dds::Topic<sblimp_MocapPose>& mocap_topic,
          const dds::Topic<sblimp_RotorCommand>& command_topic,
          const dds::Topic<sblimp_VehicleStatus>& status_topic)
      : id(vehicle_id),
        sub(p, dds::VehiclePartition(vehicle_id)),
        pub(p, dds::VehiclePartition(vehicle_id)),
        mocap(sub, mocap_topic, dds::TopicQos<sblimp_MocapPose>(mode)),
        ticks(sub, tick_topic, dds::TopicQos<sblimp_Tick>(mode)),
        command(pub, command_topic, dds::TopicQos<sblimp_RotorCommand>(mode)),
        status(pub, status_topic, dds::TopicQos<sblimp_VehicleStatus>(mode)) {}
  std::uint16_t id;
  dds::Subscriber sub;
  dds::Publisher pub;
  // The mocap reader first: discovery announces endpoints in the order
  // they are made, so a world that has matched the Tick reader (what it
  // waits for) has seen this one too.
  dds::Reader<sblimp_MocapPose> mocap;
  dds::Reader<sblimp_Tick> ticks;
  dds::Writer<sblimp_RotorCommand> command;
  dds::Writer<sblimp_VehicleStatus> status;
  // Ticks waiting for their samples: index and the mocap seqs they list.
  struct Pending {
    std::uint64_t index;
    std::vector<std::uint64_t> mocap_seqs;
  };
  std::deque<Pending> pending;
  std::set<std::uint64_t> mocap_held;  // seqs received, not yet used
  double last_z_m = 0;
  bool have_z = false;
  std::uint64_t answered = 0;
  bool announced = false;

  // See the file comment.
  bool HearsAndIsHeardByTheWorld() const {
    const std::vector<dds_guid_t> mocap_writers = dds::MatchedWriterParticipants(mocap.handle());
    for (const dds_guid_t& world : dds::MatchedWriterParticipants(ticks.handle()))
      if (dds::ContainsGuid(mocap_writers, world) && command.matched_reader_of(world)) return true;
    return false;
  }
};

std::vector<std::uint16_t> ParseIds(const std::string& text) {
  std::vector<std::uint16_t> ids;
  std::size_t start = 0;
  while (start < text.size()) {
    const std::size_t comma = text.find(',', start);
    const std::string part = text.substr(start, comma == std::string::npos ? std::string::npos
                                                                            : comma - start);
    const std::size_t dash = part.find('-');
    const int lo = std::stoi(part.substr(0, dash));
    const int hi = dash == std::string::npos ? lo : std::stoi(part.substr(dash + 1));
    if (lo < 0 || hi > 65535 || lo > hi) throw std::invalid_argument("bad vehicle range " + part);
    for (int i = lo; i <= hi; ++i) ids.push_back(static_cast<std::uint16_t>(i));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return ids;
}

// How the responder answers: hover thrust plus a proportional pull toward
// height_m on the last tracked z, clamped to the default vehicle's rotors.
struct Answer {
  bool lockstep = true;  // wait for every sample a tick lists
  double height_m = 1.0;
  double gain_N_per_m = 0.05;
  core::VehicleParams params;  // the default vehicle
  double hover_N = core::LevelHoverThrust_N(params);
};

// Takes v's poses and ticks, answers every tick whose listed samples are all
// here, in order. Returns whether a tick came.
bool Serve(Vehicle& v, const Answer& a, dds::SampleBuffer<sblimp_MocapPose>* mocap_buffer,
           dds::SampleBuffer<sblimp_Tick>* tick_buffer) {
  if (v.mocap.take(*mocap_buffer) > 0)
    for (const sblimp_MocapPose& m : *mocap_buffer) {
      v.mocap_held.insert(m.header.seq);
      if (m.tracking_valid) {
        v.last_z_m = m.p_WB.z;
        v.have_z = true;
      }
    }
  bool ticked = false;
  if (v.ticks.take(*tick_buffer) > 0)
    for (const sblimp_Tick& tick : *tick_buffer) {
      Vehicle::Pending p{tick.tick_index, {}};
      for (std::uint32_t i = 0; i < tick.samples._length; ++i)
        if (tick.samples._buffer[i].kind == sblimp_SAMPLE_KIND_MOCAP_POSE)
          p.mocap_seqs.push_back(tick.samples._buffer[i].seq);
      v.pending.push_back(std::move(p));
      ticked = true;
    }
  while (!v.pending.empty()) {
    const Vehicle::Pending& p = v.pending.front();
    const bool complete = std::all_of(p.mocap_seqs.begin(), p.mocap_seqs.end(),
                                      [&](std::uint64_t s) { return v.mocap_held.count(s); });
    if (!complete && a.lockstep) break;
    for (std::uint64_t s : p.mocap_seqs) v.mocap_held.erase(s);
    const double error_m = v.have_z ? a.height_m - v.last_z_m : 0.0;
    const double u = std::clamp(a.hover_N + a.gain_N_per_m * error_m, a.params.rotors.u_min_N,
                                a.params.rotors.u_max_N);
    sblimp_RotorCommand c{};
    c.vehicle_id = v.id;
    c.tick = p.index;
    for (double& thrust : c.thrust_N) thrust = u;
    c.armed = true;
    v.command.write(c);
    ++v.answered;
    v.pending.pop_front();
  }
  return ticked;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"sblimp-responder: a minimal lockstep agent for tests and benchmarks"};
  std::string vehicles_text = "1";
  int domain = 0;
  std::string mode_name = "lockstep";
  double height_m = 1.0;
  double gain_N_per_m = 0.05;
  double idle_s = 5;
  app.add_option("--vehicles", vehicles_text, "ids, e.g. 1-50 or 1,3,5");
  app.add_option("--domain", domain, "DDS domain id")->check(CLI::Range(0, 232));
  app.add_option("--mode", mode_name)->check(CLI::IsMember({"lockstep", "realtime"}));
  app.add_option("--height", height_m, "height the answers steer to, m");
  app.add_option("--gain", gain_N_per_m, "thrust per m of height error, N/m");
  app.add_option("--idle", idle_s, "exit after this many seconds without a tick");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  std::vector<std::uint16_t> ids;
  try {
    ids = ParseIds(vehicles_text);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "sblimp-responder: --vehicles: %s\n", e.what());
    return 2;
  }
  std::signal(SIGINT, OnSignal);
  std::signal(SIGTERM, OnSignal);

  const dds::RunMode mode = mode_name == "lockstep" ? dds::RunMode::kLockstep
                                                    : dds::RunMode::kRealtime;
  dds::Participant participant(static_cast<dds_domainid_t>(domain));
  dds::Topic<sblimp_Tick> tick_topic(participant);
  dds::Topic<sblimp_MocapPose> mocap_topic(participant);
  dds::Topic<sblimp_RotorCommand> command_topic(participant);
  dds::Topic<sblimp_VehicleStatus> status_topic(participant);
  dds::WaitSet waitset(participant);
  std::vector<std::unique_ptr<Vehicle>> vehicles;
  for (std::uint16_t id : ids) {
    vehicles.push_back(std::make_unique<Vehicle>(participant, id, mode, tick_topic, mocap_topic,
                                                 command_topic, status_topic));
    waitset.attach(vehicles.back()->ticks, static_cast<dds_attach_t>(vehicles.size() - 1));
    waitset.attach(vehicles.back()->mocap, static_cast<dds_attach_t>(vehicles.size() - 1));
  }
  Answer answer;
  answer.lockstep = mode == dds::RunMode::kLockstep;
  answer.height_m = height_m;
  answer.gain_N_per_m = gain_N_per_m;
  const auto announce_the_ready = [&] {
    for (auto& v : vehicles) {
      if (v->announced) continue;
      if (mode == dds::RunMode::kLockstep && !v->HearsAndIsHeardByTheWorld()) continue;
      sblimp_VehicleStatus s{};
      s.vehicle_id = v->id;
      s.state = sblimp_SUPERVISOR_STATE_FLYING;
      s.ready = true;
      v->status.write(s);
      v->announced = true;
    }
  };

  dds::SampleBuffer<sblimp_Tick> tick_buffer(64);
  dds::SampleBuffer<sblimp_MocapPose> mocap_buffer(64);
  std::vector<dds_attach_t> triggered(vehicles.size() * 2 + 1);
  auto last_tick = std::chrono::steady_clock::now();
  while (!g_stop.load()) {
    announce_the_ready();
    const bool all_announced =
        std::all_of(vehicles.begin(), vehicles.end(), [](const auto& v) { return v->announced; });
    const dds_return_t n = waitset.wait(std::chrono::milliseconds(all_announced ? 50 : 5),
                                        triggered.data(), triggered.size());
    if (n <= 0) {
      if (std::chrono::steady_clock::now() - last_tick > std::chrono::duration<double>(idle_s))
        break;
      continue;
    }
    for (dds_return_t t = 0; t < std::min<dds_return_t>(n, static_cast<dds_return_t>(triggered.size())); ++t) {
      Vehicle& v = *vehicles[static_cast<std::size_t>(triggered[static_cast<std::size_t>(t)])];
      if (Serve(v, answer, &mocap_buffer, &tick_buffer)) last_tick = std::chrono::steady_clock::now();
    }
  }
  std::uint64_t total = 0;
  for (auto& v : vehicles) total += v->answered;
  std::printf("sblimp-responder: %zu vehicles, %llu ticks answered\n", vehicles.size(),
              static_cast<unsigned long long>(total));
  return 0;
}
