#pragma once
/// @file
/// Reading samples without allocating per call.
///
/// SampleBuffer<T> is caller-owned storage for up to `capacity` samples and
/// their sample infos, allocated once. Reader<T>::take/read fill it and put
/// the samples that carry data first: buffer[0 .. size()) are all valid.
/// Samples without data (valid_data == false: an instance changed state,
/// e.g. its writer went away; a keyed reader gets one per instance) are
/// never counted as data; they follow, as invalid(0 .. invalid_size()),
/// with only their key fields (vehicle_id) meaningful.
///
/// Sequence members keep their storage between calls: the first sample
/// that fills a sequence allocates it, later calls reuse it. After warm-up
/// a take allocates nothing.
///
/// ListenerReader<T> is the push variant: it takes on Cyclone's receive
/// thread and calls back once per valid sample (about twice as fast as a
/// waitset hand-off: a cross-process ping-pong of a 100-byte keyed sample
/// measured 23 us round trip with a listener, 49-68 us with a waitset).

#include <dds/dds.h>

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <functional>
#include <memory>
#include <mutex>
#include <type_traits>
#include <utility>
#include <vector>

#include "sblimp/dds/entity.h"
#include "sblimp/dds/qos.h"
#include "sblimp/dds/topics.h"

namespace sblimp::dds {

template <typename T>
class SampleBuffer {
  // Slots are swapped bytewise; the generated C structs allow it.
  static_assert(std::is_trivially_copyable_v<T>, "T must be a generated topic type");

 public:
  explicit SampleBuffer(std::size_t capacity)
      : samples_(capacity), infos_(capacity), slots_(capacity) {
    // All bytes zero, padding too: no sequence storage yet, and samples
    // compare bytewise.
    std::memset(static_cast<void*>(samples_.data()), 0, capacity * sizeof(T));
    for (std::size_t i = 0; i < capacity; ++i) slots_[i] = &samples_[i];
  }
  ~SampleBuffer() {
    for (T& sample : samples_)
      dds_sample_free(&sample, TopicTraits<T>::descriptor(), DDS_FREE_CONTENTS);
  }
  SampleBuffer(const SampleBuffer&) = delete;
  SampleBuffer& operator=(const SampleBuffer&) = delete;

  std::size_t capacity() const noexcept { return samples_.size(); }

  /// Valid samples of the last take/read.
  std::size_t size() const noexcept { return valid_; }
  bool empty() const noexcept { return valid_ == 0; }
  const T& operator[](std::size_t i) const noexcept { return samples_[i]; }
  const dds_sample_info_t& info(std::size_t i) const noexcept { return infos_[i]; }
  const T* begin() const noexcept { return samples_.data(); }
  const T* end() const noexcept { return samples_.data() + valid_; }

  /// Samples without data of the last take/read (instance state changes).
  std::size_t invalid_size() const noexcept { return invalid_; }
  /// Key fields only.
  const T& invalid(std::size_t i) const noexcept { return samples_[valid_ + i]; }
  const dds_sample_info_t& invalid_info(std::size_t i) const noexcept { return infos_[valid_ + i]; }

  /// Reads or takes into the buffer from a reader or condition handle.
  /// Returns the number of samples read, valid or not, or a negative
  /// DDS_RETCODE_*. Used by Reader and ListenerReader.
  dds_return_t load(dds_entity_t reader_or_condition, bool take, std::uint32_t mask) noexcept {
    valid_ = invalid_ = 0;
    const auto max = static_cast<std::uint32_t>(samples_.size());
    const dds_return_t n =
        take ? dds_take_mask(reader_or_condition, slots_.data(), infos_.data(), max, max, mask)
             : dds_read_mask(reader_or_condition, slots_.data(), infos_.data(), max, max, mask);
    if (n < 0) return n;
    const auto count = static_cast<std::size_t>(n);
    // Stable for the valid samples: they stay in arrival order.
    for (std::size_t i = 0; i < count; ++i) {
      if (!infos_[i].valid_data) continue;
      if (i != valid_) swap_slots(i, valid_);
      ++valid_;
    }
    invalid_ = count - valid_;
    return n;
  }

 private:
  void swap_slots(std::size_t a, std::size_t b) noexcept {
    // Bytewise, so sequence storage moves with its sample and padding too.
    alignas(T) unsigned char tmp[sizeof(T)];
    std::memcpy(tmp, &samples_[a], sizeof(T));
    std::memcpy(&samples_[a], &samples_[b], sizeof(T));
    std::memcpy(&samples_[b], tmp, sizeof(T));
    std::swap(infos_[a], infos_[b]);
  }

  std::vector<T> samples_;
  std::vector<dds_sample_info_t> infos_;
  std::vector<void*> slots_;  // &samples_[i], the form dds_take wants
  std::size_t valid_ = 0;
  std::size_t invalid_ = 0;
};

/// Writers matched to `reader` right now (0 on error).
inline std::int32_t MatchedWriters(dds_entity_t reader) noexcept {
  dds_subscription_matched_status_t status{};
  return dds_get_subscription_matched_status(reader, &status) == DDS_RETCODE_OK
             ? static_cast<std::int32_t>(status.current_count)
             : 0;
}

/// The participant of `writer` (a sample's publication_handle) matched to
/// `reader`: false when it is not (or no longer) matched.
inline bool MatchedWriterParticipant(dds_entity_t reader, dds_instance_handle_t writer,
                                     dds_guid_t* participant_key) noexcept {
  dds_builtintopic_endpoint_t* e = dds_get_matched_publication_data(reader, writer);
  if (e == nullptr) return false;
  *participant_key = e->participant_key;
  dds_builtintopic_free_endpoint(e);
  return true;
}

/// The participants of the writers matched to `reader` right now.
inline std::vector<dds_guid_t> MatchedWriterParticipants(dds_entity_t reader) {
  return detail::MatchedParticipants(reader, MatchedWriters(reader), dds_get_matched_publications,
                                     dds_get_matched_publication_data);
}

/// Pull reader: take/read into a SampleBuffer, wait on condition().
template <typename T>
class Reader {
 public:
  /// A reader in `subscriber`'s partitions.
  Reader(const Subscriber& subscriber, const Topic<T>& topic, const Qos& qos)
      : Reader(subscriber.handle(), topic, qos) {}
  /// A reader in the default partition.
  Reader(const Participant& participant, const Topic<T>& topic, const Qos& qos)
      : Reader(participant.handle(), topic, qos) {}

