#include "sim_node.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <mutex>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "sblimp/common/json_string.h"
#include "sblimp/dds/speaker_lock.h"
#include "sim_topics.h"

namespace sblimp::sim {
namespace {

using Clock = std::chrono::steady_clock;
constexpr std::chrono::milliseconds kPollSlice{20};
// How long the world waits at its end for its readers to acknowledge the
// last samples (a dead agent still matched never does).
constexpr std::chrono::milliseconds kAckTimeout{2000};
constexpr std::chrono::milliseconds kInterruptedAckTimeout{200};

dds::RunMode RunModeOf(SimMode mode) {
  return mode == SimMode::kLockstep ? dds::RunMode::kLockstep : dds::RunMode::kRealtime;
}

sblimp_SimMode IdlMode(SimMode mode) {
  switch (mode) {
    case SimMode::kLockstep: return sblimp_SIM_MODE_LOCKSTEP;
    case SimMode::kRealtime: return sblimp_SIM_MODE_REALTIME;
    case SimMode::kFreerun: return sblimp_SIM_MODE_FREERUN;
  }
  return sblimp_SIM_MODE_LOCKSTEP;
}

std::size_t MaxPerTick(double rate_hz, std::int64_t tick_ns) {
  return static_cast<std::size_t>(std::ceil(rate_hz * static_cast<double>(tick_ns) * 1e-9)) + 1;
}

std::string DigestHex(std::uint64_t digest) {
  char text[17];
  std::snprintf(text, sizeof text, "%016llx", static_cast<unsigned long long>(digest));
  return text;
}

}  // namespace

const char* ToString(SimMode mode) {
  switch (mode) {
    case SimMode::kLockstep: return "lockstep";
    case SimMode::kRealtime: return "realtime";
    case SimMode::kFreerun: return "freerun";
  }
  return "?";
}

void SimNodeOptions::Validate() const {
  if (tick_timeout.count() <= 0) throw std::invalid_argument("tick_timeout: must be > 0 ms");
  if (ready_timeout.count() < 0) throw std::invalid_argument("ready_timeout: must be >= 0 ms");
  if (!(std::isfinite(realtime_factor) && realtime_factor > 0 && realtime_factor <= 1000))
    throw std::invalid_argument("realtime_factor: must be in (0, 1000]");
  if (status_every_ticks < 1) throw std::invalid_argument("status_every_ticks: must be >= 1");
}

// One vehicle's writers, in its partition, and its per-run bookkeeping.
struct VehicleLink {
  VehicleLink(const dds::Participant& p, std::uint16_t vehicle_id, dds::RunMode mode,
              const dds::Topic<sblimp_Tick>& tick_topic,
              const dds::Topic<sblimp_SensorTick>& sensor_tick_topic,
              const dds::Topic<sblimp_MocapPose>& mocap_topic,
              const dds::Topic<sblimp_Imu>& imu_topic,
              const dds::Topic<sblimp_GroundTruth>& truth_topic,
              const dds::Topic<sblimp_ContactEvent>& contact_topic)
      : id(vehicle_id),
        publisher(p, dds::VehiclePartition(vehicle_id)),
        tick(publisher, tick_topic, dds::TopicQos<sblimp_Tick>(mode)),
        sensor_tick(publisher, sensor_tick_topic, dds::TopicQos<sblimp_SensorTick>(mode)),
        mocap(publisher, mocap_topic, dds::TopicQos<sblimp_MocapPose>(mode)),
        imu(publisher, imu_topic, dds::TopicQos<sblimp_Imu>(mode)),
        truth(publisher, truth_topic, dds::TopicQos<sblimp_GroundTruth>(mode)),
        contact(publisher, contact_topic, dds::TopicQos<sblimp_ContactEvent>(mode)) {}
  std::uint16_t id;
  dds::Publisher publisher;
  dds::Writer<sblimp_Tick> tick;
  dds::Writer<sblimp_SensorTick> sensor_tick;
  dds::Writer<sblimp_MocapPose> mocap;
  dds::Writer<sblimp_Imu> imu;
  dds::Writer<sblimp_GroundTruth> truth;
  dds::Writer<sblimp_ContactEvent> contact;
  std::array<sblimp_SampleRef, sblimp_MAX_SAMPLES_PER_TICK> refs{};
  // This tick's samples: the SensorTick's, then written on their own topics.
  std::array<sblimp_MocapPose, sblimp_MAX_SAMPLES_PER_TICK> tick_mocap{};
  std::array<sblimp_Imu, sblimp_MAX_SAMPLES_PER_TICK> tick_imu{};
  std::uint32_t n_mocap = 0, n_imu = 0;  // of them, this tick
  bool ready = false;  // the main thread's: read from VehicleStatus
  // Written by the command listener and the main thread, under
  // Impl::answer_mutex:
  bool awaited = false;       // lockstep: this tick is not complete without its answer
  bool answered = false;      // this tick
  bool has_command = false;   // a fresh command to apply this tick
  Eigen::Vector4d command_N = Eigen::Vector4d::Zero();
  bool command_armed = false;
  Clock::time_point published_at;  // when this tick's SensorTick was written
  // The rotor range a command must lie in (the true vehicle's, fixed).
  double u_min_N = 0, u_max_N = 0;
  // Its agent (the process announcing it, and its participant): the only
  // one whose statuses and commands count.
  std::unique_ptr<dds::SpeakerLock> agent = std::make_unique<dds::SpeakerLock>();
  std::shared_ptr<OnboardFirmware> firmware;  // null: flown by RotorCommand
  core::WatchdogStage watchdog = core::WatchdogStage::kIdle;  // last seen
  VehicleRunSummary summary;
};

struct SimNode::Impl {
  Impl(const dds::Participant& participant, physics::Simulation& simulation,
       const SimNodeOptions& opts)
      : sim(simulation),
        options(opts),
        mode(RunModeOf(opts.mode)),
        tick_topic(participant),
        sensor_tick_topic(participant),
        mocap_topic(participant),
        imu_topic(participant),
        truth_topic(participant),
        contact_topic(participant),
        command_topic(participant),
        status_topic(participant),
        sim_status_topic(participant),
        all(participant, dds::kAllPartitions),
        swarm(participant, dds::kSwarmPartition),
        statuses(all, status_topic, dds::TopicQos<sblimp_VehicleStatus>(mode)),
        sim_status(swarm, sim_status_topic, dds::TopicQos<sblimp_SimStatus>(mode)),
        status_buffer(256) {
    options.Validate();
    answer_latency_ns.reserve(kLatencySamples);
    dds::SetWriteBatching(options.write_batching);
    CheckTickCapacity(sim.mocap_rate_hz(), sim.imu_rate_hz());
    vehicles.reserve(sim.num_vehicles());
    for (std::size_t i = 0; i < sim.num_vehicles(); ++i) {
      vehicles.emplace_back(participant, static_cast<std::uint16_t>(sim.id(i)), mode, tick_topic,
                            sensor_tick_topic, mocap_topic, imu_topic, truth_topic, contact_topic);
      VehicleLink& v = vehicles.back();
      v.summary.id = v.id;
      v.u_min_N = sim.true_params(i).rotors.u_min_N;
      v.u_max_N = sim.true_params(i).rotors.u_max_N;
    }
    // Last: its callbacks use the vehicles.
    commands.emplace(all, command_topic, dds::TopicQos<sblimp_RotorCommand>(mode), 64,
                     [this](const sblimp_RotorCommand& c, const dds_sample_info_t& info) {
                       OnCommand(c, info.publication_handle, Clock::now());
                     });
    command_reader.store(commands->handle());
  }

