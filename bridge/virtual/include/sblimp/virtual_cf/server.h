#pragma once
/// @file
/// VirtualCrazyflieServer: one VirtualCrazyflie on a UDP socket, the way
/// CrazySim carries the real firmware: one datagram is one raw CRTP packet,
/// header byte first (at most 31 bytes); answers go to the address the last
/// datagram came from. cflib's udp driver and link::UdpTransport talk to
/// it unchanged (udp://HOST:PORT).
///
/// Contract
/// - The constructor binds udp://HOST:PORT (link::UdpUri; HOST a numeric
///   IPv4 address or a name, PORT 0 picks a free port: port() says which)
///   and starts a receive thread. A bind failure leaves ok() false and
///   error() saying why (no thread runs then; the world-facing calls still
///   work on the vehicle, with nothing sent).
/// - Receive thread: each datagram -> VirtualCrazyflie::HandlePacket, and
///   its answers are sent at once to the datagram's source. A datagram that
///   is no CRTP packet (empty, longer than 31 bytes) is counted
///   (bad_datagrams) and dropped. With answer_null_packets, a null packet
///   that gets no other answer is answered with the empty ack `F3` a radio
///   Crazyflie sends (cflib's udp scan probes with `FF` and waits for any
///   packet); off by default, since a CrtpLink client never expects nulls.
/// - World-facing calls, from the simulator's thread every control tick:
///   OnImu(gyro_B_radps, accel_B_mps2, t_ns) and Step(now_ns), which runs one
///   firmware step and sends the log data due at now_ns. Everything shares
///   one mutex with the receive thread.
/// - One clock: packets are handled at the now_ns of the latest Step or
///   OnImu call (the simulator's time, 0 before the first), so the
///   commander watchdog and the pose stamps run on sim time whatever the
///   wall-clock rate. Packets that arrive before the first Step or OnImu
///   are stamped 0: start ticking before clients send setpoints, or a
///   simulator clock far from 0 makes them look ancient (the watchdog then
///   locks at the first Step).
/// - The destructor stops and joins the thread and closes the socket.
///   Not copyable, not movable.
///
/// Use from a simulator (one server per vehicle, ports 19850 + i as
/// CrazySim numbers them; the bridge opens udp://127.0.0.1:19850+i):
///   VirtualCrazyflieServer cf({"127.0.0.1", 19850}, params);
///   if (!cf.ok()) throw std::runtime_error(cf.error());
///   every tick at sim time t_ns:
///     cf.OnImu(gyro_B_radps, accel_B_mps2, t_ns);
///     const Actuation a = cf.Step(t_ns);
///     apply a.thrust_N to the vehicle's rotors (zero when !a.armed).

#include <Eigen/Core>
#include <atomic>
#include <cstdint>
#include <functional>
#include <mutex>
#include <string>
#include <thread>

#include "sblimp/link/uri.h"
#include "sblimp/virtual_cf/virtual_crazyflie.h"

namespace sblimp::virtual_cf {

struct ServerCounters {
  std::uint64_t datagrams_received = 0;  ///< CRTP packets handed to the vehicle
  std::uint64_t bad_datagrams = 0;       ///< not CRTP-shaped: dropped
  std::uint64_t datagrams_sent = 0;      ///< answers and log data sent
  std::uint64_t send_failures = 0;       ///< sendto failed (or no peer yet for log data)
};

class VirtualCrazyflieServer {
 public:
  /// Throws std::invalid_argument for invalid params (as VirtualCrazyflie).
  VirtualCrazyflieServer(const link::UdpUri& bind, const VirtualCrazyflieParams& params = {},
                         bool answer_null_packets = false);
  ~VirtualCrazyflieServer();
  VirtualCrazyflieServer(const VirtualCrazyflieServer&) = delete;
  VirtualCrazyflieServer& operator=(const VirtualCrazyflieServer&) = delete;

  bool ok() const { return fd_ >= 0; }
  const std::string& error() const { return error_; }
  /// The bound port (the chosen one when bound to port 0); 0 when !ok().
  std::uint16_t port() const { return port_; }
  /// "udp://HOST:PORT" with the bound port, for a client to open.
  std::string uri() const;

  void OnImu(const Eigen::Vector3d& gyro_B_radps, const Eigen::Vector3d& accel_B_mps2,
             std::int64_t t_ns);
  /// One firmware step at now_ns, then the due log data goes out.
  Actuation Step(std::int64_t now_ns);

  /// Power-cycles the vehicle: a new VirtualCrazyflie with the same params
  /// (leaves kLocked / kEmergencyStop; blocks, params, estimate and counters
  /// start over). The socket and the peer stay.
  void Reboot();

  VirtualCrazyflieCounters counters() const;
  ServerCounters server_counters() const;
  /// Runs fn on the vehicle under the mutex (status, tests); fn must not
  /// call back into the server.
  void With(const std::function<void(const VirtualCrazyflie&)>& fn) const;

 private:
  void ReceiveLoop();
  void SendAll(const Replies& replies);  // under mu_

  mutable std::mutex mu_;
  VirtualCrazyflieParams params_;
  VirtualCrazyflie vehicle_;
  std::int64_t now_ns_ = 0;  // latest sim time seen
  bool answer_null_packets_ = false;
  ServerCounters counters_;
  bool has_peer_ = false;
  std::uint32_t peer_addr_ = 0;  // network order
  std::uint16_t peer_port_ = 0;  // network order

  int fd_ = -1;
  int wake_[2] = {-1, -1};  // self-pipe: wakes the receive thread to stop
  std::string host_;
  std::uint16_t port_ = 0;
  std::string error_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

}  // namespace sblimp::virtual_cf
