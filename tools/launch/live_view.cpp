#include "live_view.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "sblimp/dds/vectors.h"

namespace sblimp::launch {
namespace {

const char* StateName(sblimp_SupervisorState s) {
  switch (s) {
    case sblimp_SUPERVISOR_STATE_IDLE: return "idle";
    case sblimp_SUPERVISOR_STATE_ARMED: return "armed";
    case sblimp_SUPERVISOR_STATE_FLYING: return "flying";
    case sblimp_SUPERVISOR_STATE_HOLD: return "hold";
    case sblimp_SUPERVISOR_STATE_MOTORS_OFF_LATCHED: return "motors-off";
    case sblimp_SUPERVISOR_STATE_EMERGENCY_STOP: return "ESTOP";
  }
  return "?";
}

constexpr int kMapColumns = 60;
constexpr int kMapRows = 20;

}  // namespace

struct LiveView::Impl {
  Impl(const dds::Participant& p, dds::RunMode mode, const Eigen::Vector3d& lo,
       const Eigen::Vector3d& hi)
      : fence_min(lo),
        fence_max(hi),
        sim_topic(p),
        truth_topic(p),
        ref_topic(p),
        status_topic(p),
        all(p, dds::kAllPartitions),
        sim(all, sim_topic, dds::TopicQos<sblimp_SimStatus>(mode)),
        truth(all, truth_topic, dds::TopicQos<sblimp_GroundTruth>(dds::RunMode::kRealtime)),
        ref(all, ref_topic, dds::TopicQos<sblimp_FullStateSetpoint>(mode)),
        status(all, status_topic, dds::TopicQos<sblimp_VehicleStatus>(mode)),
        sim_buffer(4),
        truth_buffer(256),
        ref_buffer(256),
        status_buffer(64) {}

