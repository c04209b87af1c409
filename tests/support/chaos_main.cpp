// sblimp-chaos: a participant on a run's domain that publishes well-typed
// but hostile samples on every topic a world or an agent takes input from,
// to show that none of them takes a blimp down (tests/scenarios:
// Scenario.HostilePublisherTakesNoBlimpDown). Test support, not a tool.
//
//   sblimp-chaos --domain D --vehicles 1,2,3 [--duration S] [--rate HZ] [--seed N]
//
// Per vehicle and cycle, one of each: a SensorTick and a Tick stamped far
// in the future or the past (its IMU sample NaN or far off, its pose
// captured after it was available), Imu and MocapPose the same, a Mission
// that is out of the mission table, outside the fence, of an unknown kind,
// for another vehicle, mission_id 0 or the 0x7fffff00, a RotorCommand
// at full thrust, a VehicleStatus saying "not ready", and a SimStatus with
// a NaN or absurd real-time factor. Not sent: an engaged e-stop (any
// participant may stop the swarm: that is its purpose) and samples that
// only a recording holds (GroundTruth, ContactEvent: see the issue note).
// Every writer writes one vehicle's samples (one Header.seq stream each),
// so a recorder sees no false gaps. Exit 0 after --duration.
#include <CLI/CLI.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <memory>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "sblimp/dds/dds.h"

namespace {

namespace dds = sblimp::dds;
constexpr std::int64_t kFarFuture_ns = 590'000'000'000'000'000;  // the 5.9e17 ns
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

template <typename T>
using WriterPtr = std::unique_ptr<dds::Writer<T>>;

// One vehicle's hostile writers, in its partition.
struct Target {
  Target(const dds::Participant& p, std::uint16_t vehicle, dds::Topic<sblimp_SensorTick>& st,
         dds::Topic<sblimp_Tick>& t, dds::Topic<sblimp_Imu>& i, dds::Topic<sblimp_MocapPose>& m,
         dds::Topic<sblimp_Mission>& mi, dds::Topic<sblimp_RotorCommand>& c,
         dds::Topic<sblimp_VehicleStatus>& s)
      : id(vehicle),
        pub(p, dds::VehiclePartition(vehicle)),
        sensor_tick(pub, st, dds::TopicQos<sblimp_SensorTick>(dds::RunMode::kLockstep)),
        tick(pub, t, dds::TopicQos<sblimp_Tick>(dds::RunMode::kLockstep)),
        imu(pub, i, dds::TopicQos<sblimp_Imu>(dds::RunMode::kLockstep)),
        mocap(pub, m, dds::TopicQos<sblimp_MocapPose>(dds::RunMode::kLockstep)),
        mission(pub, mi, dds::TopicQos<sblimp_Mission>(dds::RunMode::kLockstep)),
        stranger_mission(pub, mi, dds::TopicQos<sblimp_Mission>(dds::RunMode::kLockstep)),
        command(pub, c, dds::TopicQos<sblimp_RotorCommand>(dds::RunMode::kLockstep)),
        status(pub, s, dds::TopicQos<sblimp_VehicleStatus>(dds::RunMode::kLockstep)) {}
  // Hostile in what it says, not in how: every writer is matched (to the
  // run's recorder at least) before the first sample, as any publisher that
  // wants to be heard waits, so a recording of it has no gaps.
  bool Matched() const {
    return sensor_tick.matched_readers() > 0 && tick.matched_readers() > 0 &&
           imu.matched_readers() > 0 && mocap.matched_readers() > 0 &&
           mission.matched_readers() > 0 && stranger_mission.matched_readers() > 0 &&
           command.matched_readers() > 0 && status.matched_readers() > 0;
  }
  std::uint16_t id;
  dds::Publisher pub;
  dds::Writer<sblimp_SensorTick> sensor_tick;
  dds::Writer<sblimp_Tick> tick;
  dds::Writer<sblimp_Imu> imu;
  dds::Writer<sblimp_MocapPose> mocap;
  dds::Writer<sblimp_Mission> mission;
  dds::Writer<sblimp_Mission> stranger_mission;  // vehicle 4242, in this partition
  dds::Writer<sblimp_RotorCommand> command;
  dds::Writer<sblimp_VehicleStatus> status;
};

struct Chaos {
  std::mt19937_64 rng;
  long written = 0, refused_by_dds = 0;

  void Count(dds_return_t rc) { rc == DDS_RETCODE_OK ? ++written : ++refused_by_dds; }
  std::int64_t FarStamp(long cycle) {
    switch (cycle % 3) {
      case 0: return kFarFuture_ns;
      case 1: return -kFarFuture_ns;
      default: return static_cast<std::int64_t>(rng() >> 1);
    }
  }

