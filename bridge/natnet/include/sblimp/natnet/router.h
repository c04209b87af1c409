#pragma once
/// @file
/// MocapRouter: decoded mocap frames (decoder.h or replay.h) to per-vehicle
/// poses in sblimp's world frame W, stamped on the host clock. No DDS, no
/// sockets, no clock of its own: the caller passes the receipt time.
///
/// Inputs:
///   - at construction, the swarm file's map NatNet rigid body id -> vehicle
///     id (one entry per real vehicle) and RouterOptions;
///   - per frame, the Frame and its receipt time receipt_ns (CLOCK_REALTIME,
///     ns since the Unix epoch, taken when the datagram arrived);
///   - once known, NAT_SERVERINFO's clock frequency (set_clock_frequency_hz).
/// Outputs (RoutedFrame, one slot per mapped vehicle, in map order):
///   - p_W_m, q_WB (B -> W) via frame_convert.h with the configured up axis;
///   - stamp_ns = receipt_ns, raised to last stamp + 1 ns if the host clock
///     stepped back (agents refuse time going backwards);
///   - capture_ns = stamp_ns - latency, where latency is the frame's
///     measured one when the server reports it (ComputeLatency: the system
///     latency, photons to transmit, when the cameras measure mid-exposure,
///     else Motive's software latency), else default_latency_ns. The network
///     hop to this host is not in any NatNet field and so not included;
///   - period_ns: the frame's timestamp_s minus the previous frame's, or
///     default_period_ns for the first frame and implausible steps;
///   - tracking_valid (params bit 0), frame number, mean marker error [m].
/// Counted, never errors: rigid bodies no vehicle maps to (unknown_bodies),
/// a mapped vehicle absent from a frame (per vehicle `missing`), bodies the
/// decoder marked (non-finite, non-unit quaternion, duplicate id: rejected,
/// per reason and per vehicle; the slot stays empty).
/// State: the counters, the last stamp and timestamp. Route() allocates
/// nothing; its result stays valid until the next call.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "sblimp/natnet/frame.h"
#include "sblimp/natnet/frame_convert.h"

namespace sblimp::natnet {

/// One real vehicle: the Motive rigid body that is it.
struct RouteEntry {
  std::int32_t rigid_body_id = 0;  ///< Motive's streaming id
  std::uint16_t vehicle_id = 0;
};

struct RouterOptions {
  /// Motive's streaming "Up Axis" (default Y in Motive).
  UpAxis up = UpAxis::kY;
  /// NAT_SERVERINFO's host clock [ticks/s]; 0: unknown, latency not measured.
  std::uint64_t clock_frequency_hz = 0;
  /// Latency assumed when none is measured [ns], in [0, max_latency_ns].
  /// 10 ms: Motive's typical system latency at 120 Hz.
  std::int64_t default_latency_ns = 10'000'000;
  /// A measured latency above this is not believed [ns], in (0, 10 s].
  std::int64_t max_latency_ns = 1'000'000'000;
  /// Frame period when the timestamps give none [ns], in (0, 1 s]
  /// (120 Hz, Motive's default camera rate).
  std::int64_t default_period_ns = 8'333'333;

