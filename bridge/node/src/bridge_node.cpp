#include "sblimp/bridge/bridge_node.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstring>
#include <map>
#include <mutex>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <thread>
#include <variant>

#include <spdlog/spdlog.h>

#include "sblimp/bridge/bridge_topics.h"
#include "sblimp/common/json_string.h"
#include "sblimp/crtp/codec.h"
#include "sblimp/crtp/quantize.h"
#include "sblimp/dds/speaker_lock.h"
#include "sblimp/link/crtp_link.h"

namespace sblimp::bridge {
namespace {

using Steady = std::chrono::steady_clock;

std::int64_t SteadyNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(Steady::now().time_since_epoch())
      .count();
}
std::int64_t RealtimeNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

// The supervisor states in which the vehicle's motors must be off. Read
// from the topic as bits: an unknown value is "fly" only if it is FLYING or
// HOLD, never loaded as the enum type.
enum class AgentIntent : std::uint8_t { kUnknown, kFly, kMotorsOff, kEmergencyStop };
AgentIntent IntentOf(std::int32_t state_bits) {
  switch (state_bits) {
    case sblimp_SUPERVISOR_STATE_FLYING:
    case sblimp_SUPERVISOR_STATE_HOLD:
      return AgentIntent::kFly;
    case sblimp_SUPERVISOR_STATE_IDLE:
    case sblimp_SUPERVISOR_STATE_ARMED:
    case sblimp_SUPERVISOR_STATE_MOTORS_OFF_LATCHED:
      return AgentIntent::kMotorsOff;
    case sblimp_SUPERVISOR_STATE_EMERGENCY_STOP:
      return AgentIntent::kEmergencyStop;
    default:
      return AgentIntent::kMotorsOff;  // garbage: the safe choice
  }
}

// Which thread serves a link: a Crazyradio dongle serves its vehicles in
// turn; every UDP link has its own.
std::string GroupKey(const BridgeVehicle& v) {
  if (const auto* r = std::get_if<link::RadioUri>(&v.uri)) return "radio:" + std::to_string(r->dongle);
  return "udp:" + std::to_string(v.id);
}

std::uint8_t PackedItemId(const BridgeVehicle& v) {
  if (const auto* r = std::get_if<link::RadioUri>(&v.uri)) return r->address[4];
  return static_cast<std::uint8_t>(v.id & 0xFF);
}

// Exit stops on a link without acks (UDP): repeated every 20 ms for 200 ms.
constexpr std::chrono::milliseconds kExitStopRepeat{20};
constexpr std::chrono::milliseconds kExitStopLinger{200};
constexpr std::int64_t kEstopResend_ns = 500'000'000;  // UDP may drop it; the firmware latches

}  // namespace

void BridgeOptions::Validate() const {
  if (vehicles.empty()) throw std::invalid_argument("vehicles: no hardware vehicle to bridge");
  if (const std::string e = connection.Validate(); !e.empty())
    throw std::invalid_argument("connection." + e);
  if (setpoint_valid_ms < connection.setpoint_resend_ms || setpoint_valid_ms > 450)
    throw std::invalid_argument("setpoint_valid_ms: must be in [setpoint_resend_ms, 450]");
  if (status_period_ms < 10 || status_period_ms > 10000)
    throw std::invalid_argument("status_period_ms: must be in [10, 10000]");
  if (idle_stop_every_ms < 10000 || idle_stop_every_ms > 240000)
    throw std::invalid_argument("idle_stop_every_ms: must be in [10000, 240000]");
  if (latency_samples < 1) throw std::invalid_argument("latency_samples: must be >= 1");
  std::map<std::uint16_t, int> seen;
  for (const BridgeVehicle& v : vehicles)
    if (++seen[v.id] > 1)
      throw std::invalid_argument("vehicles: vehicle " + std::to_string(v.id) + " twice");
}

std::vector<BridgeVehicle> HardwareVehicles(const config::SwarmConfig& swarm,
                                            const std::vector<int>& only_ids) {
  std::vector<BridgeVehicle> out;
  for (const int id : only_ids) {
    const config::VehicleEntry* e =
        id >= 0 && id <= 65535 ? swarm.Find(static_cast<std::uint16_t>(id)) : nullptr;
    if (e == nullptr || !e->HasLink())
      throw config::ConfigError(swarm.source + ": vehicles: no hardware vehicle with id " +
                                std::to_string(id));
  }
  for (const config::VehicleEntry& e : swarm.vehicles) {
    const std::optional<address::LinkUri> uri = e.LinkAddress();
    if (!uri) continue;
    if (!only_ids.empty() &&
        std::find(only_ids.begin(), only_ids.end(), static_cast<int>(e.id)) == only_ids.end())
      continue;
    out.push_back(BridgeVehicle{e.id, *uri, e.hardware});
  }
  return out;
}