  /// Removes up to buffer.capacity() samples (matching `mask`, e.g.
  /// DDS_NOT_READ_SAMPLE_STATE) from the reader into `buffer`. Returns the
  /// number of valid samples (buffer.size()), or a negative DDS_RETCODE_*.
  dds_return_t take(SampleBuffer<T>& buffer, std::uint32_t mask = DDS_ANY_STATE) noexcept {
    const dds_return_t n = buffer.load(entity_.get(), true, mask);
    return n < 0 ? n : static_cast<dds_return_t>(buffer.size());
  }
  /// As take(), but leaves the samples in the reader, marked read (e.g. the
  /// latched Mission, read again each tick).
  dds_return_t read(SampleBuffer<T>& buffer, std::uint32_t mask = DDS_ANY_STATE) noexcept {
    const dds_return_t n = buffer.load(entity_.get(), false, mask);
    return n < 0 ? n : static_cast<dds_return_t>(buffer.size());
  }

  /// Writers matched right now. Discovery only, no sign of life.
  std::int32_t matched_writers() const noexcept { return MatchedWriters(entity_.get()); }
  dds_entity_t handle() const noexcept { return entity_.get(); }
  /// True while the reader holds samples not yet read or taken (including
  /// samples without data); what WaitSet::attach waits on.
  dds_entity_t condition() const noexcept { return condition_; }

 private:
  Reader(dds_entity_t parent, const Topic<T>& topic, const Qos& qos)
      : entity_(CheckEntity(dds_create_reader(parent, topic.handle(), qos.get(), nullptr),
                            "dds_create_reader")),
        condition_(CheckEntity(
            dds_create_readcondition(entity_.get(), DDS_NOT_READ_SAMPLE_STATE | DDS_ANY_VIEW_STATE |
                                                        DDS_ANY_INSTANCE_STATE),
            "dds_create_readcondition")) {}

  Entity entity_;
  dds_entity_t condition_;  // a child of entity_: deleted with it
};

/// Push reader: calls `on_sample` for every valid sample, on Cyclone's
/// receive thread, as samples arrive. The callback must not block or
/// throw; calls for one reader never overlap. Samples without data are
/// taken and dropped.
template <typename T>
class ListenerReader {
 public:
  using OnSample = std::function<void(const T& sample, const dds_sample_info_t& info)>;

  /// `batch` is the SampleBuffer capacity one take uses.
  ListenerReader(const Subscriber& subscriber, const Topic<T>& topic, const Qos& qos,
                 std::size_t batch, OnSample on_sample)
      : ListenerReader(subscriber.handle(), topic, qos, batch, std::move(on_sample)) {}
  ListenerReader(const Participant& participant, const Topic<T>& topic, const Qos& qos,
                 std::size_t batch, OnSample on_sample)
      : ListenerReader(participant.handle(), topic, qos, batch, std::move(on_sample)) {}

  ListenerReader(ListenerReader&&) noexcept = default;
  ListenerReader& operator=(ListenerReader&& other) noexcept {
    entity_.reset();  // waits for a running callback before its state goes
    state_ = std::move(other.state_);
    entity_ = std::move(other.entity_);
    return *this;
  }

  std::int32_t matched_writers() const noexcept { return MatchedWriters(entity_.get()); }
  dds_entity_t handle() const noexcept { return entity_.get(); }

 private:
  struct State {
    State(std::size_t batch, OnSample callback) : buffer(batch), on_sample(std::move(callback)) {}
    std::mutex mutex;
    SampleBuffer<T> buffer;
    OnSample on_sample;
  };

  ListenerReader(dds_entity_t parent, const Topic<T>& topic, const Qos& qos, std::size_t batch,
                 OnSample on_sample)
      : state_(std::make_unique<State>(batch, std::move(on_sample))) {
    dds_listener_t* listener = dds_create_listener(state_.get());
    dds_lset_data_available(listener, &ListenerReader::OnDataAvailable);
    const dds_entity_t reader = dds_create_reader(parent, topic.handle(), qos.get(), listener);
    dds_delete_listener(listener);
    entity_ = Entity(CheckEntity(reader, "dds_create_reader"));
  }

  static void OnDataAvailable(dds_entity_t reader, void* arg) {
    auto& state = *static_cast<State*>(arg);
    std::lock_guard<std::mutex> lock(state.mutex);
    const auto full = static_cast<dds_return_t>(state.buffer.capacity());
    dds_return_t n;
    do {
      n = state.buffer.load(reader, true, DDS_ANY_STATE);
      for (std::size_t i = 0; i < state.buffer.size(); ++i)
        state.on_sample(state.buffer[i], state.buffer.info(i));
    } while (n == full);
  }

  // Order matters: entity_ is destroyed first, and dds_delete waits for a
  // running callback, which uses *state_.
  std::unique_ptr<State> state_;
  Entity entity_;
};

}  // namespace sblimp::dds
