#include "mocap_topics.h"

#include <algorithm>
#include <array>
#include <deque>

#include "sblimp/dds/dds.h"
#include "sblimp/dds/vectors.h"

namespace sblimp::mocap {
namespace {

// One vehicle's writers, in its partition (as VehicleLink in sim_node.cpp).
struct VehicleWriters {
  VehicleWriters(const dds::Participant& participant, std::uint16_t vehicle_id, dds::RunMode mode,
                 const dds::Topic<sblimp_MocapPose>& mocap_topic,
                 const dds::Topic<sblimp_Tick>& tick_topic)
      : id(vehicle_id),
        publisher(participant, dds::VehiclePartition(vehicle_id)),
        mocap(publisher, mocap_topic, dds::TopicQos<sblimp_MocapPose>(mode)),
        tick(publisher, tick_topic, dds::TopicQos<sblimp_Tick>(mode)) {}
  std::uint16_t id;
  dds::Publisher publisher;
  dds::Writer<sblimp_MocapPose> mocap;
  dds::Writer<sblimp_Tick> tick;
  std::array<sblimp_SampleRef, 1> refs{};
};

}  // namespace

int DefaultDomain() { return dds::DefaultDomain(); }

struct MocapTopics::Impl {
  Impl(int domain, const std::vector<std::uint16_t>& ids, bool reliable)
      : mode(reliable ? dds::RunMode::kLockstep : dds::RunMode::kRealtime),
        participant(static_cast<dds_domainid_t>(domain)),
        mocap_topic(participant),
        tick_topic(participant) {
    // A deque: the writers own DDS entities and never move once built.
    for (std::uint16_t id : ids)
      vehicles.emplace_back(participant, id, mode, mocap_topic, tick_topic);
  }
  dds::RunMode mode;
  dds::Participant participant;
  dds::Topic<sblimp_MocapPose> mocap_topic;
  dds::Topic<sblimp_Tick> tick_topic;
  std::deque<VehicleWriters> vehicles;
  PublishCounters counters;
};

MocapTopics::MocapTopics(int domain, const std::vector<std::uint16_t>& vehicle_ids, bool reliable)
    : impl_(std::make_unique<Impl>(domain, vehicle_ids, reliable)) {}

MocapTopics::~MocapTopics() = default;

void MocapTopics::Publish(const natnet::RoutedFrame& frame) {
  Impl& m = *impl_;
  const std::size_t n = std::min(frame.slots.size(), m.vehicles.size());
  for (std::size_t i = 0; i < n; ++i) {
    const natnet::VehicleSlot& slot = frame.slots[i];
    VehicleWriters& v = m.vehicles[i];
    std::uint32_t listed = 0;
    if (slot.present) {
      sblimp_MocapPose s{};
      s.header.stamp_ns = frame.stamp_ns;
      s.vehicle_id = v.id;
      s.capture_ns = frame.capture_ns;
      s.frame_number = frame.frame_number;
      s.p_WB = dds::ToVec3(slot.p_W_m);
      s.q_WB = dds::ToQuat(slot.q_WB);
      s.tracking_valid = slot.tracking_valid;
      s.marker_error_m = slot.marker_error_m;
      if (v.mocap.write(s) == DDS_RETCODE_OK) {
        ++m.counters.poses;
      } else {
        ++m.counters.write_failures;
      }
      // Listed even if the write failed: the agent then counts it missing,
      // which is what happened.
      v.refs[listed++] = sblimp_SampleRef{sblimp_SAMPLE_KIND_MOCAP_POSE, s.header.seq};
    }
    // A frame without this body still ticks: the agent predicts, and its
    // supervisor sees the mocap go stale.
    sblimp_Tick tick{};
    tick.header.stamp_ns = frame.stamp_ns;
    tick.vehicle_id = v.id;
    tick.tick_index = frame.index;
    tick.t_ns = frame.stamp_ns;
    tick.dt_ns = frame.period_ns;
    dds::BorrowSequence(tick.samples, v.refs.data(), listed);
    if (v.tick.write(tick) == DDS_RETCODE_OK) {
      ++m.counters.ticks;
    } else {
      ++m.counters.write_failures;
    }
  }
}

bool MocapTopics::AllMatched() const {
  for (const VehicleWriters& v : impl_->vehicles)
    if (v.tick.matched_readers() < 1 || v.mocap.matched_readers() < 1) return false;
  return true;
}

const PublishCounters& MocapTopics::counters() const { return impl_->counters; }

}  // namespace sblimp::mocap