link::BudgetReport CheckBridgeBudget(const BridgeOptions& options, const RadioBudgetOptions& radio) {
  const connection::ConnectionOptions& c = options.connection;
  const double downlink_hz = (c.log_imu ? 1000.0 / c.imu_period_ms : 0.0) +
                             (c.log_estimate ? 2 * 1000.0 / c.estimate_period_ms : 0.0) +
                             (c.log_battery ? 1000.0 / c.battery_period_ms : 0.0);
  std::map<int, link::RadioPlan> plans;
  std::map<int, bool> all_packed;
  for (const BridgeVehicle& v : options.vehicles) {
    const auto* uri = std::get_if<link::RadioUri>(&v.uri);
    if (uri == nullptr) continue;
    link::RadioPlan& plan = plans[uri->dongle];
    plan.radio_index = uri->dongle;
    plan.model = radio.model;
    plan.capacity_pkt_s = radio.capacity_pkt_s;
    plan.vehicles.push_back(link::VehicleRates{v.id, radio.setpoint_hz, radio.mocap_hz, downlink_hz});
    const bool packed = v.hardware.mocap == config::HardwareLink::MocapRoute::kPacked;
    const auto seen = all_packed.find(uri->dongle);
    all_packed[uri->dongle] = seen == all_packed.end() ? packed : seen->second && packed;
  }
  std::vector<link::RadioPlan> list;
  for (auto& [dongle, plan] : plans) {
    plan.extpose = all_packed[dongle] ? link::ExtposeMode::kPackedBroadcast : link::ExtposeMode::kPerVehicle;
    list.push_back(plan);
  }
  return link::CheckRadioBudget(list);
}

namespace {

struct LinkGroup {
  // A dongle's group: its packed poses are broadcast once per pass.
  bool radio = false;
  int dongle = 0;
  std::shared_ptr<link::Crazyradio> broadcaster;  // opened at the first broadcast
  std::vector<std::pair<std::size_t, crtp::PackedPoseItem>> pending_poses;  // (vehicle, item)
  std::uint64_t broadcasts = 0, broadcast_failures = 0;
  std::mutex mutex;
  std::condition_variable wake;
  bool dirty = false;
  std::vector<std::size_t> vehicles;  // indices into Impl::vehicles
  std::thread thread;
  void Notify() {
    {
      std::lock_guard<std::mutex> lock(mutex);
      dirty = true;
    }
    wake.notify_one();
  }
};

// What DDS delivered since the link thread last looked.
struct Mailbox {
  std::optional<sblimp_VelocitySetpoint> velocity;
  std::optional<sblimp_FullStateSetpoint> full_state;
  std::int64_t setpoint_arrival_ns = 0;  // steady
  std::optional<sblimp_MocapPose> pose;
  std::uint64_t poses_superseded = 0;  // replaced by a newer pose before the link thread took them
  std::optional<AgentIntent> intent;
  ClockOffset clock;
};

struct VehicleRoute {
  VehicleRoute(const dds::Participant& p, const BridgeVehicle& v, const BridgeOptions& o,
               const dds::Topic<sblimp_Imu>& imu_topic,
               const dds::Topic<sblimp_OnboardEstimate>& estimate_topic,
               const dds::Topic<sblimp_Battery>& battery_topic,
               const dds::Topic<sblimp_LinkStatus>& link_topic)
      : spec(v),
        publisher(p, dds::VehiclePartition(v.id)),
        subscriber(p, dds::VehiclePartition(v.id)),
        imu(publisher, imu_topic, dds::TopicQos<sblimp_Imu>(dds::RunMode::kRealtime)),
        estimate(publisher, estimate_topic,
                 dds::TopicQos<sblimp_OnboardEstimate>(dds::RunMode::kRealtime)),
        battery(publisher, battery_topic, dds::TopicQos<sblimp_Battery>(dds::RunMode::kRealtime)),
        link_status(publisher, link_topic,
                    dds::TopicQos<sblimp_LinkStatus>(dds::RunMode::kRealtime)) {
    connection::ConnectionOptions co = o.connection;
    if (v.hardware.controller >= 0) co.controller = v.hardware.controller;
    conn = std::make_unique<connection::Connection>(co, connection::Connection::FactoryFor(v.uri));
    summary.id = v.id;
    summary.uri = link::ToString(v.uri);
    latency_ns.reserve(std::min<std::size_t>(o.latency_samples, 1 << 16));
  }

