#include "sblimp/agents/agent_node.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <mutex>
#include <stdexcept>
#include <thread>
#include <variant>
#include <vector>

#include "sblimp/agents/agent_topics.h"
#include "sblimp/agents/mission_topic.h"
#include "sblimp/core/input_clock.h"
#include "sblimp/core/writer_sequences.h"
#include "sblimp/config/swarm_config.h"
#include "sblimp/physics/world_config.h"
#include "world_lock.h"

namespace sblimp::agents {
namespace {

using Clock = std::chrono::steady_clock;
constexpr std::chrono::milliseconds kPollSlice{20};

std::int64_t MonotonicNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now().time_since_epoch())
      .count();
}

core::InputClockParams ClockParams(dds::RunMode mode) {
  core::InputClockParams p;
  p.lockstep = mode == dds::RunMode::kLockstep;
  return p;
}

Rejection ToRejection(core::TimeCheck check) {
  switch (check) {
    case core::TimeCheck::kDuplicate: return Rejection::kDuplicate;
    case core::TimeCheck::kOutOfOrder: return Rejection::kOutOfOrder;
    default: return Rejection::kOutOfWindow;
  }
}

void CopyText(char* dst, std::size_t capacity, const char* text) {
  std::snprintf(dst, capacity, "%s", text);
}

}  // namespace

void AgentOptions::Validate() const {
  if (telemetry_every_ticks < 1) throw std::invalid_argument("telemetry_every_ticks: must be >= 1");
  if (!(std::isfinite(idle_exit_s) && idle_exit_s >= 0))
    throw std::invalid_argument("idle_exit_s: must be >= 0");
  if (const core::Status s = flight.Validate(); !s)
    throw std::invalid_argument(std::string(s.field()) + ": " + s.reason());
}

std::string AgentRunSummary::Text(std::uint16_t vehicle_id) const {
  char line[512];
  const sblimp_RejectionCounters& r = rejections;
  std::snprintf(line, sizeof line,
                "sblimp-agent %u: %llu ticks (last %llu), %lld samples missing, %lld rejected "
                "(%u foreign ticks, %u out of window, %u out of order, %u duplicates), "
                "%lld missions applied, %lld rejected, final state %s\n",
                vehicle_id, static_cast<unsigned long long>(ticks),
                static_cast<unsigned long long>(last_tick), static_cast<long long>(missing_samples),
                static_cast<long long>(rejected_samples), r.foreign_writer, r.out_of_window,
                r.out_of_order, r.duplicate, static_cast<long long>(missions_applied),
                static_cast<long long>(missions_rejected), final_state.c_str());
  return line;
}