  void CheckTickCapacity(double mocap_hz, double imu_hz) const {
    const std::size_t n = MaxPerTick(mocap_hz, sim.tick_ns()) + MaxPerTick(imu_hz, sim.tick_ns()) + 1;
    if (n > sblimp_MAX_SAMPLES_PER_TICK)
      throw std::invalid_argument(
          "sensors: up to " + std::to_string(n) + " samples per control tick (mocap, IMU, truth) " +
          "exceed the " + std::to_string(sblimp_MAX_SAMPLES_PER_TICK) +
          " a Tick lists: lower the sensor rates or raise control_hz");
  }

  // Main thread only (the answer lock does not cover the summary's events).
  void Event(VehicleLink* v, const std::string& what) {
    VehicleRunSummary& r = v->summary;
    if (r.events.size() >= kMaxVehicleEvents) {
      ++r.events_dropped;
      return;
    }
    r.events.push_back({static_cast<double>(sim.time_ns() - start_ns) * 1e-9, what});
  }

  void WatchdogEvents() {
    for (std::size_t i = 0; i < vehicles.size(); ++i) {
      const core::WatchdogStage stage = sim.outputs(i).watchdog;
      if (stage == vehicles[i].watchdog) continue;
      vehicles[i].watchdog = stage;
      Event(&vehicles[i], std::string("watchdog ") + core::ToString(stage));
    }
  }

  VehicleLink* Find(std::uint16_t id) {
    const int i = sim.index_of(id);
    return i < 0 ? nullptr : &vehicles[static_cast<std::size_t>(i)];
  }