  // Setpoints and statuses count only from the vehicle's agent (the
  // participant of its VehicleStatus writer): no other participant flies it.
  bool FromAgent(const dds_sample_info_t& info) {
    if (agent.FromSpeaker(setpoint_reader.load(), info.publication_handle)) return true;
    foreign_inputs.fetch_add(1);
    return false;
  }

  BridgeVehicle spec;
  dds::SpeakerLock agent;
  std::atomic<dds_entity_t> status_reader{0}, setpoint_reader{0};  // for the receive thread
  std::atomic<std::uint64_t> foreign_inputs{0};  // refused: not from its agent
  dds::Publisher publisher;
  dds::Subscriber subscriber;
  dds::Writer<sblimp_Imu> imu;
  dds::Writer<sblimp_OnboardEstimate> estimate;
  dds::Writer<sblimp_Battery> battery;
  dds::Writer<sblimp_LinkStatus> link_status;
  std::unique_ptr<connection::Connection> conn;
  LinkGroup* group = nullptr;

  std::mutex mutex;  // guards box
  Mailbox box;

  // Link thread only.
  ClockOffset clock;
  float last_gyro_dps[3] = {0, 0, 0};
  std::optional<AgentIntent> intent;
  bool estopped = false;
  std::int64_t last_estop_ns = 0;
  std::int64_t next_status_ns = 0;
  std::int64_t last_setpoint_ns = 0;  // anything through SendSetpoint, steady
  std::int64_t last_agent_ns = 0;     // last agent setpoint forwarded (or stop for its intent), steady
  bool silence_stopped = false;       // a silence stop went out on this connection, this silence
  bool was_connected = false;
  bool broadcast_poses = false;       // a radio vehicle with `mocap: packed`
  std::optional<connection::State> last_state;  // logged once per change
  std::string last_reason;
  std::int64_t health_window_ns = 0;  // start of the current 1 s health window
  link::LinkCounters health_before;
  BridgeVehicleSummary summary;
  std::vector<std::int64_t> latency_ns;
  std::size_t latency_next = 0;

  mutable std::mutex status_mutex;
  connection::Status status;
};

}  // namespace

struct BridgeNode::Impl {
  Impl(const dds::Participant& participant, const BridgeOptions& opts)
      : options(opts),
        imu_topic(participant),
        estimate_topic(participant),
        battery_topic(participant),
        link_topic(participant),
        velocity_topic(participant),
        full_state_topic(participant),
        mocap_topic(participant),
        status_topic(participant),
        estop_topic(participant),
        swarm(participant, dds::kSwarmPartition) {
    options.Validate();
    std::map<std::string, std::size_t> group_of;
    vehicles.reserve(options.vehicles.size());
    for (const BridgeVehicle& v : options.vehicles) {
      vehicles.push_back(std::make_unique<VehicleRoute>(participant, v, options, imu_topic,
                                                        estimate_topic, battery_topic, link_topic));
      const std::string key = GroupKey(v);
      if (group_of.count(key) == 0) {
        group_of[key] = groups.size();
        groups.push_back(std::make_unique<LinkGroup>());
      }
      LinkGroup& g = *groups[group_of[key]];
      g.vehicles.push_back(vehicles.size() - 1);
      vehicles.back()->group = &g;
      if (const auto* radio = std::get_if<link::RadioUri>(&v.uri)) {
        g.radio = true;
        g.dongle = radio->dongle;
        vehicles.back()->broadcast_poses =
            v.hardware.mocap == config::HardwareLink::MocapRoute::kPacked;
      }
    }
    for (auto& route : vehicles) AttachReaders(*route);
    estop_reader.emplace(swarm, estop_topic, dds::TopicQos<sblimp_EmergencyStop>(dds::RunMode::kRealtime),
                         8, [this](const sblimp_EmergencyStop& s, const dds_sample_info_t&) {
                           swarm_estop.store(s.engaged);
                           for (auto& g : groups) g->Notify();
                         });
  }