struct AgentNode::Impl {
  Impl(const dds::Participant& participant, const AgentOptions& opts)
      : options((opts.Validate(), opts)),
        id(opts.vehicle_id),
        domain(static_cast<int>(participant.domain())),
        fc(opts.flight),
        tick_topic(participant),
        sensor_tick_topic(participant),
        mocap_topic(participant),
        imu_topic(participant),
        mission_topic(participant),
        estop_topic(participant),
        command_topic(participant),
        velocity_topic(participant),
        full_state_topic(participant),
        estimate_topic(participant),
        status_topic(participant),
        ack_topic(participant),
        sim_status_topic(participant),
        sub(participant, std::vector<std::string>{dds::VehiclePartition(id), dds::kSwarmPartition}),
        pub(participant, dds::VehiclePartition(id)),
        missions(sub, mission_topic, dds::TopicQos<sblimp_Mission>(opts.mode)),
        estops(sub, estop_topic, dds::TopicQos<sblimp_EmergencyStop>(opts.mode)),
        command(pub, command_topic, dds::TopicQos<sblimp_RotorCommand>(opts.mode)),
        velocity(pub, velocity_topic, dds::TopicQos<sblimp_VelocitySetpoint>(opts.mode)),
        full_state(pub, full_state_topic, dds::TopicQos<sblimp_FullStateSetpoint>(opts.mode)),
        estimate(pub, estimate_topic, dds::TopicQos<sblimp_StateEstimate>(opts.mode)),
        status(pub, status_topic, dds::TopicQos<sblimp_VehicleStatus>(opts.mode)),
        acks(pub, ack_topic, dds::TopicQos<sblimp_CommandAck>(opts.mode)),
        sim_statuses(sub, sim_status_topic, dds::TopicQos<sblimp_SimStatus>(opts.mode)),
        waitset(participant),
        mission_buffer(8),
        estop_buffer(8),
        sim_status_buffer(4),
        clock(ClockParams(opts.mode)) {
    // Lockstep: the world's SensorTick, one sample per tick with its
    // samples inline. Real time (hardware, sblimp-mocap): the per-sample
    // topics, fed as they arrive, and the Tick that steps.
    if (opts.mode == dds::RunMode::kLockstep) {
      sensor_ticks.emplace(sub, sensor_tick_topic, dds::TopicQos<sblimp_SensorTick>(opts.mode), 8,
                           [this](const sblimp_SensorTick& t, const dds_sample_info_t& info) {
                             const WorldLock::Verdict from = JudgeWriter(info);
                             std::lock_guard<std::mutex> lock(mutex);
                             OnSensorTick(t, info.publication_handle, from);
                           });
      world_lock.Watch(sensor_ticks->handle());
    } else {
      imu.emplace(sub, imu_topic, dds::TopicQos<sblimp_Imu>(opts.mode), 32,
                  [this](const sblimp_Imu& s, const dds_sample_info_t& info) {
                    std::lock_guard<std::mutex> lock(mutex);
                    OnImuSample(s, info.publication_handle, MonotonicNs());
                  });
      mocap.emplace(sub, mocap_topic, dds::TopicQos<sblimp_MocapPose>(opts.mode), 16,
                    [this](const sblimp_MocapPose& s, const dds_sample_info_t& info) {
                      std::lock_guard<std::mutex> lock(mutex);
                      OnMocapSample(s, info.publication_handle, MonotonicNs());
                    });
      ticks.emplace(sub, tick_topic, dds::TopicQos<sblimp_Tick>(opts.mode), 8,
                    [this](const sblimp_Tick& t, const dds_sample_info_t& info) {
                      const WorldLock::Verdict from = JudgeWriter(info);
                      std::lock_guard<std::mutex> lock(mutex);
                      OnTickSample(t, from);
                    });
      world_lock.Watch(ticks->handle());
    }
    waitset.attach(missions, 1);
    waitset.attach(estops, 2);
    if (opts.mission) file_order.emplace(MissionOrder{id, 0, *opts.mission, 0.0});
    else if (opts.land_at_start) file_order.emplace(MissionOrder{id, 0, StopAction{}, 0.0});
  }

  void Reject(Rejection why) {
    Count(why, &rejections);
    ++summary.rejected_samples;
  }

  // Receive thread, before the mutex: the world lock's handshake asks
  // Cyclone about the writer. A vehicle behind the bridge answers no one
  // (its setpoints go to the bridge): there, the first tick's writer is
  // the world.
  WorldLock::Verdict JudgeWriter(const dds_sample_info_t& info) {
    return world_lock.Accept(info.publication_handle, [this](const dds_guid_t& participant) {
      return !options.rotor_commands || command.matched_reader_of(participant);
    });
  }

  // Order per writer: a duplicate or reversed sample is refused; a gap
  // (lost samples) is counted and the sample kept.
  bool InOrder(core::WriterSequences* order, dds_instance_handle_t writer, std::uint64_t seq) {
    switch (order->Observe(writer, seq)) {
      case core::SequenceCheck::kDuplicate: Reject(Rejection::kDuplicate); return false;
      case core::SequenceCheck::kReversed: Reject(Rejection::kOutOfOrder); return false;
      default: break;
    }
    return true;
  }

  // One sample, fed at once (mutex held): as it arrives in real time, or
  // from its tick's SensorTick in lockstep (writer: the SensorTick's).
  void OnImuSample(const sblimp_Imu& s, dds_instance_handle_t writer, std::int64_t mono_ns) {
    if (!InOrder(&imu_order, writer, s.header.seq)) return;
    if (clock.CheckSample(s.header.stamp_ns, mono_ns) != core::TimeCheck::kOk)
      return Reject(Rejection::kOutOfWindow);
    core::ImuMeasurement m;
    Rejection why;
    if (FromImu(s, id, &m, &why)) (void)fc.OnImu(m);
    else Reject(why);
  }

  void OnMocapSample(const sblimp_MocapPose& s, dds_instance_handle_t writer,
                     std::int64_t mono_ns) {
    if (!InOrder(&mocap_order, writer, s.header.seq)) return;
    // Available within the window, and captured no later than available.
    if (clock.CheckSample(s.header.stamp_ns, mono_ns) != core::TimeCheck::kOk ||
        s.capture_ns > s.header.stamp_ns)
      return Reject(Rejection::kOutOfWindow);
    core::PoseMeasurement m;
    Rejection why;
    if (FromMocapPose(s, id, &m, &why)) (void)fc.OnMocap(m);
    else Reject(why);
  }