  /// Throws std::invalid_argument naming the field out of range.
  void Validate() const;
};

/// Where a frame's latency came from.
enum class LatencySource : std::uint8_t {
  kSystem,    ///< transmit - camera mid-exposure (Ethernet cameras)
  kSoftware,  ///< transmit - camera data received (Motive's processing only)
  kDefault,   ///< nothing measured, or not believable: default_latency_ns
};
const char* ToString(LatencySource source);

/// One vehicle's pose in one frame.
struct VehicleSlot {
  std::uint16_t vehicle_id = 0;
  std::int32_t rigid_body_id = 0;
  /// False when the body was absent from the frame or rejected: no pose.
  bool present = false;
  Eigen::Vector3d p_W_m = Eigen::Vector3d::Zero();           ///< position of B in W [m]
  Eigen::Quaterniond q_WB = Eigen::Quaterniond::Identity();  ///< rotates B to W
  bool tracking_valid = false;  ///< Motive tracks the body (params bit 0)
  double marker_error_m = 0.0;  ///< mean marker error [m]
};

struct RoutedFrame {
  std::uint64_t index = 0;         ///< 0 for the first routed frame, +1 each
  std::uint32_t frame_number = 0;  ///< NatNet frame number (i32 on the wire)
  std::int64_t stamp_ns = 0;       ///< CLOCK_REALTIME ns, strictly increasing
  std::int64_t capture_ns = 0;     ///< stamp_ns - latency_ns
  std::int64_t latency_ns = 0;
  LatencySource latency_source = LatencySource::kDefault;
  std::int64_t period_ns = 0;      ///< this frame's period [ns], > 0
  std::vector<VehicleSlot> slots;  ///< one per RouteEntry, in map order
};

struct RouterCounters {
  std::uint64_t frames = 0;
  std::uint64_t unknown_bodies = 0;  ///< bodies (per frame) no vehicle maps to
  std::uint64_t rejected_non_finite = 0;
  std::uint64_t rejected_not_unit = 0;
  std::uint64_t rejected_duplicate = 0;
  std::uint64_t latency_system = 0;  ///< frames per LatencySource
  std::uint64_t latency_software = 0;
  std::uint64_t latency_default = 0;
  std::uint64_t latency_implausible = 0;  ///< measured, not believed (defaulted)
  /// receipt_ns <= the last stamp (the host clock stepped back, or datagrams
  /// were read out of arrival order): the stamp was raised to last + 1 ns.
  std::uint64_t clock_steps_back = 0;
  std::uint64_t rejected() const {
    return rejected_non_finite + rejected_not_unit + rejected_duplicate;
  }
};

struct VehicleCounters {
  std::uint16_t vehicle_id = 0;
  std::int32_t rigid_body_id = 0;
  std::uint64_t poses = 0;      ///< slots filled
  std::uint64_t untracked = 0;  ///< of those, tracking_valid false
  std::uint64_t missing = 0;    ///< frames without this body
  std::uint64_t rejected = 0;   ///< frames where its body was rejected
};

class MocapRouter {
 public:
  /// Throws std::invalid_argument on an empty map, a rigid body or vehicle
  /// mapped twice, or options out of range.
  MocapRouter(const std::vector<RouteEntry>& routes, const RouterOptions& options);

  /// NAT_SERVERINFO arrived (0: forget it).
  void set_clock_frequency_hz(std::uint64_t hz) { options_.clock_frequency_hz = hz; }
  const RouterOptions& options() const { return options_; }

  /// Routes one frame received at receipt_ns (CLOCK_REALTIME). The result is
  /// valid until the next call.
  const RoutedFrame& Route(const Frame& frame, std::int64_t receipt_ns);

  const RouterCounters& counters() const { return counters_; }
  /// One per RouteEntry, in map order.
  const std::vector<VehicleCounters>& vehicle_counters() const { return vehicles_; }

 private:
  struct Lookup {
    std::int32_t rigid_body_id;
    std::size_t slot;
  };
  std::int64_t MeasureLatency(const Frame& frame, LatencySource* source);

  RouterOptions options_;
  std::vector<Lookup> lookup_;  ///< sorted by rigid_body_id
  RoutedFrame out_;
  RouterCounters counters_;
  std::vector<VehicleCounters> vehicles_;
  std::vector<bool> seen_;  ///< per slot, this frame: the body was in it
  bool has_previous_ = false;
  double previous_timestamp_s_ = 0.0;
};

/// Latency percentiles over a run: keeps the first kCapacity samples
/// (about 2.4 h at 120 Hz), allocated at construction.
class LatencyStats {
 public:
  static constexpr std::size_t kCapacity = std::size_t{1} << 20;
  LatencyStats() { samples_.reserve(kCapacity); }
  void Add(std::int64_t latency_ns) {
    ++count_;
    if (samples_.size() < kCapacity) samples_.push_back(latency_ns);
  }
  std::uint64_t count() const { return count_; }
  /// The q-quantile (0..1, nearest rank) of the kept samples [ns]; 0 if none.
  std::int64_t Quantile(double q) const;

 private:
  std::vector<std::int64_t> samples_;
  std::uint64_t count_ = 0;
};

}  // namespace sblimp::natnet