  void AttachReaders(VehicleRoute& r) {
    VehicleRoute* route = &r;
    auto notify = [route] { route->group->Notify(); };
    if (r.spec.hardware.setpoint == config::HardwareLink::Setpoint::kFullState) {
      full_state_readers.emplace_back(
          r.subscriber, full_state_topic,
          dds::TopicQos<sblimp_FullStateSetpoint>(dds::RunMode::kRealtime), 4,
          [route, notify](const sblimp_FullStateSetpoint& s, const dds_sample_info_t& info) {
            if (s.vehicle_id != route->spec.id) return;
            if (!route->FromAgent(info)) return;
            {
              std::lock_guard<std::mutex> lock(route->mutex);
              route->box.full_state = s;
              route->box.setpoint_arrival_ns = SteadyNs();
            }
            notify();
          });
      r.setpoint_reader.store(full_state_readers.back().handle());
    } else {
      velocity_readers.emplace_back(
          r.subscriber, velocity_topic,
          dds::TopicQos<sblimp_VelocitySetpoint>(dds::RunMode::kRealtime), 4,
          [route, notify](const sblimp_VelocitySetpoint& s, const dds_sample_info_t& info) {
            if (s.vehicle_id != route->spec.id) return;
            if (!route->FromAgent(info)) return;
            {
              std::lock_guard<std::mutex> lock(route->mutex);
              route->box.velocity = s;
              route->box.setpoint_arrival_ns = SteadyNs();
            }
            notify();
          });
      r.setpoint_reader.store(velocity_readers.back().handle());
    }
    mocap_readers.emplace_back(
        r.subscriber, mocap_topic, dds::TopicQos<sblimp_MocapPose>(dds::RunMode::kRealtime), 8,
        [route, notify](const sblimp_MocapPose& s, const dds_sample_info_t&) {
          if (s.vehicle_id != route->spec.id) return;
          {
            std::lock_guard<std::mutex> lock(route->mutex);
            if (route->box.pose) ++route->box.poses_superseded;
            route->box.pose = s;
            route->box.clock.Observe(s.header.stamp_ns, RealtimeNs());
          }
          notify();
        });
    status_readers.emplace_back(
        r.subscriber, status_topic, dds::TopicQos<sblimp_VehicleStatus>(dds::RunMode::kRealtime),
        4, [route, notify](const sblimp_VehicleStatus& s, const dds_sample_info_t& info) {
          if (s.vehicle_id != route->spec.id) return;
          if (!route->agent.Claim(route->status_reader.load(), info.publication_handle)) {
            route->foreign_inputs.fetch_add(1);  // another participant speaking for it
            return;
          }
          std::int32_t bits = 0;  // read as bits (UBSan: never load a garbage enum)
          static_assert(sizeof bits == sizeof s.state, "SupervisorState is 32-bit");
          std::memcpy(&bits, &s.state, sizeof bits);
          {
            std::lock_guard<std::mutex> lock(route->mutex);
            route->box.intent = IntentOf(bits);
          }
          notify();
        });
    r.status_reader.store(status_readers.back().handle());
    // Telemetry from the firmware, written from the link thread.
    r.conn->set_imu_callback([route](const connection::ImuSample& s) {
      sblimp_Imu out{};
      ToImu(route->spec.id, route->clock.ToSwarm(RealtimeNs()), s, &out);
      std::copy(s.gyro_dps.begin(), s.gyro_dps.end(), route->last_gyro_dps);
      route->imu.write(out);
      ++route->summary.imu;
    });
    r.conn->set_estimate_callback([route](const connection::EstimateSample& s) {
      sblimp_OnboardEstimate out{};
      ToOnboardEstimate(route->spec.id, route->clock.ToSwarm(RealtimeNs()), s,
                        route->last_gyro_dps, &out);
      route->estimate.write(out);
      ++route->summary.estimates;
    });
    r.conn->set_state_callback([route](connection::State state, const std::string& reason) {
      // Each change once: a missing dongle retried every few seconds says so once.
      if (state == route->last_state && reason == route->last_reason) return;
      route->last_state = state;
      route->last_reason = reason;
      if (state == connection::State::kLost)
        spdlog::warn("vehicle {} ({}): link lost: {}", route->spec.id, route->summary.uri, reason);
      else
        spdlog::info("vehicle {} ({}): {}{}{}", route->spec.id, route->summary.uri,
                     connection::ToString(state), reason.empty() ? "" : ": ", reason);
    });
    r.conn->set_battery_callback([route](const connection::BatterySample& s) {
      sblimp_Battery out{};
      ToBattery(route->spec.id, route->clock.ToSwarm(RealtimeNs()), s, &out);
      route->battery.write(out);
      ++route->summary.batteries;
    });
  }