  void Cycle(Target& v, long cycle) {
    const std::int64_t stamp = FarStamp(cycle);
    sblimp_Imu imu{};
    imu.header.stamp_ns = stamp;
    imu.vehicle_id = v.id;
    imu.gyro_B = sblimp_Vec3{cycle % 2 ? kNaN : 1e308, 0, 0};
    imu.accel_B = sblimp_Vec3{0, 0, 9.81};
    sblimp_MocapPose pose{};
    pose.header.stamp_ns = stamp;
    pose.capture_ns = stamp + 1'000'000;  // captured after it was available
    pose.vehicle_id = v.id;
    pose.p_WB = sblimp_Vec3{1e300, 0, 1};
    pose.q_WB = sblimp_Quat{1, 0, 0, 0};
    pose.tracking_valid = true;

    sblimp_SensorTick st{};
    st.header.stamp_ns = stamp;
    st.vehicle_id = v.id;
    st.tick_index = cycle % 2 ? rng() : static_cast<std::uint64_t>(cycle);
    st.t_ns = stamp;
    st.dt_ns = cycle % 2 ? std::numeric_limits<std::int64_t>::max() : 10'000'000;
    st.imu._buffer = &imu;
    st.imu._length = st.imu._maximum = 1;
    st.mocap._buffer = &pose;
    st.mocap._length = st.mocap._maximum = 1;
    Count(v.sensor_tick.write(st));

    sblimp_Tick t{};
    t.header.stamp_ns = stamp;
    t.vehicle_id = v.id;
    t.tick_index = st.tick_index;
    t.t_ns = stamp;
    t.dt_ns = st.dt_ns;
    Count(v.tick.write(t));
    Count(v.imu.write(imu));
    Count(v.mocap.write(pose));

    sblimp_Mission m{};
    m.header.stamp_ns = stamp;
    m.vehicle_id = v.id;
    m.mission_id = static_cast<std::uint32_t>(cycle);
    m.kind = sblimp_MISSION_KIND_CIRCLE;
    m.centre_W = sblimp_Vec3{0, 0, 1};
    m.normal_W = sblimp_Vec3{0, 0, 1};
    m.radius_m = 1.0;
    m.speed_start_mps = m.speed_end_mps = 0.1;
    switch (cycle % 6) {
      case 0:  // the issue's: out of the table, and a huge id
        m.mission_id = 0x7fffff00;
        m.radius_m = 1e9;
        m.speed_start_mps = m.speed_end_mps = 1e300;
        m.centre_W.x = 1e300;
        break;
      case 1: m.centre_W.y = kNaN; break;
      case 2: m.centre_W.x = 9999; break;  // in the table, outside every fence
      case 3: {  // a kind no build knows
        const std::int32_t unknown = 99;
        std::memcpy(&m.kind, &unknown, sizeof unknown);
        break;
      }
      case 4: m.mission_id = 0; break;
      default: m.radius_m = -1; break;
    }
    Count(v.mission.write(m));
    m.vehicle_id = 4242;  // a vehicle nobody flies, in this vehicle's partition
    Count(v.stranger_mission.write(m));

    sblimp_RotorCommand c{};
    c.header.stamp_ns = stamp;
    c.vehicle_id = v.id;
    c.tick = cycle % 2 ? 0 : rng();
    for (double& thrust : c.thrust_N) thrust = 0.15;
    c.armed = true;
    Count(v.command.write(c));

    sblimp_VehicleStatus s{};
    s.header.stamp_ns = stamp;
    s.vehicle_id = v.id;
    s.state = sblimp_SUPERVISOR_STATE_IDLE;
    s.ready = false;
    Count(v.status.write(s));
  }
};

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"sblimp-chaos: hostile samples on a run's domain (test support)"};
  int domain = 0;
  std::vector<int> vehicles;
  double duration_s = 10.0, rate_hz = 50.0;
  unsigned long long seed = 1;
  app.add_option("--domain", domain, "DDS domain id")->required()->check(CLI::Range(0, 232));
  app.add_option("--vehicles", vehicles, "vehicle ids, e.g. 1,2,3")
      ->required()->delimiter(',')->check(CLI::Range(0, 65535));
  app.add_option("--duration", duration_s, "[s]")->check(CLI::Range(0.0, 3600.0));
  app.add_option("--rate", rate_hz, "[Hz] cycles per second")->check(CLI::Range(1.0, 1000.0));
  app.add_option("--seed", seed, "random seed");
  CLI11_PARSE(app, argc, argv);

  dds::Participant participant(static_cast<dds_domainid_t>(domain));
  dds::Topic<sblimp_SensorTick> sensor_tick(participant);
  dds::Topic<sblimp_Tick> tick(participant);
  dds::Topic<sblimp_Imu> imu(participant);
  dds::Topic<sblimp_MocapPose> mocap(participant);
  dds::Topic<sblimp_Mission> mission(participant);
  dds::Topic<sblimp_RotorCommand> command(participant);
  dds::Topic<sblimp_VehicleStatus> status(participant);
  dds::Topic<sblimp_SimStatus> sim_status_topic(participant);
  dds::Publisher swarm(participant, dds::kSwarmPartition);
  dds::Writer<sblimp_SimStatus> sim_status(
      swarm, sim_status_topic, dds::TopicQos<sblimp_SimStatus>(dds::RunMode::kLockstep));
  std::vector<std::unique_ptr<Target>> targets;
  for (int v : vehicles)
    targets.push_back(std::make_unique<Target>(participant, static_cast<std::uint16_t>(v),
                                               sensor_tick, tick, imu, mocap, mission, command,
                                               status));
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  auto all_matched = [&] {
    for (const auto& t : targets)
      if (!t->Matched()) return false;
    return sim_status.matched_readers() > 0;
  };
  while (!all_matched() && std::chrono::steady_clock::now() < give_up)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  std::this_thread::sleep_for(std::chrono::milliseconds(200));  // the reverse direction too
  Chaos chaos{std::mt19937_64(seed)};
  const auto period = std::chrono::duration<double>(1.0 / rate_hz);
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(duration_s);
  long cycle = 0;
  for (auto next = std::chrono::steady_clock::now(); next < end; ++cycle) {
    for (auto& target : targets) chaos.Cycle(*target, cycle);
    sblimp_SimStatus s{};
    s.mode = sblimp_SIM_MODE_REALTIME;
    s.real_time_factor = cycle % 2 ? kNaN : 1e9;
    chaos.Count(sim_status.write(s));
    next += std::chrono::duration_cast<std::chrono::steady_clock::duration>(period);
    std::this_thread::sleep_until(next);
  }
  std::printf("sblimp-chaos: %ld cycles, %ld samples written, %ld refused by DDS itself\n", cycle,
              chaos.written, chaos.refused_by_dds);
  return 0;
}
