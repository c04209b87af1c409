// sblimp-bridge-bench: the bridge's added latency, from a DDS sample in to
// the UDP datagram out, with the two legs it cannot avoid measured in the
// same run on the same machine:
//   dds      DDS write -> listener callback, same process, loopback config
//   udp      sendto -> recvfrom on loopback
//   bridge   listener callback -> packet handed to the link (BridgeNode's own
//            histogram: what the bridge adds)
//   total    DDS write -> the velocity_world datagram at the Crazyflie
// The Crazyflie is a VirtualCrazyflie behind a UDP socket in this process,
// so the connection (probe, TOCs, log blocks) runs as against firmware.
//
//   sblimp-bridge-bench [--samples N] [--rate-hz R] [--domain D]
#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "sblimp/bridge/bridge_node.h"
#include "sblimp/crtp/codec.h"
#include "sblimp/dds/dds.h"
#include "sblimp/virtual_cf/virtual_crazyflie.h"

namespace {

using Clock = std::chrono::steady_clock;
std::int64_t Now() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now().time_since_epoch())
      .count();
}

struct Percentiles {
  double p50_us = 0, p99_us = 0;
  std::size_t n = 0;
};
Percentiles Of(std::vector<std::int64_t> v) {
  Percentiles p;
  p.n = v.size();
  if (v.empty()) return p;
  std::sort(v.begin(), v.end());
  p.p50_us = static_cast<double>(v[v.size() / 2]) * 1e-3;
  p.p99_us = static_cast<double>(v[std::min(v.size() - 1, v.size() * 99 / 100)]) * 1e-3;
  return p;
}

int BoundSocket(std::uint16_t* port) {
  const int fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = 0;
  if (fd < 0 || ::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) return -1;
  socklen_t len = sizeof a;
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len);
  *port = ntohs(a.sin_port);
  return fd;
}

// Loopback UDP one way: sendto -> recvfrom, n times.
std::vector<std::int64_t> UdpOneWay(int n) {
  std::uint16_t pa = 0, pb = 0;
  const int a = BoundSocket(&pa), b = BoundSocket(&pb);
  sockaddr_in to{};
  to.sin_family = AF_INET;
  to.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  to.sin_port = htons(pb);
  std::vector<std::int64_t> out;
  std::uint8_t buf[32] = {0x7C, 8};
  for (int i = 0; i < n; ++i) {
    const std::int64_t t0 = Now();
    ::sendto(a, buf, 18, 0, reinterpret_cast<sockaddr*>(&to), sizeof to);
    pollfd p{b, POLLIN, 0};
    if (::poll(&p, 1, 100) == 1 && ::recv(b, buf, sizeof buf, 0) > 0) out.push_back(Now() - t0);
    std::this_thread::sleep_for(std::chrono::microseconds(500));
  }
  ::close(a);
  ::close(b);
  return out;
}