  // One pass over a vehicle: drive its connection, then forward what DDS
  // brought.
  void Serve(std::size_t index, std::int64_t now_ns) {
    VehicleRoute& r = *vehicles[index];
    Mailbox box;
    {
      std::lock_guard<std::mutex> lock(r.mutex);
      box.velocity = std::exchange(r.box.velocity, std::nullopt);
      box.full_state = std::exchange(r.box.full_state, std::nullopt);
      box.setpoint_arrival_ns = r.box.setpoint_arrival_ns;
      box.pose = std::exchange(r.box.pose, std::nullopt);
      if (r.box.intent) r.intent = r.box.intent;
      r.clock = r.box.clock;
    }
    const bool connected = r.conn->state() == connection::State::kConnected;
    const bool estop = swarm_estop.load() || r.intent == AgentIntent::kEmergencyStop;
    if (estop) {
      if (connected && (!r.estopped || now_ns - r.last_estop_ns >= kEstopResend_ns)) {
        if (r.conn->SendEmergencyStop()) {
          ++r.summary.emergency_stops;
          r.estopped = true;
          r.last_estop_ns = now_ns;
        }
      }
    } else {
      r.estopped = false;
      const bool new_setpoint = box.velocity || box.full_state;
      if (new_setpoint && connected) ForwardSetpoint(r, box, now_ns);
    }
    // The agent gone (no setpoint for setpoint_valid_ms), or a link regained
    // while it is: motors off now, once, not at the firmware's watchdog.
    if (connected && !r.was_connected) r.silence_stopped = false;
    r.was_connected = connected;
    const std::int64_t valid_ns = static_cast<std::int64_t>(options.setpoint_valid_ms) * 1'000'000;
    if (connected && !estop && !r.silence_stopped &&
        (r.last_agent_ns == 0 || now_ns - r.last_agent_ns >= valid_ns)) {
      // Re-sent while valid (every setpoint_resend_ms), so a lost UDP datagram is not the end of it.
      if (r.conn->SendSetpoint(crtp::Message{crtp::Stop{}}, now_ns, valid_ns)) ++r.summary.silence_stops;
      r.silence_stopped = true;
    }
    if (connected && !estop && r.last_setpoint_ns == 0) r.last_setpoint_ns = now_ns;
    if (connected && !estop &&
        now_ns - r.last_setpoint_ns >= static_cast<std::int64_t>(options.idle_stop_every_ms) * 1'000'000) {
      if (r.conn->SendSetpoint(crtp::Message{crtp::Stop{}}, now_ns, 0)) ++r.summary.idle_stops;
      r.last_setpoint_ns = now_ns;
    }
    if (box.pose && r.broadcast_poses) {
      // The seam's checks (tracked, finite, fits int16 mm); its one item joins the broadcast.
      const std::optional<crtp::Message> item = ToPackedPose(*box.pose, PackedItemId(r.spec));
      if (item) r.group->pending_poses.emplace_back(index, std::get<crtp::PackedExtPose>(*item).items[0]);
      else ++r.summary.poses_untracked;
    } else if (box.pose && connected) {
      const bool packed = r.spec.hardware.mocap == config::HardwareLink::MocapRoute::kPacked;
      const std::optional<crtp::Message> m =
          packed ? ToPackedPose(*box.pose, PackedItemId(r.spec)) : ToExtPose(*box.pose);
      if (!m) ++r.summary.poses_untracked;
      else if (r.conn->SendNow(*m)) ++r.summary.poses_forwarded;
    }
    // The link's own work after the forwarding, so a new setpoint never
    // waits behind a downlink drain.
    r.conn->Poll(now_ns);
    if (now_ns >= r.next_status_ns) {
      r.next_status_ns = now_ns + static_cast<std::int64_t>(options.status_period_ms) * 1'000'000;
      connection::Status s = r.conn->status();
      sblimp_LinkStatus out{};
      ToLinkStatus(r.spec.id, r.clock.ToSwarm(RealtimeNs()), s, &out);
      r.link_status.write(out);
      if (r.group->radio) CheckHealth(r, s, now_ns);
      std::lock_guard<std::mutex> lock(r.status_mutex);
      r.status = std::move(s);
    }
  }

