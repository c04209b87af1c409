#pragma once
/// @file
/// Writer<T>: writes samples of one topic type, stamping the per-writer
/// sequence number of each sample's Header.
///
/// Inputs: samples of T. Output: DDS samples in the publisher's partition.
/// State: the next Header.seq (1 for the first sample). The sample's
/// header.stamp_ns is the caller's: the writer does not know which clock
/// (sim or wall) the process runs on.

#include <dds/dds.h>

#include <chrono>
#include <cstdint>
#include <string>
#include <vector>

#include "sblimp/dds/entity.h"
#include "sblimp/dds/qos.h"
#include "sblimp/dds/topics.h"

namespace sblimp::dds {

template <typename T>
class Writer {
 public:
  /// A writer in `publisher`'s partition.
  Writer(const Publisher& publisher, const Topic<T>& topic, const Qos& qos)
      : Writer(publisher.handle(), topic, qos) {}
  /// A writer in the default partition (Cyclone creates an implicit publisher).
  Writer(const Participant& participant, const Topic<T>& topic, const Qos& qos)
      : Writer(participant.handle(), topic, qos) {}

  /// Sets sample.header.seq to this writer's next sequence number, then
  /// writes. Returns DDS_RETCODE_OK, or e.g. DDS_RETCODE_TIMEOUT when a
  /// reliable reader kept the history full for kMaxBlockingTime. A write
  /// that failed on the way (a timeout) still uses up its number, so the
  /// reader sees the loss as a gap; a sample Cyclone refused to serialise
  /// (an enum value the type does not have) was never sent, and its number
  /// goes to the next sample.
  dds_return_t write(T& sample) noexcept {
    const std::uint64_t seq = next_seq_++;
    sample.header.seq = seq;
    const dds_return_t rc = dds_write(entity_.get(), &sample);
    if (rc == DDS_RETCODE_BAD_PARAMETER || rc == DDS_RETCODE_ERROR) next_seq_ = seq;
    return rc;
  }
  /// Writes `sample` unchanged, Header.seq included (replay, relays, and
  /// samples whose number was taken earlier with reserve_seq()).
  dds_return_t write_as_is(const T& sample) noexcept { return dds_write(entity_.get(), &sample); }
  /// Takes this writer's next sequence number for a sample written later
  /// with write_as_is(), so a copy of it can go out first under the same
  /// number (the world's SensorTick goes ahead of its MocapPose and Imu).
  std::uint64_t reserve_seq() noexcept { return next_seq_++; }
  /// Sends what write batching (Internal/WriteBatch) has queued
  /// (dds_write_flush); a no-op without batching.
  void flush() noexcept { dds_write_flush(entity_.get()); }

  /// Waits until every matched reliable reader has acknowledged what was
  /// written, at most `timeout`: DDS_RETCODE_OK, or DDS_RETCODE_TIMEOUT.
  /// Before a process lets go of a writer, so its last samples are not
  /// dropped while a reader (the recorder) still needs a re-send.
  dds_return_t wait_for_acks(std::chrono::nanoseconds timeout) const noexcept {
    return dds_wait_for_acks(entity_.get(), static_cast<dds_duration_t>(timeout.count()));
  }

  /// Readers matched right now. Discovery only: a dead reader stays matched
  /// for its lease duration, so this is no sign of life.
  std::int32_t matched_readers() const noexcept {
    dds_publication_matched_status_t status{};
    return dds_get_publication_matched_status(entity_.get(), &status) == DDS_RETCODE_OK
               ? static_cast<std::int32_t>(status.current_count)
               : 0;
  }
  /// True when a reader of the participant `participant_key` is matched
  /// right now (e.g. an agent's, found with MatchedWriterParticipant).
  /// Discovery only, as matched_readers().
  bool matched_reader_of(const dds_guid_t& participant_key) const {
    return ContainsGuid(
        detail::MatchedParticipants(entity_.get(), matched_readers(), dds_get_matched_subscriptions,
                                    dds_get_matched_subscription_data),
        participant_key);
  }
  /// True when a reader of every partition ("*": a recorder) is matched
  /// right now. Discovery only, as matched_readers().
  bool matched_recorder() const {
    std::vector<dds_instance_handle_t> handles(static_cast<std::size_t>(matched_readers()) + 4);
    const dds_return_t n = dds_get_matched_subscriptions(entity_.get(), handles.data(), handles.size());
    for (dds_return_t i = 0; i < n && static_cast<std::size_t>(i) < handles.size(); ++i) {
      dds_builtintopic_endpoint_t* e =
          dds_get_matched_subscription_data(entity_.get(), handles[static_cast<std::size_t>(i)]);
      if (e == nullptr) continue;  // unmatched meanwhile
      std::uint32_t count = 0;
      char** names = nullptr;
      bool all = false;
      if (dds_qget_partition(e->qos, &count, &names)) {
        for (std::uint32_t k = 0; k < count; ++k) {
          all = all || std::string(names[k]) == kAllPartitions;
          dds_free(names[k]);
        }
        dds_free(names);
      }
      dds_builtintopic_free_endpoint(e);
      if (all) return true;
    }
    return false;
  }
  /// The sequence number the next write() will stamp.
  std::uint64_t next_seq() const noexcept { return next_seq_; }
  dds_entity_t handle() const noexcept { return entity_.get(); }

 private:
  Writer(dds_entity_t parent, const Topic<T>& topic, const Qos& qos)
      : entity_(CheckEntity(dds_create_writer(parent, topic.handle(), WriterQos(qos).get(), nullptr),
                            "dds_create_writer")) {}

  Entity entity_;
  std::uint64_t next_seq_ = 1;
};

/// Points a generated sequence member at caller-owned storage for writing:
/// no allocation, and DDS will not free it (_release = false).
/// E.g. BorrowSequence(tick.samples, refs.data(), n).
template <typename Sequence, typename Element>
void BorrowSequence(Sequence& sequence, Element* elements, std::uint32_t length) noexcept {
  sequence._buffer = elements;
  sequence._length = length;
  sequence._maximum = length;
  sequence._release = false;
}

}  // namespace sblimp::dds
