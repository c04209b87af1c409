#pragma once
// The one world an agent flies with: the writer of the first tick it heard
// from a participant that hears the agent's answers (the lockstep
// handshake: the world reads this agent's RotorCommand; a stray publisher
// of ticks does not). A world writes each vehicle's ticks through one
// writer, so every later tick must come from that writer. A tick from any
// other writer while the world is still matched (a stray or hostile
// publisher, or a second run on the domain) is refused and counted, never
// served and never fatal: the agent flies on with its world. A world that
// is gone (it ended, e.g. sblimp-mocap restarted) hands over to the next
// one that handshakes.
// Accept runs on Cyclone's receive thread, the rest on the main thread.

#include <atomic>
#include <cstdint>
#include <cstring>
#include <mutex>

#include "sblimp/dds/reader.h"

namespace sblimp::agents {

class WorldLock {
 public:
  enum class Verdict : std::uint8_t {
    kWorld,     // from the world this agent flies with
    kNewWorld,  // from a new world, which took over (the old one is gone): reset its clock
    kForeign,   // from another writer: refuse and count
  };

  /// The reader the ticks come through, to tell a gone writer from a live one.
  void Watch(dds_entity_t tick_reader) noexcept { reader_.store(tick_reader); }

  /// Judges a tick from `writer` (its publication_handle). `hears_answers`
  /// (a participant's GUID -> bool) is the handshake; it is asked only about
  /// writers that are not the world yet.
  template <typename HearsAnswers>
  Verdict Accept(dds_instance_handle_t writer, HearsAnswers&& hears_answers) noexcept {
    dds_instance_handle_t world = world_.load();
    if (world != 0 && world == writer) return Verdict::kWorld;
    const dds_entity_t reader = reader_.load();
    dds_guid_t participant{};
    if (reader <= 0 || !dds::MatchedWriterParticipant(reader, writer, &participant) ||
        !hears_answers(participant))
      return Foreign(writer);
    if (world != 0) {
      dds_guid_t old{};
      if (dds::MatchedWriterParticipant(reader, world, &old)) return Foreign(writer);
    }
    if (!world_.compare_exchange_strong(world, writer)) return Foreign(writer);
    {
      std::lock_guard<std::mutex> lock(participant_mutex_);
      world_participant_ = participant;
    }
    if (world == 0) return Verdict::kWorld;
    changes_.fetch_add(1);
    return Verdict::kNewWorld;
  }

  /// True when `writer`, seen on `reader` (e.g. SimStatus), belongs to the
  /// world's participant: only the world says how fast world time runs.
  bool FromWorld(dds_entity_t reader, dds_instance_handle_t writer) const {
    if (world_.load() == 0) return false;
    dds_guid_t participant{};
    if (!dds::MatchedWriterParticipant(reader, writer, &participant)) return false;
    std::lock_guard<std::mutex> lock(participant_mutex_);
    return std::memcmp(&participant, &world_participant_, sizeof participant) == 0;
  }

  /// True once per hand-over to a new world since the last call.
  bool TakeChange() noexcept { return changes_.exchange(0) > 0; }
  /// A writer refused since the last call (0: none), to name it in the log
  /// once: the newest one.
  dds_instance_handle_t TakeForeign() noexcept { return foreign_.exchange(0); }

 private:
  Verdict Foreign(dds_instance_handle_t writer) noexcept {
    if (last_foreign_.exchange(writer) != writer) foreign_.store(writer);
    return Verdict::kForeign;
  }

  std::atomic<dds_entity_t> reader_{0};
  std::atomic<dds_instance_handle_t> world_{0};
  std::atomic<dds_instance_handle_t> foreign_{0};       // for the log, taken by the main loop
  std::atomic<dds_instance_handle_t> last_foreign_{0};  // logged once per writer in a row
  std::atomic<int> changes_{0};
  mutable std::mutex participant_mutex_;
  dds_guid_t world_participant_{};  // of the world's tick writer
};

}  // namespace sblimp::agents