  // Once a second: ack rate and latency of a radio link against the limits.
  void CheckHealth(VehicleRoute& r, const connection::Status& s, std::int64_t now_ns) {
    if (s.state != connection::State::kConnected) {
      r.health_window_ns = 0;
      return;
    }
    if (r.health_window_ns == 0) {
      r.health_window_ns = now_ns;
      r.health_before = s.link.counters;
      return;
    }
    if (now_ns - r.health_window_ns < 1'000'000'000) return;
    const auto warnings = link::CheckLinkHealth(r.summary.uri, r.health_before, s.link.counters,
                                                s.link.rtt_s < 0 ? 0.0 : s.link.rtt_s);
    r.health_window_ns = now_ns;
    r.health_before = s.link.counters;
    if (warnings.empty()) return;
    if (r.summary.health_warnings++ % 10 == 0)  // one line per 10 s of trouble
      for (const std::string& w : warnings) spdlog::warn("vehicle {}: {}", r.spec.id, w);
    r.summary.last_health_warning = warnings.front();
  }

  // A dongle's packed poses of this pass, two per unacked broadcast.
  void BroadcastPoses(LinkGroup& g) {
    if (g.pending_poses.empty()) return;
    if (!g.broadcaster) {
      link::SharedRadio shared = link::SharedCrazyradio(g.dongle);
      if (!shared.radio) {
        g.broadcast_failures += g.pending_poses.size();
        g.pending_poses.clear();
        return;
      }
      g.broadcaster = std::move(shared.radio);
    }
    const auto& first = std::get<link::RadioUri>(vehicles[g.pending_poses.front().first]->spec.uri);
    const link::RadioTarget target = link::TargetOf(first);
    for (std::size_t i = 0; i < g.pending_poses.size(); i += crtp::PackedExtPose::kMaxItems) {
      crtp::PackedExtPose m;
      for (std::size_t j = i; j < std::min(g.pending_poses.size(), i + crtp::PackedExtPose::kMaxItems); ++j)
        m.items.push_back(g.pending_poses[j].second);
      const auto packet = crtp::Encode(crtp::Message{m});
      std::uint8_t bytes[1 + crtp::kMaxPayload];
      const std::size_t n = packet ? packet.value().ToBytes(bytes, sizeof bytes) : 0;
      const bool sent = n > 0 && g.broadcaster->SendBroadcast(target, bytes, n);
      if (sent) ++g.broadcasts;
      else ++g.broadcast_failures;
      for (std::size_t j = i; j < std::min(g.pending_poses.size(), i + crtp::PackedExtPose::kMaxItems); ++j)
        if (sent) ++vehicles[g.pending_poses[j].first]->summary.poses_forwarded;
    }
    g.pending_poses.clear();
  }

  void ForwardSetpoint(VehicleRoute& r, const Mailbox& box, std::int64_t now_ns) {
    const std::int64_t valid_ns = static_cast<std::int64_t>(options.setpoint_valid_ms) * 1'000'000;
    // The agent is alive (it wrote a setpoint); what it wants depends on
    // its supervisor: motors off unless it flies.
    r.last_setpoint_ns = now_ns;
    r.last_agent_ns = now_ns;
    r.silence_stopped = false;
    if (r.intent && *r.intent != AgentIntent::kFly) {
      if (r.conn->SendSetpoint(crtp::Message{crtp::Stop{}}, now_ns, valid_ns)) ++r.summary.stops;
      return;
    }
    const std::optional<crtp::Message> m =
        box.full_state ? ToFullState(*box.full_state) : ToVelocityWorld(*box.velocity);
    if (!m || !r.conn->SendSetpoint(*m, now_ns, valid_ns)) {
      ++r.summary.setpoints_rejected;
      return;
    }
    ++r.summary.setpoints_forwarded;
    const std::int64_t latency = SteadyNs() - box.setpoint_arrival_ns;
    if (r.latency_ns.size() < options.latency_samples) {
      r.latency_ns.push_back(latency);
    } else {
      r.latency_ns[r.latency_next] = latency;
      r.latency_next = (r.latency_next + 1) % r.latency_ns.size();
    }
  }

  void LinkThread(LinkGroup& g) {
    while (!stop_threads.load()) {
      for (const std::size_t i : g.vehicles) Serve(i, SteadyNs());
      if (g.radio) BroadcastPoses(g);
      std::unique_lock<std::mutex> lock(g.mutex);
      // Woken at once by new DDS samples; otherwise every 1 ms, the
      // Connection's own cadence (keepalives, re-sends, downlink polling).
      g.wake.wait_for(lock, std::chrono::milliseconds(1), [&] { return g.dirty || stop_threads.load(); });
      g.dirty = false;
    }
    // Letting go: motors off first, as cflib's close_link does.
    bool unacked = false;  // a link that cannot tell whether its stop arrived
    for (const std::size_t i : g.vehicles) {
      VehicleRoute& r = *vehicles[i];
      if (r.conn->state() == connection::State::kConnected && r.conn->StopMotors()) {
        ++r.summary.exit_stops;
        unacked |= !r.conn->status().link.counters.has_acks;
      } else {
        r.conn->ClearSetpoint();
      }
    }
    // A radio retries its stop until acked; a UDP datagram may be lost (a
    // SITL firmware drops packets when its 5-deep receive queue is full), so
    // there the stop is repeated every kExitStopRepeat for kExitStopLinger.
    for (auto t = Steady::now() + kExitStopLinger; unacked && Steady::now() < t;) {
      std::this_thread::sleep_for(kExitStopRepeat);
      for (const std::size_t i : g.vehicles) {
        VehicleRoute& r = *vehicles[i];
        if (r.conn->state() == connection::State::kConnected &&
            !r.conn->status().link.counters.has_acks)
          r.conn->StopMotors();
      }
    }
  }

  BridgeOptions options;
  dds::Topic<sblimp_Imu> imu_topic;
  dds::Topic<sblimp_OnboardEstimate> estimate_topic;
  dds::Topic<sblimp_Battery> battery_topic;
  dds::Topic<sblimp_LinkStatus> link_topic;
  dds::Topic<sblimp_VelocitySetpoint> velocity_topic;
  dds::Topic<sblimp_FullStateSetpoint> full_state_topic;
  dds::Topic<sblimp_MocapPose> mocap_topic;
  dds::Topic<sblimp_VehicleStatus> status_topic;
  dds::Topic<sblimp_EmergencyStop> estop_topic;
  dds::Subscriber swarm;
  std::vector<std::unique_ptr<VehicleRoute>> vehicles;
  std::vector<std::unique_ptr<LinkGroup>> groups;
  std::atomic<bool> swarm_estop{false};
  std::atomic<bool> stop_threads{false};
  // Readers last: they are deleted first, so no callback outlives a route.
  std::vector<dds::ListenerReader<sblimp_VelocitySetpoint>> velocity_readers;
  std::vector<dds::ListenerReader<sblimp_FullStateSetpoint>> full_state_readers;
  std::vector<dds::ListenerReader<sblimp_MocapPose>> mocap_readers;
  std::vector<dds::ListenerReader<sblimp_VehicleStatus>> status_readers;
  std::optional<dds::ListenerReader<sblimp_EmergencyStop>> estop_reader;
};

BridgeNode::BridgeNode(const dds::Participant& participant, const BridgeOptions& options)
    : impl_(std::make_unique<Impl>(participant, options)) {}

BridgeNode::~BridgeNode() {
  impl_->stop_threads.store(true);
  for (auto& g : impl_->groups) {
    g->Notify();
    if (g->thread.joinable()) g->thread.join();
  }
}

connection::Status BridgeNode::VehicleStatus(std::size_t i) const {
  const VehicleRoute& r = *impl_->vehicles.at(i);
  std::lock_guard<std::mutex> lock(r.status_mutex);
  return r.status;
}

BridgeRunSummary BridgeNode::Run(const std::atomic<bool>& stop, double duration_s) {
  Impl& m = *impl_;
  const auto start = Steady::now();
  m.stop_threads.store(false);
  for (auto& g : m.groups) {
    LinkGroup* group = g.get();
    group->thread = std::thread([&m, group] { m.LinkThread(*group); });
  }
  while (!stop.load() &&
         (duration_s < 0 || std::chrono::duration<double>(Steady::now() - start).count() < duration_s))
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  m.stop_threads.store(true);
  for (auto& g : m.groups) {
    g->Notify();
    if (g->thread.joinable()) g->thread.join();
  }

  BridgeRunSummary r;
  r.wall_time_s = std::chrono::duration<double>(Steady::now() - start).count();
  r.interrupted = stop.load();
  std::vector<std::int64_t> latency;
  for (auto& route : m.vehicles) {
    const connection::Status s = route->conn->status();
    BridgeVehicleSummary v = route->summary;
    v.state = connection::ToString(s.state);
    v.reason = s.reason;
    {
      std::lock_guard<std::mutex> lock(route->mutex);
      v.poses_superseded = route->box.poses_superseded;
      v.foreign_inputs = route->foreign_inputs.load();
    }
    v.protocol_version = s.protocol_version;
    v.connects = s.counters.connects;
    v.reconnects = s.counters.reconnects;
    v.log_stalls = s.counters.log_stalls;
    v.decode_errors = s.counters.decode_errors;
    if (route->group->radio && route->group->broadcast_failures > 0)
      v.warnings.push_back(std::to_string(route->group->broadcast_failures) +
                           " packed-pose broadcasts failed on this dongle");
    v.ack_rate = s.link.ack_rate;
    v.rtt_s = s.link.rtt_s;
    v.warnings = s.warnings;
    r.vehicles.push_back(std::move(v));
    latency.insert(latency.end(), route->latency_ns.begin(), route->latency_ns.end());
  }
  r.latency_count = latency.size();
  if (!latency.empty()) {
    auto quantile = [&](double q) {
      const auto k = static_cast<std::size_t>(q * static_cast<double>(latency.size() - 1));
      std::nth_element(latency.begin(), latency.begin() + static_cast<std::ptrdiff_t>(k),
                       latency.end());
      return static_cast<double>(latency[k]) * 1e-3;
    };
    r.setpoint_latency_p50_us = quantile(0.50);
    r.setpoint_latency_p99_us = quantile(0.99);
  }
  return r;
}

std::string BridgeRunSummary::Text() const {
  std::ostringstream o;
  o << "sblimp-bridge: " << vehicles.size() << " vehicles, " << wall_time_s << " s"
    << (interrupted ? " (interrupted)" : "") << "\n";
  o << "  setpoint latency (DDS in -> packet out): p50 " << setpoint_latency_p50_us << " us, p99 "
    << setpoint_latency_p99_us << " us over " << latency_count << "\n";
  o << "  vehicle  state       proto  connects  setpoints  stops  estops  poses   imu    "
       "estimates  battery  decode_err  ack_rate  uri\n";
  for (const BridgeVehicleSummary& v : vehicles) {
    char line[512];
    std::snprintf(line, sizeof line,
                  "  %7u  %-10s  %5d  %8llu  %9llu  %5llu  %6llu  %6llu  %5llu  %9llu  %7llu  "
                  "%10llu  %8.3f  %s\n",
                  v.id, v.state.c_str(), v.protocol_version,
                  static_cast<unsigned long long>(v.connects),
                  static_cast<unsigned long long>(v.setpoints_forwarded),
                  static_cast<unsigned long long>(v.stops),
                  static_cast<unsigned long long>(v.emergency_stops),
                  static_cast<unsigned long long>(v.poses_forwarded),
                  static_cast<unsigned long long>(v.imu),
                  static_cast<unsigned long long>(v.estimates),
                  static_cast<unsigned long long>(v.batteries),
                  static_cast<unsigned long long>(v.decode_errors), v.ack_rate, v.uri.c_str());
    o << line;
    if (v.state != "connected" && !v.reason.empty()) o << "           " << v.reason << "\n";
    for (const std::string& w : v.warnings) o << "           warning: " << w << "\n";
  }
  return o.str();
}

std::string BridgeRunSummary::Json() const {
  std::ostringstream o;
  o << "{\"wall_time_s\": " << wall_time_s << ", \"interrupted\": " << (interrupted ? "true" : "false")
    << ", \"setpoint_latency_p50_us\": " << setpoint_latency_p50_us
    << ", \"setpoint_latency_p99_us\": " << setpoint_latency_p99_us
    << ", \"latency_count\": " << latency_count << ", \"vehicles\": [";
  for (std::size_t i = 0; i < vehicles.size(); ++i) {
    const BridgeVehicleSummary& v = vehicles[i];
    o << (i ? ", " : "") << "{\"id\": " << v.id << ", \"uri\": " << common::JsonQuoted(v.uri)
      << ", \"state\": " << common::JsonQuoted(v.state)
      << ", \"reason\": " << common::JsonQuoted(v.reason)
      << ", \"protocol_version\": " << v.protocol_version
      << ", \"connects\": " << v.connects << ", \"reconnects\": " << v.reconnects
      << ", \"log_stalls\": " << v.log_stalls
      << ", \"setpoints_forwarded\": " << v.setpoints_forwarded
      << ", \"setpoints_rejected\": " << v.setpoints_rejected << ", \"stops\": " << v.stops
      << ", \"emergency_stops\": " << v.emergency_stops << ", \"idle_stops\": " << v.idle_stops
      << ", \"silence_stops\": " << v.silence_stops << ", \"exit_stops\": " << v.exit_stops
      << ", \"poses_forwarded\": " << v.poses_forwarded
      << ", \"poses_untracked\": " << v.poses_untracked
      << ", \"poses_superseded\": " << v.poses_superseded
      << ", \"foreign_inputs\": " << v.foreign_inputs << ", \"imu\": " << v.imu
      << ", \"estimates\": " << v.estimates << ", \"batteries\": " << v.batteries
      << ", \"decode_errors\": " << v.decode_errors
      << ", \"health_warnings\": " << v.health_warnings << ", \"ack_rate\": " << v.ack_rate
      << ", \"rtt_s\": " << v.rtt_s << ", \"warnings\": [";
    for (std::size_t k = 0; k < v.warnings.size(); ++k)
      o << (k ? ", " : "") << common::JsonQuoted(v.warnings[k]);
    o << "]}";
  }
  o << "]}\n";
  return o.str();
}

}  // namespace sblimp::bridge