  // What a Tick and a SensorTick of the current tick share.
  template <typename TickSample>
  void StampTick(std::uint16_t id, TickSample* s) const {
    s->header.stamp_ns = sim.time_ns();
    s->vehicle_id = id;
    s->tick_index = sim.tick();
    s->t_ns = sim.time_ns();
    s->dt_ns = sim.tick_ns();
  }

  // The SensorTick of every vehicle goes out first, each flushed at once:
  // it is all a lockstep agent waits for, so its answer is under way while
  // the same samples follow on their own topics (same Header.seq, taken
  // with reserve_seq) with the ground truth and the Tick, for the
  // recorder, echo and realtime readers.
  void Publish() {
    const std::int64_t t = sim.time_ns();
    published_tick = sim.tick();
    OpenTick();
    for (std::size_t i = 0; i < vehicles.size(); ++i) {
      VehicleLink& v = vehicles[i];
      const physics::VehicleTickOutputs& out = sim.outputs(i);
      const Clock::time_point started = Clock::now();
      v.n_mocap = v.n_imu = 0;
      for (const physics::MocapSample& m : out.mocap) {
        sblimp_MocapPose& s = v.tick_mocap[v.n_mocap++];
        s = sblimp_MocapPose{};
        ToMocapPose(v.id, m, &s);
        s.header.seq = v.mocap.reserve_seq();
      }
      for (const physics::ImuSample& m : out.imu) {
        if (v.firmware) {  // the firmware reads its IMU; the bridge publishes its log
          v.firmware->OnImu(m);
          continue;
        }
        sblimp_Imu& s = v.tick_imu[v.n_imu++];
        s = sblimp_Imu{};
        ToImu(v.id, m, &s);
        s.header.seq = v.imu.reserve_seq();
      }
      sblimp_SensorTick bundle{};
      StampTick(v.id, &bundle);
      dds::BorrowSequence(bundle.mocap, v.tick_mocap.data(), v.n_mocap);
      dds::BorrowSequence(bundle.imu, v.tick_imu.data(), v.n_imu);
      {  // before the write: its answer may be back before write() returns
        std::lock_guard<std::mutex> lock(answer_mutex);
        v.published_at = started;
      }
      v.sensor_tick.write(bundle);
      if (options.write_batching) v.sensor_tick.flush();
    }
    for (std::size_t i = 0; i < vehicles.size(); ++i) {
      VehicleLink& v = vehicles[i];
      std::uint32_t n = 0;
      for (std::uint32_t j = 0; j < v.n_mocap; ++j) {
        v.mocap.write_as_is(v.tick_mocap[j]);
        v.refs[n++] = sblimp_SampleRef{sblimp_SAMPLE_KIND_MOCAP_POSE, v.tick_mocap[j].header.seq};
      }
      for (std::uint32_t j = 0; j < v.n_imu; ++j) {
        v.imu.write_as_is(v.tick_imu[j]);
        v.refs[n++] = sblimp_SampleRef{sblimp_SAMPLE_KIND_IMU, v.tick_imu[j].header.seq};
      }
      sblimp_GroundTruth truth{};
      ToGroundTruth(v.id, t, sim.outputs(i), sim.true_params(i), &truth);
      v.truth.write(truth);
      DigestTruth(truth);
      v.refs[n++] = sblimp_SampleRef{sblimp_SAMPLE_KIND_GROUND_TRUTH, truth.header.seq};
      sblimp_Tick tick{};
      StampTick(v.id, &tick);
      dds::BorrowSequence(tick.samples, v.refs.data(), n);
      v.tick.write(tick);
      if (!options.write_batching) continue;
      v.mocap.flush();
      v.imu.flush();
      v.truth.flush();
      v.tick.flush();
    }
    // Each contact once per blimp in it, with one id for the event.
    for (const physics::ContactEvent& c : sim.contacts()) {
      const std::uint64_t id = next_contact_id++;
      for (const physics::BodyRef& body : {c.a, c.b}) {
        if (body.kind != physics::BodyRef::Kind::kBlimp) continue;
        VehicleLink* v = Find(static_cast<std::uint16_t>(body.id));
        if (v == nullptr) continue;
        sblimp_ContactEvent s{};
        ToContactEvent(v->id, id, t, c, &s);
        v->contact.write(s);
        v->contact.flush();
      }
    }
  }

  // FNV-1a over every published truth's state: equal digests mean
  // bit-identical ground truth.
  void DigestTruth(const sblimp_GroundTruth& g) {
    const double fields[] = {g.p_WB.x, g.p_WB.y, g.p_WB.z, g.q_WB.w, g.q_WB.x, g.q_WB.y, g.q_WB.z,
                             g.v_WB_W.x, g.v_WB_W.y, g.v_WB_W.z, g.w_WB_B.x, g.w_WB_B.y, g.w_WB_B.z};
    const auto* bytes = reinterpret_cast<const unsigned char*>(fields);
    for (std::size_t i = 0; i < sizeof fields; ++i) {
      truth_digest ^= bytes[i];
      truth_digest *= 0x100000001b3ull;
    }
  }

