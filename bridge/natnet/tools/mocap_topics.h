#pragma once
// The one DDS seam of sblimp-mocap: routed frames (router.h) out as
// MocapPose and Tick, per vehicle, in that vehicle's partition "v<id>",
// the way sblimp-sim writes them (physics/sim/sim_node.cpp): for each
// vehicle, its MocapPose (when the frame had its body) and then its Tick
// listing that pose's seq, so an agent steps on each mocap frame as it
// steps on the sim's ticks. No SimStatus: no world runs, and every stamp
// is CLOCK_REALTIME ns (idl/sblimp.idl, Header).
//
// The header names no DDS type, so the rest of the tool builds without
// Cyclone's headers.
#include <cstdint>
#include <memory>
#include <vector>

#include "sblimp/natnet/router.h"

namespace sblimp::mocap {

struct PublishCounters {
  std::uint64_t poses = 0;           ///< MocapPose samples written
  std::uint64_t ticks = 0;           ///< Tick samples written
  std::uint64_t write_failures = 0;  ///< dds_write returned an error
};

/// $SBLIMP_DOMAIN, or 0 (sblimp::dds::DefaultDomain, the other tools' default).
int DefaultDomain();

class MocapTopics {
 public:
  /// Joins `domain` and creates one publisher and its two writers per
  /// vehicle. reliable: the sensor profile of lockstep (reliable), else of
  /// real time (best effort); match the agents' --mode. Throws
  /// std::runtime_error (sblimp::dds::Error) when DDS refuses.
  MocapTopics(int domain, const std::vector<std::uint16_t>& vehicle_ids, bool reliable);
  ~MocapTopics();
  MocapTopics(const MocapTopics&) = delete;
  MocapTopics& operator=(const MocapTopics&) = delete;

  /// Writes every slot's MocapPose (present ones) and then its Tick
  /// (tick_index = frame.index, t_ns = stamp_ns, dt_ns = period_ns).
  /// Slots must be in the vehicle order given at construction.
  void Publish(const natnet::RoutedFrame& frame);

  /// True once every vehicle's MocapPose and Tick writers have matched a
  /// reader (the writers' side of discovery: only then are samples sent).
  bool AllMatched() const;

  const PublishCounters& counters() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace sblimp::mocap