// DDS write -> listener, one process.
std::vector<std::int64_t> DdsOneWay(const sblimp::dds::Participant& p, int n) {
  using namespace sblimp;
  dds::Topic<sblimp_VelocitySetpoint> topic(p);
  dds::Publisher pub(p, dds::VehiclePartition(9));
  dds::Subscriber sub(p, dds::VehiclePartition(9));
  dds::Writer<sblimp_VelocitySetpoint> w(pub, topic,
                                         dds::TopicQos<sblimp_VelocitySetpoint>(dds::RunMode::kRealtime));
  std::mutex m;
  std::condition_variable cv;
  std::int64_t got_at = 0;
  std::uint64_t got_seq = 0;
  dds::ListenerReader<sblimp_VelocitySetpoint> r(
      sub, topic, dds::TopicQos<sblimp_VelocitySetpoint>(dds::RunMode::kRealtime), 4,
      [&](const sblimp_VelocitySetpoint& s, const dds_sample_info_t&) {
        std::lock_guard<std::mutex> lock(m);
        got_at = Now();
        got_seq = s.header.seq;
        cv.notify_one();
      });
  for (int i = 0; i < 200 && r.matched_writers() == 0; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  std::vector<std::int64_t> out;
  for (int i = 0; i < n; ++i) {
    sblimp_VelocitySetpoint s{};
    s.vehicle_id = 9;
    const std::int64_t t0 = Now();
    w.write(s);
    std::unique_lock<std::mutex> lock(m);
    if (cv.wait_for(lock, std::chrono::milliseconds(100), [&] { return got_seq == s.header.seq; }))
      out.push_back(got_at - t0);
    lock.unlock();
    std::this_thread::sleep_for(std::chrono::microseconds(500));
  }
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace sblimp;
  int samples = 2000;
  double rate_hz = 200;
  int domain = 212;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string k = argv[i];
    if (k == "--samples") samples = std::atoi(argv[i + 1]);
    else if (k == "--rate-hz") rate_hz = std::atof(argv[i + 1]);
    else if (k == "--domain") domain = std::atoi(argv[i + 1]);
  }
  if (std::getenv("CYCLONEDDS_URI") == nullptr)
    setenv("CYCLONEDDS_URI", "file://" SBLIMP_LOOPBACK_XML, 1);

  // The Crazyflie: a VirtualCrazyflie answering on a loopback socket; the
  // arrival time of each velocity_world datagram is taken on receipt.
  std::uint16_t cf_port = 0;
  const int cf = BoundSocket(&cf_port);
  if (cf < 0) {
    std::fprintf(stderr, "sblimp-bridge-bench: cannot bind a loopback UDP socket\n");
    return 1;
  }
  std::atomic<bool> stop{false};
  std::mutex arrivals_mutex;
  std::map<int, std::int64_t> arrivals;  // setpoint index (vx in 1e-4 m/s) -> receipt ns
  std::thread firmware([&] {
    virtual_cf::VirtualCrazyflie vehicle;
    virtual_cf::Replies replies;
    sockaddr_in peer{};
    socklen_t peer_len = sizeof peer;
    bool has_peer = false;
    const std::int64_t start = Now();
    auto send = [&](const virtual_cf::Replies& rs) {
      for (const crtp::Packet& p : rs) {
        std::uint8_t b[32];
        const std::size_t n = p.ToBytes(b, sizeof b);
        ::sendto(cf, b, n, 0, reinterpret_cast<sockaddr*>(&peer), peer_len);
      }
    };
    while (!stop.load()) {
      pollfd p{cf, POLLIN, 0};
      if (::poll(&p, 1, 1) == 1) {
        std::uint8_t b[64];
        peer_len = sizeof peer;
        const ssize_t n = ::recvfrom(cf, b, sizeof b, 0, reinterpret_cast<sockaddr*>(&peer), &peer_len);
        const std::int64_t at = Now();
        if (n <= 0) continue;
        has_peer = true;
        const auto packet = crtp::Packet::FromBytes(b, static_cast<std::size_t>(n));
        if (!packet) continue;
        const auto m = crtp::Decode(packet.value(), crtp::Direction::kToCrazyflie);
        if (m) {
          if (const auto* v = std::get_if<crtp::VelocityWorld>(&m.value())) {
            const int index = static_cast<int>(std::lround(v->vx_m_s * 1e4));
            std::lock_guard<std::mutex> lock(arrivals_mutex);
            arrivals.emplace(index, at);  // the first copy: re-sends come later
          }
        }
        replies.clear();
        vehicle.HandlePacket(packet.value(), at - start, &replies);
        send(replies);
      }
      if (has_peer) {
        replies.clear();
        vehicle.CollectDue(Now() - start, &replies);
        send(replies);
      }
    }
  });

  dds::Participant participant(static_cast<dds_domainid_t>(domain));
  const Percentiles dds_leg = Of(DdsOneWay(participant, 1000));
  const Percentiles udp_leg = Of(UdpOneWay(1000));

  bridge::BridgeOptions options;
  bridge::BridgeVehicle v;
  v.id = 1;
  v.uri = link::UdpUri{"127.0.0.1", cf_port};
  options.vehicles = {v};
  options.connection.toc_cache = false;
  std::vector<std::int64_t> written(static_cast<std::size_t>(samples) + 1, 0);
  bridge::BridgeRunSummary summary;
  {
    bridge::BridgeNode node(participant, options);
    std::atomic<bool> node_stop{false};
    std::thread runner([&] { summary = node.Run(node_stop); });
    // Wait for the link to come up.
    for (int i = 0; i < 500 && node.VehicleStatus(0).state != connection::State::kConnected; ++i)
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    dds::Topic<sblimp_VelocitySetpoint> topic(participant);
    dds::Publisher pub(participant, dds::VehiclePartition(1));
    dds::Writer<sblimp_VelocitySetpoint> w(
        pub, topic, dds::TopicQos<sblimp_VelocitySetpoint>(dds::RunMode::kRealtime));
    // The bridge takes a vehicle's setpoints only from its agent, the
    // participant of its first VehicleStatus: this benchmark speaks as the
    // agent (without it none arrived, and the figure was "0 of 2000").
    dds::Topic<sblimp_VehicleStatus> status_topic(participant);
    dds::Writer<sblimp_VehicleStatus> status(
        pub, status_topic, dds::TopicQos<sblimp_VehicleStatus>(dds::RunMode::kRealtime));
    std::this_thread::sleep_for(std::chrono::milliseconds(300));  // discovery
    sblimp_VehicleStatus flying{};
    flying.vehicle_id = 1;
    flying.state = sblimp_SUPERVISOR_STATE_FLYING;
    status.write(flying);
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    const auto period = std::chrono::nanoseconds(static_cast<std::int64_t>(1e9 / rate_hz));
    auto next = Clock::now();
    for (int i = 1; i <= samples; ++i) {
      sblimp_VelocitySetpoint s{};
      s.vehicle_id = 1;
      s.v_WB_W.x = i * 1e-4;
      written[static_cast<std::size_t>(i)] = Now();
      w.write(s);
      next += period;
      std::this_thread::sleep_until(next);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    node_stop.store(true);
    runner.join();
  }
  stop.store(true);
  firmware.join();
  ::close(cf);

  std::vector<std::int64_t> total;
  {
    std::lock_guard<std::mutex> lock(arrivals_mutex);
    for (int i = 1; i <= samples; ++i) {
      const auto it = arrivals.find(i);
      if (it != arrivals.end()) total.push_back(it->second - written[static_cast<std::size_t>(i)]);
    }
  }
  const Percentiles t = Of(total);
  std::printf("sblimp-bridge-bench: %d velocity setpoints at %.0f Hz, one UDP Crazyflie\n", samples,
              rate_hz);
  std::printf("  %-44s p50 %8.1f us   p99 %8.1f us   (%zu)\n", "dds: write -> listener",
              dds_leg.p50_us, dds_leg.p99_us, dds_leg.n);
  std::printf("  %-44s p50 %8.1f us   p99 %8.1f us   (%zu)\n", "udp: sendto -> recvfrom",
              udp_leg.p50_us, udp_leg.p99_us, udp_leg.n);
  std::printf("  %-44s p50 %8.1f us   p99 %8.1f us   (%llu)\n",
              "bridge: listener -> packet out (added)", summary.setpoint_latency_p50_us,
              summary.setpoint_latency_p99_us,
              static_cast<unsigned long long>(summary.latency_count));
  std::printf("  %-44s p50 %8.1f us   p99 %8.1f us   (%zu of %d arrived)\n",
              "total: DDS write -> datagram at the Crazyflie", t.p50_us, t.p99_us, t.n, samples);
  return t.n > 0 ? 0 : 1;
}