  void PublishStatus(double rtf, bool force) {
    if (!force && static_cast<std::int64_t>(sim.tick()) % options.status_every_ticks != 0) return;
    sblimp_SimStatus s{};
    s.header.stamp_ns = sim.time_ns();
    s.mode = IdlMode(options.mode);
    s.sim_time_ns = sim.time_ns();
    s.step_count = static_cast<std::uint64_t>(sim.world().steps());
    s.real_time_factor = rtf;
    s.missed_steps = static_cast<std::uint64_t>(missed_total);
    s.vehicle_count = static_cast<std::uint16_t>(vehicles.size());
    std::uint16_t ready = 0;
    for (const VehicleLink& v : vehicles) ready = static_cast<std::uint16_t>(ready + v.ready);
    s.ready_count = ready;
    s.seed = sim.seed();
    std::snprintf(s.world, sizeof s.world, "%s", options.world_name.c_str());
    sim_status.write(s);
    sim_status.flush();
  }

  void TakeStatuses() {
    if (statuses.take(status_buffer) < 0) return;
    for (std::size_t i = 0; i < status_buffer.size(); ++i) {
      const sblimp_VehicleStatus& s = status_buffer[i];
      VehicleLink* v = Find(s.vehicle_id);
      if (v == nullptr) continue;  // another world's vehicle, or hardware
      if (v->firmware) continue;   // its agent flies it through the bridge: never waited for
      // A new writer is a new agent process (e.g. restarted): after tick 0
      // in lockstep it joined late, whatever its ready flag said before.
      const dds_instance_handle_t writer = status_buffer.info(i).publication_handle;
      // While its agent's writer lives, no other participant speaks for
      // the vehicle (a stray or hostile status would unready it, or take
      // over its commands); a restarted agent is heard once the old one is
      // gone, from its next status.
      const dds_instance_handle_t before = v->agent->status_writer();
      if (!v->agent->Claim(statuses.handle(), writer)) {
        ++v->summary.foreign_statuses;
        continue;
      }
      if (before != 0 && writer != before && sim.tick() > 0 &&
          options.mode == SimMode::kLockstep) {
        v->summary.late_join = true;
        spdlog::warn("vehicle {}: a new agent at tick {} (restarted?)", v->id, sim.tick());
        Event(v, "new agent");
      }
      if (s.ready && !v->ready) {
        if (sim.tick() > 0 && options.mode == SimMode::kLockstep) v->summary.late_join = true;
        spdlog::info("vehicle {} ready at tick {}", v->id, sim.tick());
        Event(v, "agent ready");
      }
      if (!s.ready && v->ready) {
        spdlog::warn("vehicle {} not ready at tick {}", v->id, sim.tick());
        Event(v, "agent not ready");
      }
      v->ready = s.ready;
    }
    for (std::size_t i = 0; i < status_buffer.invalid_size(); ++i) {
      VehicleLink* v = Find(status_buffer.invalid(i).vehicle_id);
      if (v == nullptr || !v->ready) continue;
      if (status_buffer.invalid_info(i).instance_state != DDS_IST_ALIVE) {
        spdlog::warn("vehicle {}: its agent is gone (tick {})", v->id, sim.tick());
        Event(v, "agent gone");
        v->ready = false;
      }
    }
  }

  // Tick k is open for answers from here: every ready vehicle flown by
  // RotorCommand owes one (lockstep), none has given it yet.
  void OpenTick() {
    std::lock_guard<std::mutex> lock(answer_mutex);
    open_tick = sim.tick();
    unanswered = 0;
    for (VehicleLink& v : vehicles) {
      v.answered = false;
      v.awaited = options.mode == SimMode::kLockstep && v.ready && !v.firmware;
      unanswered += v.awaited;
    }
  }

  // On Cyclone's receive thread, as each command arrives: the answer is
  // taken, checked and timed where it lands, as ddsperf times its pongs,
  // and the main thread is woken once, by the tick's last answer.
  void OnCommand(const sblimp_RotorCommand& c, dds_instance_handle_t writer,
                 Clock::time_point received) {
    // Notified after the lock is released, so the main thread does not
    // wake only to wait for the mutex.
    if (Accept(c, writer, received)) all_answered.notify_one();
  }