  // A tick from `from`: the world's moves the clock when the gate takes it.
  bool AcceptTick(WorldLock::Verdict from, std::uint16_t vehicle_id, std::uint64_t k,
                  std::int64_t t_ns, std::int64_t dt_ns, std::int64_t mono_ns) {
    if (from == WorldLock::Verdict::kForeign) {
      Reject(Rejection::kForeignWriter);
      return false;
    }
    if (vehicle_id != id) {
      Reject(Rejection::kUnknownVehicle);
      return false;
    }
    if (from == WorldLock::Verdict::kNewWorld) clock.Reset();
    const core::TimeCheck check = clock.AcceptTick(k, t_ns, dt_ns, mono_ns);
    if (check != core::TimeCheck::kOk) {
      Reject(ToRejection(check));
      return false;
    }
    return true;
  }

  // Real time: a tick is computed at once from what has arrived, and
  // answered from the receive thread, with no hand-off on the way.
  void OnTickSample(const sblimp_Tick& t, WorldLock::Verdict from) {
    if (!AcceptTick(from, t.vehicle_id, t.tick_index, t.t_ns, t.dt_ns, MonotonicNs())) return;
    last_tick_wall = Clock::now();
    ServeTick(t.tick_index, t.t_ns);
  }

  // Lockstep: tick k and its samples in one sample, fed as the per-sample
  // path fed them (IMU, then mocap) and served at once: nothing to wait for.
  // A refused tick's samples are refused with it.
  void OnSensorTick(const sblimp_SensorTick& t, dds_instance_handle_t writer,
                    WorldLock::Verdict from) {
    const std::int64_t mono_ns = MonotonicNs();
    if (!AcceptTick(from, t.vehicle_id, t.tick_index, t.t_ns, t.dt_ns, mono_ns)) return;
    for (std::uint32_t i = 0; i < t.imu._length; ++i) OnImuSample(t.imu._buffer[i], writer, mono_ns);
    for (std::uint32_t i = 0; i < t.mocap._length; ++i)
      OnMocapSample(t.mocap._buffer[i], writer, mono_ns);
    last_tick_wall = Clock::now();
    ServeTick(t.tick_index, t.t_ns);
  }

  void WriteAck(sblimp_CommandKind kind, std::uint32_t command_id, std::int64_t command_stamp_ns,
                const core::Status& outcome) {
    sblimp_CommandAck a{};
    a.header.stamp_ns = last_tick_t_ns;
    a.vehicle_id = id;
    a.kind = kind;
    a.command_id = command_id;
    a.command_stamp_ns = command_stamp_ns;
    a.applied = outcome.ok();
    CopyText(a.field, sizeof a.field, outcome.field());
    CopyText(a.reason, sizeof a.reason, outcome.reason());
    acks.write(a);
  }

  void RefuseMission(const sblimp_Mission& m, const core::Status& s) {
    AddSaturating(&rejections.missions_rejected, 1);
    spdlog::warn("vehicle {}: mission {} rejected: {}: {}", id, m.mission_id, s.field(), s.reason());
    WriteAck(sblimp_COMMAND_KIND_MISSION, m.mission_id, m.header.stamp_ns, s);
  }

  // A live mission must be in the mission table (FromMission), inside the
  // fence, and newer than its sender's last.
  core::Status CheckLiveMission(const MissionOrder& order) const {
    if (order.mission_id == 0) return core::Status::Reject("mission.mission_id", "0 means none");
    if (const auto* spec = std::get_if<core::TrajectorySpec>(&order.action))
      return core::CheckInsideGeofence(*spec, options.flight.geofence);
    if (const auto* land = std::get_if<LandAction>(&order.action)) {
      core::HoverSpec where;
      where.p_W_m = Eigen::Vector3d(land->x_W_m, land->y_W_m, options.flight.geofence.min_W_m.z());
      return core::CheckInsideGeofence(where, options.flight.geofence);
    }
    return core::Status::Ok();
  }