  Eigen::Vector3d fence_min, fence_max;
  dds::Topic<sblimp_SimStatus> sim_topic;
  dds::Topic<sblimp_GroundTruth> truth_topic;
  dds::Topic<sblimp_FullStateSetpoint> ref_topic;
  dds::Topic<sblimp_VehicleStatus> status_topic;
  dds::Subscriber all;
  dds::Reader<sblimp_SimStatus> sim;
  // Best effort: the view wants the newest truth and must never hold up
  // a lockstep world (a reliable reader's acks would).
  dds::Reader<sblimp_GroundTruth> truth;
  dds::Reader<sblimp_FullStateSetpoint> ref;
  dds::Reader<sblimp_VehicleStatus> status;
  dds::SampleBuffer<sblimp_SimStatus> sim_buffer;
  dds::SampleBuffer<sblimp_GroundTruth> truth_buffer;
  dds::SampleBuffer<sblimp_FullStateSetpoint> ref_buffer;
  dds::SampleBuffer<sblimp_VehicleStatus> status_buffer;
  std::map<std::uint16_t, BlimpView> blimps;
  sblimp_SimStatus last_sim{};
  bool has_sim = false;
};

LiveView::LiveView(const dds::Participant& participant, dds::RunMode mode,
                   const Eigen::Vector3d& fence_min_W_m, const Eigen::Vector3d& fence_max_W_m)
    : impl_(std::make_unique<Impl>(participant, mode, fence_min_W_m, fence_max_W_m)) {}

LiveView::~LiveView() = default;

void LiveView::Update() {
  Impl& m = *impl_;
  if (m.sim.take(m.sim_buffer) > 0) {
    m.last_sim = m.sim_buffer[m.sim_buffer.size() - 1];
    m.has_sim = true;
  }
  while (m.truth.take(m.truth_buffer) > 0) {
    for (const sblimp_GroundTruth& g : m.truth_buffer) {
      BlimpView& b = m.blimps[g.vehicle_id];
      b.p_W_m = dds::ToEigen(g.p_WB);
      b.has_truth = true;
    }
    if (m.truth_buffer.size() < m.truth_buffer.capacity()) break;
  }
  while (m.ref.take(m.ref_buffer) > 0) {
    for (const sblimp_FullStateSetpoint& f : m.ref_buffer) {
      BlimpView& b = m.blimps[f.vehicle_id];
      b.ref_W_m = dds::ToEigen(f.p_WB);
      b.has_ref = true;
      if (b.has_truth) {
        b.sum_error_m += (b.p_W_m - b.ref_W_m).norm();
        ++b.error_samples;
      }
    }
    if (m.ref_buffer.size() < m.ref_buffer.capacity()) break;
  }
  if (m.status.take(m.status_buffer) > 0)
    for (const sblimp_VehicleStatus& s : m.status_buffer)
      m.blimps[s.vehicle_id].state = s.ready ? StateName(s.state) : "gone";
}

std::string LiveView::ProgressLine() const {
  const Impl& m = *impl_;
  char line[256];
  double sum = 0;
  std::int64_t n = 0;
  for (const auto& [id, b] : m.blimps) {
    sum += b.sum_error_m;
    n += b.error_samples;
  }
  std::snprintf(line, sizeof line, "t = %7.1f s  %5.1fx real time  %u/%u agents ready  "
                "missed %llu  mean position error %.3f m",
                m.has_sim ? static_cast<double>(m.last_sim.sim_time_ns) * 1e-9 : 0.0,
                m.has_sim ? m.last_sim.real_time_factor : 0.0,
                m.has_sim ? m.last_sim.ready_count : 0u, m.has_sim ? m.last_sim.vehicle_count : 0u,
                static_cast<unsigned long long>(m.has_sim ? m.last_sim.missed_steps : 0),
                n > 0 ? sum / static_cast<double>(n) : 0.0);
  return line;
}

std::string LiveView::Screen() const {
  const Impl& m = *impl_;
  std::string out = "\x1b[H\x1b[2J";  // home, clear
  out += "sblimp-launch  " + ProgressLine() + "\n\n";
  out += " id  state        x       y       z    error  mean err\n";
  char line[160];
  for (const auto& [id, b] : m.blimps) {
    const double error = b.has_truth && b.has_ref ? (b.p_W_m - b.ref_W_m).norm() : NAN;
    std::snprintf(line, sizeof line, "%3u  %-10s %6.2f  %6.2f  %6.2f  %6.3f  %6.3f\n", id,
                  b.state.c_str(), b.p_W_m.x(), b.p_W_m.y(), b.p_W_m.z(), error,
                  b.error_samples > 0 ? b.sum_error_m / static_cast<double>(b.error_samples) : NAN);
    out += line;
  }
  // Top-down map of the geofence box: digits are blimps (id mod 10), '+'
  // their references.
  std::vector<std::string> grid(kMapRows, std::string(kMapColumns, ' '));
  const Eigen::Vector3d span = (m.fence_max - m.fence_min).cwiseMax(1e-6);
  auto plot = [&](const Eigen::Vector3d& p, char c) {
    const int col = static_cast<int>((p.x() - m.fence_min.x()) / span.x() * (kMapColumns - 1) + 0.5);
    const int row = static_cast<int>((m.fence_max.y() - p.y()) / span.y() * (kMapRows - 1) + 0.5);
    if (col >= 0 && col < kMapColumns && row >= 0 && row < kMapRows)
      grid[static_cast<std::size_t>(row)][static_cast<std::size_t>(col)] = c;
  };
  for (const auto& [id, b] : m.blimps)
    if (b.has_ref) plot(b.ref_W_m, '+');
  for (const auto& [id, b] : m.blimps)
    if (b.has_truth) plot(b.p_W_m, static_cast<char>('0' + id % 10));
  out += "\n+" + std::string(kMapColumns, '-') + "+  top-down, the geofence box\n";
  for (const std::string& row : grid) out += "|" + row + "|\n";
  out += "+" + std::string(kMapColumns, '-') + "+\n";
  return out;
}

}  // namespace sblimp::launch
