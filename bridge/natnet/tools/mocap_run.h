#pragma once
// `sblimp-mocap run`: NatNet (live UDP or a replayed CSV) -> MocapRouter ->
// MocapTopics (DDS), until SIGINT/SIGTERM, --duration or the replay's end,
// then a summary on stdout. Options are validated here (exit 2 on a bad
// one); see sblimp_mocap.cpp for the command line.
#include <atomic>
#include <cstdint>
#include <string>

namespace sblimp::mocap {

struct RunOptions {
  std::string swarm_path;      ///< required: vehicles with hardware.uri (not virtual) are real
  std::string natnet_version;  ///< live: the server's (required without --server)
  std::string multicast_group = "239.255.42.99";  ///< live; ignored with unicast
  bool unicast = false;                           ///< live: bind local_ip, join no group
  int data_port = 1511;                           ///< [1, 65535]
  std::string local_ip = "0.0.0.0";
  std::string server_ip;          ///< live: Motive host; NAT_CONNECT for SERVERINFO
  int command_port = 1510;        ///< [1, 65535]
  std::string replay_path;        ///< CSV (replay.h) instead of the network
  double rate_hz = 0;             ///< replay: 0 plays at recorded timing, else (0, 1000]
  std::string up_axis = "y";      ///< Motive's streaming Up Axis (y or z)
  double latency_ms = 10;         ///< assumed latency when none is measured, [0, 1000]
  std::string clock_hz;           ///< live: the server clock [ticks/s] when no SERVERINFO
  int domain = 0;                 ///< DDS domain id, [0, 232]
  double duration_s = 0;          ///< stop after this [s]; 0: never, else (0, 1e6]
  double wait_readers_s = 0;      ///< before the first frame, wait for readers [s], [0, 60]
  std::string mode = "realtime";  ///< the agents' --mode: realtime or lockstep
  bool reliable = false;          ///< lockstep (reliable) sensor QoS instead of real time
};

/// Exit codes: 0 stopped normally, 1 runtime failure (socket, DDS), 2 bad
/// arguments or swarm file.
int Run(const RunOptions& options, const std::atomic<bool>& stop);

}  // namespace sblimp::mocap