  // Missions and e-stops (the main loop, mutex held). Each sender's
  // missions are ordered by their own mission_id: another writer's id,
  // however large, orders only its own.
  void DrainOrders() {
    if (missions.take(mission_buffer) > 0)
      for (std::size_t i = 0; i < mission_buffer.size(); ++i) {
        const sblimp_Mission& m = mission_buffer[i];
        MissionOrder order;
        core::Status s = FromMission(m, id, &order);
        if (!s && IsUnknownVehicle(s)) {  // not addressed to this agent: no answer
          Count(Rejection::kUnknownVehicle, &rejections);
          continue;
        }
        if (s) s = CheckLiveMission(order);
        if (!s) {
          if (IsNonFinite(s)) Count(Rejection::kNonFinite, &rejections);
          else Count(Rejection::kOutOfRange, &rejections);
          RefuseMission(m, s);
          continue;
        }
        switch (mission_order.Observe(mission_buffer.info(i).publication_handle, m.mission_id)) {
          case core::SequenceCheck::kDuplicate: continue;  // seen again (latched)
          case core::SequenceCheck::kReversed:
            Count(Rejection::kOutOfOrder, &rejections);
            RefuseMission(m, core::Status::Reject("mission.mission_id",
                                                  "not above this sender's last mission"));
            continue;
          default: break;
        }
        live_order.emplace(LiveOrder{std::move(order), m.header.stamp_ns});
      }
    if (estops.take(estop_buffer) > 0)
      for (const sblimp_EmergencyStop& e : estop_buffer) {
        estop_changed = estop_changed || e.engaged != estop;
        estop = e.engaged;
        if (e.engaged)
          spdlog::warn("vehicle {}: EMERGENCY STOP from {}: {}", id, e.issuer, e.reason);
        // Taken: the next tick (within one control period) applies it.
        WriteAck(sblimp_COMMAND_KIND_EMERGENCY_STOP, e.engaged ? 1 : 0, e.header.stamp_ns,
                 core::Status::Ok());
      }
    if (sim_statuses.take(sim_status_buffer) > 0)
      for (std::size_t i = 0; i < sim_status_buffer.size(); ++i)
        if (world_lock.FromWorld(sim_statuses.handle(), sim_status_buffer.info(i).publication_handle))
          clock.SetRate(sim_status_buffer[i].real_time_factor);
  }

  // The swarm file's order (stamp_ns < 0: no sender to answer) or a live one.
  void ApplyOrder(const MissionOrder& order, std::int64_t t_ns, std::int64_t stamp_ns = -1) {
    const core::Status s = TryOrder(order, t_ns);
    if (s) {
      mission_id = order.mission_id;
      ++summary.missions_applied;
    } else {
      AddSaturating(&rejections.missions_rejected, 1);
      spdlog::warn("vehicle {}: mission {} not flown: {}: {}", id, order.mission_id, s.field(),
                   s.reason());
    }
    if (stamp_ns >= 0) WriteAck(sblimp_COMMAND_KIND_MISSION, order.mission_id, stamp_ns, s);
  }

  core::Status TryOrder(const MissionOrder& order, std::int64_t t_ns) {
    if (estop) return core::Status::Reject("emergency_stop", "engaged: release it first");
    fc.ResetSupervisor();  // leaves a latched state after a released e-stop
    if (const auto* spec = std::get_if<core::TrajectorySpec>(&order.action)) {
      if (const core::Status s = fc.SetMission(*spec, t_ns); !s) {
        Count(Rejection::kOutOfRange, &rejections);
        return s;
      }
    } else if (const auto* land = std::get_if<LandAction>(&order.action)) {
      fc.LandAt(land->x_W_m, land->y_W_m, t_ns);
    } else {
      fc.StopAndHold(t_ns);
    }
    return core::Status::Ok();
  }

  void ServeTick(std::uint64_t k, std::int64_t t_ns) {
    if (estop_changed) {
      fc.SetEmergencyStop(estop);
      estop_changed = false;
    }
    if (file_order) {
      ApplyOrder(*file_order, 0);
      file_order.reset();
    }
    if (live_order) {
      ApplyOrder(live_order->order, t_ns, live_order->stamp_ns);
      live_order.reset();
    }
    const core::SupervisorState before = last.supervisor.state;
    // The command goes out before the estimator's covariance work, which
    // only the telemetry reads: the world's round trip does not wait for it.
    last_tick_t_ns = t_ns;
    // The clock's gate already refused a tick before the last one.
    const bool ticked = static_cast<bool>(fc.TickCommand(t_ns, &last));
    if (!ticked) AddSaturating(&rejections.stale_input, 1);
    if (options.rotor_commands) {
      sblimp_RotorCommand c{};
      ToRotorCommand(id, k, t_ns, last, &c);
      command.write(c);
    }
    if (ticked) fc.CompleteEstimate(t_ns, &last);
    ++summary.ticks;
    summary.last_tick = k;
    const bool telemetry_due =
        summary.ticks % static_cast<std::uint64_t>(options.telemetry_every_ticks) == 0;
    if (telemetry_due || !options.rotor_commands) {
      sblimp_VelocitySetpoint v{};
      ToVelocitySetpoint(id, t_ns, last, &v);
      velocity.write(v);
      sblimp_FullStateSetpoint f{};
      ToFullStateSetpoint(id, t_ns, last, &f);
      full_state.write(f);
    }
    if (telemetry_due) {
      sblimp_StateEstimate e{};
      ToStateEstimate(id, k, t_ns, last, &e);
      estimate.write(e);
    }
    if (last.supervisor.state != before || summary.ticks % kStatusEveryTicks == 0)
      WriteStatus(true, k, t_ns);
  }

