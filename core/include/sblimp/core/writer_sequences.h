#pragma once
/// @file
/// WriterSequences: the order of one topic's samples, per writer. Every
/// sample carries its writer's sequence number (Header.seq: 1, 2, 3, ...;
/// 0 = not set); a reader sees several writers at once (a world and a
/// stray publisher, or a writer and its restarted successor), so order is
/// judged per writer and never across them.
///
/// Observe(writer, seq) says whether the sample is the writer's next, comes
/// after a gap (the samples in between were lost: counted, the sample is
/// good), or is a duplicate or older than the writer's newest (a reversal:
/// the caller refuses it). Counts saturate instead of wrapping.
/// Holds the last kWriters writers heard; one not heard for longest makes
/// room for a new one. Pure, allocates nothing.

#include <array>
#include <cstdint>

namespace sblimp::core {

enum class SequenceCheck : std::uint8_t {
  kNext,       ///< the writer's next sample, or its first, or seq 0 (not set)
  kAfterGap,   ///< good, but samples before it were lost
  kDuplicate,  ///< the writer's newest seq again
  kReversed,   ///< older than the writer's newest
};

struct SequenceCounts {
  std::uint64_t missing = 0;     ///< samples skipped by gaps
  std::uint64_t duplicates = 0;
  std::uint64_t reversals = 0;
};

class WriterSequences {
 public:
  static constexpr std::size_t kWriters = 8;

  /// `writer`: any id unique per writer (a DDS publication handle), not 0.
  SequenceCheck Observe(std::uint64_t writer, std::uint64_t seq) noexcept {
    if (seq == 0) return SequenceCheck::kNext;
    Slot* slot = Find(writer);
    ++clock_;
    if (slot == nullptr) {
      slot = Oldest();
      *slot = Slot{writer, seq, clock_};
      return SequenceCheck::kNext;
    }
    slot->last_heard = clock_;
    if (seq == slot->newest) return Count(&counts_.duplicates, 1), SequenceCheck::kDuplicate;
    if (seq < slot->newest) return Count(&counts_.reversals, 1), SequenceCheck::kReversed;
    const std::uint64_t skipped = seq - slot->newest - 1;
    slot->newest = seq;
    if (skipped == 0) return SequenceCheck::kNext;
    Count(&counts_.missing, skipped);
    return SequenceCheck::kAfterGap;
  }

  const SequenceCounts& counts() const noexcept { return counts_; }

 private:
  struct Slot {
    std::uint64_t writer = 0;  // 0: free
    std::uint64_t newest = 0;
    std::uint64_t last_heard = 0;
  };
  static void Count(std::uint64_t* c, std::uint64_t n) noexcept {
    *c = (*c > UINT64_MAX - n) ? UINT64_MAX : *c + n;
  }
  Slot* Find(std::uint64_t writer) noexcept {
    for (Slot& s : slots_)
      if (s.writer == writer && writer != 0) return &s;
    return nullptr;
  }
  Slot* Oldest() noexcept {
    Slot* oldest = &slots_[0];
    for (Slot& s : slots_)
      if (s.last_heard < oldest->last_heard) oldest = &s;
    return oldest;
  }

  std::array<Slot, kWriters> slots_{};
  std::uint64_t clock_ = 0;
  SequenceCounts counts_;
};

}  // namespace sblimp::core