  // Checks and stores one command; true when it completed the open tick.
  bool Accept(const sblimp_RotorCommand& c, dds_instance_handle_t writer,
              Clock::time_point received) {
    const int i = sim.index_of(c.vehicle_id);  // the vehicle list is fixed: safe here
    std::lock_guard<std::mutex> lock(answer_mutex);
    if (i < 0) {
      ++unknown_vehicle;
      return false;
    }
    VehicleLink& v = vehicles[static_cast<std::size_t>(i)];
    if (v.firmware) {  // flown by its on-board firmware, not by RotorCommand
      ++v.summary.rejected_commands;
      return false;
    }
    if (!v.agent->FromSpeaker(command_reader.load(), writer)) {  // stray or hostile: never flown
      ++v.summary.foreign_commands;
      return false;
    }
    Eigen::Vector4d thrust;
    if (!FromRotorCommand(c, v.u_min_N, v.u_max_N, &thrust)) {
      ++v.summary.rejected_commands;
      return false;
    }
    if (c.tick > open_tick) {  // a tick not yet published
      ++v.summary.rejected_commands;
      return false;
    }
    bool completed = false;
    if (options.mode == SimMode::kLockstep) {
      if (c.tick < open_tick || v.answered) {
        ++v.summary.late_commands;
        return false;
      }
      v.answered = true;
      if (answer_latency_ns.size() < answer_latency_ns.capacity())
        answer_latency_ns.push_back(
            std::chrono::duration_cast<std::chrono::nanoseconds>(received - v.published_at)
                .count());
      completed = v.awaited && --unanswered == 0;
    }
    v.has_command = true;
    v.command_N = thrust;
    v.command_armed = c.armed;
    return completed;
  }

  // At the end, until every reader (the recorder above all) has what the
  // world wrote: under packet loss the last ticks may still be on their
  // way, and a writer let go of drops what is not acknowledged yet.
  // Stopped by a signal, the readers may be stopping too (the launcher
  // killed, every child told at once): wait briefly, not kAckTimeout.
  void WaitForAcks(bool interrupted) {
    const auto timeout = interrupted ? kInterruptedAckTimeout : kAckTimeout;
    const auto deadline = Clock::now() + timeout;
    auto left = [&] {
      return std::max(Clock::duration::zero(), deadline - Clock::now());
    };
    bool acked = sim_status.wait_for_acks(left()) == DDS_RETCODE_OK;
    for (VehicleLink& v : vehicles)
      for (dds_return_t rc : {v.sensor_tick.wait_for_acks(left()), v.tick.wait_for_acks(left()),
                              v.mocap.wait_for_acks(left()), v.imu.wait_for_acks(left()),
                              v.truth.wait_for_acks(left()), v.contact.wait_for_acks(left())})
        acked = acked && rc == DDS_RETCODE_OK;
    if (!acked)
      spdlog::warn("not every reader acknowledged the last samples within {} ms (a dead agent, or "
                   "the recording misses the end)",
                   std::chrono::duration_cast<std::chrono::milliseconds>(timeout).count());
  }

  // A vehicle whose agent left is no longer waited for (main thread).
  void StopAwaitingTheGone() {
    std::lock_guard<std::mutex> lock(answer_mutex);
    for (VehicleLink& v : vehicles)
      if (v.awaited && !v.ready) {
        v.awaited = false;
        if (!v.answered) --unanswered;
      }
  }

  // The agent that announced `v` ready has its SensorTick (or Tick, e.g.
  // sblimp-responder) reader matched to v's writer. Discovery runs each
  // way on its own: a tick 0 written before this match never reaches the
  // agent, and costs a tick_timeout miss.
  bool AgentHearsTicks(const VehicleLink& v) const {
    dds_guid_t agent{};
    return dds::MatchedWriterParticipant(statuses.handle(), v.agent->status_writer(), &agent) &&
           (v.sensor_tick.matched_reader_of(agent) || v.tick.matched_reader_of(agent));
  }

  // Every writer of the world that a recorder reads (not SensorTick: its
  // samples go out again on their own topics) has a recorder's reader.
  bool RecorderHearsAll() const {
    if (!sim_status.matched_recorder()) return false;
    for (const VehicleLink& v : vehicles)
      if (!v.tick.matched_recorder() ||
          !v.mocap.matched_recorder() || !v.imu.matched_recorder() ||
          !v.truth.matched_recorder() || !v.contact.matched_recorder())
        return false;
    return true;
  }