  // The counters, with the gaps summed from the per-writer orders.
  sblimp_RejectionCounters Rejections() const {
    sblimp_RejectionCounters r = rejections;
    r.sequence_gap = 0;
    AddSaturating(&r.sequence_gap, imu_order.counts().missing + mocap_order.counts().missing);
    return r;
  }

  void WriteStatus(bool ready, std::uint64_t k, std::int64_t t_ns) {
    sblimp_VehicleStatus s{};
    ToVehicleStatus(id, k, t_ns, ready, mission_id, last, &s);
    s.rejections = Rejections();
    status.write(s);
  }

  // Lockstep: the world can hear this agent's answers. Discovery runs each
  // way on its own: the world waits until its SensorTick writer knows this
  // agent's reader, and this agent announces itself ready only once its
  // RotorCommand writer knows a reader of the participant whose SensorTick
  // it hears; an answer written before that match never reaches the world,
  // and costs it a tick_timeout miss.
  bool WorldHearsAnswers() const {
    if (!sensor_ticks) return true;
    for (const dds_guid_t& world : dds::MatchedWriterParticipants(sensor_ticks->handle()))
      if (command.matched_reader_of(world)) return true;
    return false;
  }

  static constexpr std::uint64_t kStatusEveryTicks = 50;

  AgentOptions options;
  std::uint16_t id;
  int domain;
  WorldLock world_lock;  // the ticks' writer: the world this agent handshook with
  core::FlightComputer fc;
  dds::Topic<sblimp_Tick> tick_topic;
  dds::Topic<sblimp_SensorTick> sensor_tick_topic;
  dds::Topic<sblimp_MocapPose> mocap_topic;
  dds::Topic<sblimp_Imu> imu_topic;
  dds::Topic<sblimp_Mission> mission_topic;
  dds::Topic<sblimp_EmergencyStop> estop_topic;
  dds::Topic<sblimp_RotorCommand> command_topic;
  dds::Topic<sblimp_VelocitySetpoint> velocity_topic;
  dds::Topic<sblimp_FullStateSetpoint> full_state_topic;
  dds::Topic<sblimp_StateEstimate> estimate_topic;
  dds::Topic<sblimp_VehicleStatus> status_topic;
  dds::Topic<sblimp_CommandAck> ack_topic;
  dds::Topic<sblimp_SimStatus> sim_status_topic;
  dds::Subscriber sub;
  dds::Publisher pub;
  dds::Reader<sblimp_Mission> missions;
  dds::Reader<sblimp_EmergencyStop> estops;
  dds::Writer<sblimp_RotorCommand> command;
  dds::Writer<sblimp_VelocitySetpoint> velocity;
  dds::Writer<sblimp_FullStateSetpoint> full_state;
  dds::Writer<sblimp_StateEstimate> estimate;
  dds::Writer<sblimp_VehicleStatus> status;
  dds::Writer<sblimp_CommandAck> acks;
  dds::Reader<sblimp_SimStatus> sim_statuses;  // real time: the world's rate
  dds::WaitSet waitset;  // missions and e-stop, for the main loop
  dds::SampleBuffer<sblimp_Mission> mission_buffer;
  dds::SampleBuffer<sblimp_EmergencyStop> estop_buffer;
  dds::SampleBuffer<sblimp_SimStatus> sim_status_buffer;

