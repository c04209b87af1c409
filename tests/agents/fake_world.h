#pragma once
// A world as an agent sees it, for tests in process: SensorTick out (each
// tick with one IMU sample), RotorCommand in.

#include <cstdint>
#include <vector>

#include "sblimp/dds/dds.h"

namespace sblimp::agents::testing {

inline constexpr std::int64_t kPeriod_ns = 10'000'000;  // 100 Hz, the worlds' control rate

struct FakeWorld {
  FakeWorld(dds_domainid_t domain, std::uint16_t vehicle)
      : id(vehicle),
        participant(domain),
        tick_topic(participant),
        command_topic(participant),
        pub(participant, dds::VehiclePartition(id)),
        sub(participant, dds::kAllPartitions),
        ticks(pub, tick_topic, dds::TopicQos<sblimp_SensorTick>(dds::RunMode::kLockstep)),
        commands(sub, command_topic, dds::TopicQos<sblimp_RotorCommand>(dds::RunMode::kLockstep)),
        answers(64) {}
  // Tick k at t_ns (default k periods), with one IMU sample stamped imu_ns.
  void Tick(std::uint64_t k, std::int64_t t_ns = -1, std::int64_t imu_ns = -1) {
    if (t_ns < 0) t_ns = static_cast<std::int64_t>(k) * kPeriod_ns;
    sblimp_SensorTick t{};
    t.header.stamp_ns = t_ns;
    t.vehicle_id = id;
    t.tick_index = k;
    t.t_ns = t_ns;
    t.dt_ns = kPeriod_ns;
    sblimp_Imu imu{};
    imu.header.stamp_ns = imu_ns < 0 ? t_ns : imu_ns;
    imu.header.seq = ++imu_seq;
    imu.vehicle_id = id;
    imu.accel_B = sblimp_Vec3{0, 0, 9.81};
    t.imu._buffer = &imu;
    t.imu._length = t.imu._maximum = 1;
    ticks.write(t);
  }
  bool Answered(std::uint64_t k) {
    while (commands.take(answers) > 0)
      for (const sblimp_RotorCommand& c : answers) served.push_back(c.tick);
    for (std::uint64_t s : served)
      if (s == k) return true;
    return false;
  }
  std::uint16_t id;
  dds::Participant participant;
  dds::Topic<sblimp_SensorTick> tick_topic;
  dds::Topic<sblimp_RotorCommand> command_topic;
  dds::Publisher pub;
  dds::Subscriber sub;
  dds::Writer<sblimp_SensorTick> ticks;
  dds::Reader<sblimp_RotorCommand> commands;
  dds::SampleBuffer<sblimp_RotorCommand> answers;
  std::vector<std::uint64_t> served;
  std::uint64_t imu_seq = 0;
};

}  // namespace sblimp::agents::testing