  void WaitForReady(const std::atomic<bool>& stop) {
    const bool agents = options.mode == SimMode::kLockstep;
    if (options.ready_timeout.count() == 0 || (!agents && !options.await_recorder)) {
      TakeStatuses();
      return;
    }
    const auto deadline = Clock::now() + options.ready_timeout;
    auto next_log = Clock::now();
    while (!stop.load()) {
      TakeStatuses();
      std::string waiting;
      if (agents)
        for (const VehicleLink& v : vehicles)
          if (!v.ready || !AgentHearsTicks(v)) waiting += " vehicle " + std::to_string(v.id);
      if (options.await_recorder && !RecorderHearsAll()) waiting += " the recorder";
      if (waiting.empty()) return;
      if (Clock::now() >= deadline) {
        spdlog::warn("starting without{} (not ready after {} ms)", waiting,
                     options.ready_timeout.count());
        return;
      }
      if (Clock::now() >= next_log) {
        spdlog::info("waiting for{}", waiting);
        next_log = Clock::now() + std::chrono::seconds(2);
      }
      std::this_thread::sleep_for(kPollSlice);
    }
  }

  // Lockstep: until every awaited vehicle answered this tick, or the
  // timeout; the statuses are read each slice, so a dead agent is not
  // waited for longer than one.
  void WaitForAnswers(const std::atomic<bool>& stop) {
    const auto deadline = Clock::now() + options.tick_timeout;
    std::unique_lock<std::mutex> lock(answer_mutex);
    while (unanswered > 0 && !stop.load()) {
      const auto now = Clock::now();
      if (now >= deadline) break;
      const auto slice = std::min<Clock::duration>(deadline - now, kPollSlice);
      if (all_answered.wait_for(lock, slice, [&] { return unanswered == 0; })) break;
      lock.unlock();
      TakeStatuses();
      StopAwaitingTheGone();
      lock.lock();
    }
    for (VehicleLink& v : vehicles) {
      if (v.awaited && !v.answered) {
        ++v.summary.missed_ticks;
        ++missed_total;
      }
    }
  }

  void Apply() {
    std::lock_guard<std::mutex> lock(answer_mutex);
    for (VehicleLink& v : vehicles) {
      if (v.firmware) {
        Eigen::Vector4d thrust = Eigen::Vector4d::Zero();
        bool armed = false;
        v.firmware->Step(sim.time_ns(), &thrust, &armed);
        if (sim.Command(v.id, thrust, armed)) ++v.summary.commands;
        else ++v.summary.rejected_commands;
        continue;
      }
      if (!v.has_command) continue;
      v.has_command = false;
      if (sim.Command(v.id, v.command_N, v.command_armed)) ++v.summary.commands;
      else ++v.summary.rejected_commands;
    }
  }

