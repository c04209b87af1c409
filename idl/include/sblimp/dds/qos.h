#pragma once
/// @file
/// QoS profiles, named for their use. Writers and readers of one topic must
/// use the same profile (TopicQos<T> in topics.h picks it per type), or
/// DDS's requested-vs-offered rules may refuse to match them.
///
/// | profile  | reliability | durability      | history     | deadline |
/// |----------|-------------|-----------------|-------------|----------|
/// | sensor   | best effort (real time) / reliable (lockstep) | volatile | keep last 16 | - |
/// | command  | reliable    | volatile        | keep last 1 | 100 ms   |
/// | state    | reliable    | volatile        | keep last 1 | -        |
/// | latched  | reliable    | transient local | keep last 1 | -        |
/// | recorder | as the topic's writers | as the writers | keep all | -  |
///
/// The history column is what readers keep. A reliable writer keeps all
/// (WriterQos): Cyclone lets a keep-last writer overwrite a sample that a
/// reader has not acknowledged yet, so a recorder or agent that falls
/// behind (a busy CPU, a stalled disk, a lost packet) would lose it for
/// good. Keep-all holds it until every reader has it; the writer blocks
/// (at most kMaxBlockingTime) only when Cyclone's writer history passes
/// its high watermark (`Internal/Watermarks/WhcHigh`, raised in
/// deploy/cyclonedds/loopback.xml).

#include <dds/dds.h>

#include <chrono>
#include <cstdint>

namespace sblimp::dds {

/// Owns a dds_qos_t. Copyable (dds_copy_qos) and movable.
class Qos {
 public:
  /// Every policy unset: DDS defaults.
  Qos();
  ~Qos();
  Qos(const Qos& other);
  Qos& operator=(const Qos& other);
  Qos(Qos&& other) noexcept;
  Qos& operator=(Qos&& other) noexcept;

  /// The QoS an entity actually has (dds_get_qos); throws Error on failure.
  static Qos Of(dds_entity_t entity);

  /// For dds_qset_* / dds_qget_* on a profile; never null unless moved from.
  dds_qos_t* get() noexcept { return qos_; }
  const dds_qos_t* get() const noexcept { return qos_; }

 private:
  dds_qos_t* qos_;
};

/// How the world runs. Lockstep needs every sample delivered (determinism);
/// real time prefers the newest sample to a retransmitted old one.
enum class RunMode { kRealtime, kLockstep };

/// History depth of the sensor profile: more than one tick's samples of the
/// fastest sensor (IMU at 500 Hz against a 100 Hz tick is 5 per tick), so a
/// lockstep agent that reads once per tick loses none.
inline constexpr std::int32_t kSensorDepth = 16;
/// Offered and requested deadline of the command profile: a command stream
/// silent for longer is a dead or stuck agent.
inline constexpr std::chrono::milliseconds kCommandDeadline{100};
/// How long a reliable write may block when the writer's history is full.
inline constexpr std::chrono::milliseconds kMaxBlockingTime{100};

/// Tick, MocapPose, Imu, GroundTruth, ContactEvent: volatile, keep last
/// `depth`; best effort in real time, reliable in lockstep.
Qos SensorQos(RunMode mode, std::int32_t depth = kSensorDepth);
/// RotorCommand and setpoints: reliable, keep last 1, deadline `deadline`
/// (a reader with a longer requested deadline still matches).
Qos CommandQos(std::chrono::nanoseconds deadline = kCommandDeadline);
/// StateEstimate, OnboardEstimate, LinkStatus, Battery: reliable, keep last
/// 1, volatile: readers want the newest value, and none is silently lost.
Qos StateQos();
/// Mission, VehicleStatus, EmergencyStop, SimStatus: reliable, transient
/// local, keep last 1, so a reader that joins late gets the current value.
Qos LatchedQos();
/// For a reader of every sample of a topic (sblimp-record): the writers'
/// reliability and durability, so it matches them (a reliable reader never
/// matches a best-effort writer), keep all, no deadline.
Qos RecorderQos(const Qos& writer_profile);

/// What a writer of `profile` gets: a reliable profile's history becomes
/// keep all, and a transient-local one keeps its depth for late joiners
/// (durability_service history); best effort is unchanged. Writer<T>
/// applies it, so readers and writers still name one profile.
Qos WriterQos(const Qos& profile);

/// The use a topic's samples have; selects the profile.
enum class QosUse { kSensor, kCommand, kState, kLatched };
/// The profile for `use` in `mode` (mode matters for kSensor only).
Qos ProfileQos(QosUse use, RunMode mode);

}  // namespace sblimp::dds