  core::InputClock clock;  // world time, from the world's ticks only
  core::WriterSequences imu_order, mocap_order;  // Header.seq per writer
  core::WriterSequences mission_order;           // mission_id per sender
  std::int64_t last_tick_t_ns = 0;
  sblimp_RejectionCounters rejections{};
  // Orders to apply at the next tick: the swarm file's, then a live one
  // (with its sender's stamp, for the answer).
  struct LiveOrder {
    MissionOrder order;
    std::int64_t stamp_ns = 0;
  };
  std::optional<MissionOrder> file_order;
  std::optional<LiveOrder> live_order;
  std::uint32_t mission_id = 0;
  bool estop = false, estop_changed = false;
  core::FlightComputerOutput last;
  Clock::time_point last_tick_wall = Clock::now();
  AgentRunSummary summary;
  // Guards everything above against the listeners' receive thread.
  std::mutex mutex;
  // Push readers, declared last so they go first (dds_delete waits for a
  // running callback, which uses the members above).
  std::optional<dds::ListenerReader<sblimp_Imu>> imu;
  std::optional<dds::ListenerReader<sblimp_MocapPose>> mocap;
  std::optional<dds::ListenerReader<sblimp_Tick>> ticks;
  std::optional<dds::ListenerReader<sblimp_SensorTick>> sensor_ticks;
};

AgentNode::AgentNode(const dds::Participant& participant, const AgentOptions& options)
    : impl_(std::make_unique<Impl>(participant, options)) {}

AgentNode::~AgentNode() = default;

AgentRunSummary AgentNode::Run(const std::atomic<bool>& stop) {
  Impl& m = *impl_;
  if (m.options.rotor_commands) {
    auto next_log = Clock::now() + std::chrono::seconds(2);
    while (!stop.load() && !m.WorldHearsAnswers()) {
      if (Clock::now() >= next_log) {
        spdlog::info("vehicle {}: waiting for the world to hear its answers", m.id);
        next_log = Clock::now() + std::chrono::seconds(2);
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  }
  {
    std::lock_guard<std::mutex> lock(m.mutex);
    m.WriteStatus(true, 0, 0);  // the lockstep announcement
  }
  while (!stop.load()) {
    m.waitset.wait(kPollSlice);
    if (m.world_lock.TakeChange()) spdlog::warn("vehicle {}: ticks from a new world", m.id);
    if (const dds_instance_handle_t w = m.world_lock.TakeForeign(); w != 0)
      spdlog::warn(
          "vehicle {}: ticks refused from writer {:x}, which is not this agent's world (a stray "
          "publisher, or a second run on DDS domain {}: give each run its own --domain)",
          m.id, w, m.domain);
    std::lock_guard<std::mutex> lock(m.mutex);
    m.DrainOrders();
    if (m.options.idle_exit_s > 0 && m.summary.ticks > 0 &&
        Clock::now() - m.last_tick_wall > std::chrono::duration<double>(m.options.idle_exit_s))
      break;
  }
  std::lock_guard<std::mutex> lock(m.mutex);
  m.WriteStatus(false, m.summary.last_tick, m.last.supervisor.last_transition_ns);
  m.summary.rejections = m.Rejections();
  m.summary.missing_samples = m.summary.rejections.sequence_gap;
  m.summary.missions_rejected = m.summary.rejections.missions_rejected;
  m.summary.final_state = core::ToString(m.last.supervisor.state);
  return m.summary;
}

AgentOptions AgentOptionsFromFiles(const std::string& swarm_path, std::uint16_t vehicle_id) {
  const config::SwarmConfig swarm = config::LoadSwarmConfig(swarm_path);
  const config::VehicleEntry* entry = swarm.Find(vehicle_id);
  if (entry == nullptr)
    throw config::ConfigError(swarm_path + ": vehicles: no vehicle with id " +
                              std::to_string(vehicle_id));
  AgentOptions o;
  o.vehicle_id = vehicle_id;
  o.flight.believed = entry->believed_params;
  o.flight.geofence.enabled = true;
  o.flight.geofence.min_W_m = swarm.geofence_min_W_m;
  o.flight.geofence.max_W_m = swarm.geofence_max_W_m;
  const double smallest_side = (swarm.geofence_max_W_m - swarm.geofence_min_W_m).minCoeff();
  o.flight.geofence.margin_m = std::min(o.flight.geofence.margin_m, 0.25 * smallest_side);
  o.rotor_commands = entry->hardware_uri.empty();
  if (entry->hardware_uri.empty() || entry->hardware.virtual_crazyflie) {
    // A simulated vehicle: the estimator believes the world's sensor models.
    o.flight.estimator = physics::EstimatorNoiseFor(physics::LoadWorldConfig(swarm.world_path),
                                                   o.flight.estimator);
  }
  o.mission = entry->mission;
  o.land_at_start = entry->land;
  return o;
}

}  // namespace sblimp::agents