  physics::Simulation& sim;
  SimNodeOptions options;
  dds::RunMode mode;
  dds::Topic<sblimp_Tick> tick_topic;
  dds::Topic<sblimp_SensorTick> sensor_tick_topic;
  dds::Topic<sblimp_MocapPose> mocap_topic;
  dds::Topic<sblimp_Imu> imu_topic;
  dds::Topic<sblimp_GroundTruth> truth_topic;
  dds::Topic<sblimp_ContactEvent> contact_topic;
  dds::Topic<sblimp_RotorCommand> command_topic;
  dds::Topic<sblimp_VehicleStatus> status_topic;
  dds::Topic<sblimp_SimStatus> sim_status_topic;
  dds::Subscriber all;
  dds::Publisher swarm;
  dds::Reader<sblimp_VehicleStatus> statuses;
  dds::Writer<sblimp_SimStatus> sim_status;
  dds::SampleBuffer<sblimp_VehicleStatus> status_buffer;
  std::vector<VehicleLink> vehicles;
  // The answers' side (OnCommand, on the receive thread): open_tick,
  // unanswered, the vehicles' answer fields, unknown_vehicle and
  // answer_latency_ns are under answer_mutex.
  std::mutex answer_mutex;
  std::condition_variable all_answered;
  std::uint64_t open_tick = 0;
  int unanswered = 0;  // awaited vehicles that have not answered open_tick
  std::uint64_t next_contact_id = 0;
  std::uint64_t truth_digest = 0xcbf29ce484222325ull;
  // Lockstep: wall time from writing a vehicle's SensorTick to its answer
  // arriving (on the receive thread).
  static constexpr std::size_t kLatencySamples = 1 << 20;
  std::vector<std::int64_t> answer_latency_ns;
  std::int64_t missed_total = 0;
  std::int64_t unknown_vehicle = 0;
  std::int64_t start_ns = 0;  // sim time of the run's start, for events
  std::uint64_t published_tick = UINT64_MAX;  // the last tick Publish wrote
  // Declared after everything its callback touches: destroyed first, and
  // its destruction waits for a running callback.
  std::atomic<dds_entity_t> command_reader{0};  // commands' handle, for the receive thread
  std::optional<dds::ListenerReader<sblimp_RotorCommand>> commands;
};

SimNode::SimNode(const dds::Participant& participant, physics::Simulation& sim,
                 const SimNodeOptions& options)
    : impl_(std::make_unique<Impl>(participant, sim, options)) {}

SimNode::~SimNode() = default;

void SimNode::AttachFirmware(std::uint16_t vehicle_id, std::shared_ptr<OnboardFirmware> firmware) {
  VehicleLink* v = impl_->Find(vehicle_id);
  if (v == nullptr)
    throw std::invalid_argument("vehicle " + std::to_string(vehicle_id) + ": not in the world");
  std::lock_guard<std::mutex> lock(impl_->answer_mutex);  // OnCommand reads it
  v->firmware = std::move(firmware);
  v->summary.onboard_firmware = v->firmware != nullptr;
}

SimRunSummary SimNode::Run(std::int64_t end_ns, const std::atomic<bool>& stop) {
  Impl& m = *impl_;
  physics::Simulation& sim = m.sim;
  m.start_ns = sim.time_ns();
  m.WaitForReady(stop);
  const auto wall_start = Clock::now();
  const std::int64_t sim_start_ns = sim.time_ns();
  const std::int64_t steps_start = sim.world().steps();
  auto rtf = [&] {
    const double wall = std::chrono::duration<double>(Clock::now() - wall_start).count();
    return wall > 0 ? static_cast<double>(sim.time_ns() - sim_start_ns) * 1e-9 / wall : 0.0;
  };
  std::int64_t contacts = 0;
  while (!stop.load() && (end_ns < 0 || sim.time_ns() < end_ns)) {
    m.TakeStatuses();
    m.Publish();
    m.PublishStatus(rtf(), false);
    if (m.options.mode == SimMode::kLockstep) m.WaitForAnswers(stop);
    if (stop.load()) break;
    m.Apply();
    if (const core::Status s = sim.AdvanceTick(); !s)
      throw std::runtime_error(std::string("simulation: ") + s.field() + ": " + s.reason());
    contacts += static_cast<std::int64_t>(sim.contacts().size());
    m.WatchdogEvents();
    if (m.options.mode == SimMode::kRealtime) {
      const auto due = wall_start + std::chrono::nanoseconds(static_cast<std::int64_t>(
                                        static_cast<double>(sim.time_ns() - sim_start_ns) /
                                        m.options.realtime_factor));
      while (!stop.load() && Clock::now() < due)
        std::this_thread::sleep_for(std::min<Clock::duration>(due - Clock::now(), kPollSlice));
    }
  }
  // The last state, so late joiners and the launcher see the end (unless
  // a stop came before the tick advanced: then it is out already, and the
  // same tick twice is one an agent refuses as a duplicate).
  if (m.published_tick != sim.tick()) m.Publish();
  m.PublishStatus(rtf(), true);
  for (auto& v : m.vehicles) {
    v.tick.flush();
    v.sensor_tick.flush();
    v.truth.flush();
  }
  m.WaitForAcks(stop.load());

  // Commands may still arrive: what they write is read under the lock.
  const std::lock_guard<std::mutex> lock(m.answer_mutex);
  SimRunSummary r;
  r.mode = m.options.mode;
  r.world = m.options.world_name;
  r.seed = sim.seed();
  r.ticks = sim.tick();
  r.physics_steps = sim.world().steps() - steps_start;
  r.sim_time_s = static_cast<double>(sim.time_ns() - sim_start_ns) * 1e-9;
  r.wall_time_s = std::chrono::duration<double>(Clock::now() - wall_start).count();
  r.real_time_factor = r.wall_time_s > 0 ? r.sim_time_s / r.wall_time_s : 0;
  r.missed_ticks = m.missed_total;
  r.unknown_vehicle_commands = m.unknown_vehicle;
  r.contacts = contacts;
  r.interrupted = stop.load();
  r.truth_digest = m.truth_digest;
  if (!m.answer_latency_ns.empty()) {
    std::vector<std::int64_t>& l = m.answer_latency_ns;
    auto quantile = [&](double q) {
      const auto k = static_cast<std::size_t>(q * static_cast<double>(l.size() - 1));
      std::nth_element(l.begin(), l.begin() + static_cast<std::ptrdiff_t>(k), l.end());
      return static_cast<double>(l[k]) * 1e-3;
    };
    r.answer_latency_p50_us = quantile(0.50);
    r.answer_latency_p99_us = quantile(0.99);
  }
  for (std::size_t i = 0; i < m.vehicles.size(); ++i) {
    VehicleRunSummary v = m.vehicles[i].summary;
    v.contacts = sim.counters(i).contacts;
    v.ready_at_end = m.vehicles[i].ready;
    if (m.vehicles[i].firmware) v.firmware_stage = m.vehicles[i].firmware->stage();
    v.watchdog = core::ToString(sim.outputs(i).watchdog);
    r.vehicles.push_back(v);
  }
  return r;
}

std::string SimRunSummary::Text() const {
  std::ostringstream o;
  char line[512];
  std::snprintf(line, sizeof line,
                "sblimp-sim %s, world %s, seed %llu%s\n"
                "  %llu ticks, %lld physics steps, %.2f s sim in %.2f s wall: %.2fx real time\n"
                "  missed ticks %lld, contacts %lld, commands for unknown vehicles %lld\n"
                "  ground truth digest %s; lockstep answer latency p50 %.0f us, p99 %.0f us\n",
                ToString(mode), world.c_str(), static_cast<unsigned long long>(seed),
                interrupted ? " (interrupted)" : "", static_cast<unsigned long long>(ticks),
                static_cast<long long>(physics_steps), sim_time_s, wall_time_s, real_time_factor,
                static_cast<long long>(missed_ticks), static_cast<long long>(contacts),
                static_cast<long long>(unknown_vehicle_commands), DigestHex(truth_digest).c_str(),
                answer_latency_p50_us, answer_latency_p99_us);
  o << line;
  o << "  vehicle  contacts  commands  missed  late  rejected  ready  watchdog\n";
  for (const VehicleRunSummary& v : vehicles) {
    const std::string firmware =
        v.onboard_firmware ? " (virtual Crazyflie: " + v.firmware_stage + ")" : "";
    std::snprintf(line, sizeof line, "  %7u  %8lld  %8lld  %6lld  %4lld  %8lld  %5s  %s%s%s\n",
                  v.id, static_cast<long long>(v.contacts), static_cast<long long>(v.commands),
                  static_cast<long long>(v.missed_ticks), static_cast<long long>(v.late_commands),
                  static_cast<long long>(v.rejected_commands), v.ready_at_end ? "yes" : "no",
                  v.watchdog.c_str(), v.late_join ? " (joined late)" : "", firmware.c_str());
    o << line;
  }
  return o.str();
}

std::string SimRunSummary::Json() const {
  std::ostringstream o;
  o.precision(9);
  o << "{\n  \"mode\": \"" << ToString(mode) << "\",\n  \"world\": " << common::JsonQuoted(world)
    << ",\n  \"seed\": " << seed << ",\n  \"ticks\": " << ticks
    << ",\n  \"physics_steps\": " << physics_steps << ",\n  \"sim_time_s\": " << sim_time_s
    << ",\n  \"wall_time_s\": " << wall_time_s << ",\n  \"real_time_factor\": " << real_time_factor
    << ",\n  \"missed_ticks\": " << missed_ticks
    << ",\n  \"unknown_vehicle_commands\": " << unknown_vehicle_commands
    << ",\n  \"contacts\": " << contacts << ",\n  \"interrupted\": " << (interrupted ? "true" : "false")
    << ",\n  \"truth_digest\": \"" << DigestHex(truth_digest) << "\""
    << ",\n  \"answer_latency_p50_us\": " << answer_latency_p50_us
    << ",\n  \"answer_latency_p99_us\": " << answer_latency_p99_us
    << ",\n  \"vehicles\": [";
  for (std::size_t i = 0; i < vehicles.size(); ++i) {
    const VehicleRunSummary& v = vehicles[i];
    o << (i ? "," : "") << "\n    {\"id\": " << v.id << ", \"contacts\": " << v.contacts
      << ", \"commands\": " << v.commands << ", \"missed_ticks\": " << v.missed_ticks
      << ", \"late_commands\": " << v.late_commands
      << ", \"rejected_commands\": " << v.rejected_commands
      << ", \"foreign_commands\": " << v.foreign_commands
      << ", \"foreign_statuses\": " << v.foreign_statuses
      << ", \"ready_at_end\": " << (v.ready_at_end ? "true" : "false")
      << ", \"late_join\": " << (v.late_join ? "true" : "false") << ", \"watchdog\": \""
      << v.watchdog << "\"";
    if (v.onboard_firmware) o << ", \"firmware_stage\": \"" << v.firmware_stage << "\"";
    o << ", \"events\": [";
    for (std::size_t k = 0; k < v.events.size(); ++k)
      o << (k ? ", " : "") << "{\"t_s\": " << v.events[k].t_s
        << ", \"what\": " << common::JsonQuoted(v.events[k].what) << "}";
    o << "], \"events_dropped\": " << v.events_dropped;
    o << "}";
  }
  o << "\n  ]\n}\n";
  return o.str();
}

}  // namespace sblimp::sim
