#pragma once
// The one world an agent flies with: the writer of the first tick it heard
// (a world writes each vehicle's ticks through one writer). A tick from
// another writer while that one is still matched is a second world on the
// domain (two runs mixed): it is never served, and the agent's main loop
// refuses to go on (dds::DomainConflict). A writer that is gone (its
// world ended, e.g. sblimp-mocap restarted) hands over to the next one.
// Accept runs on Cyclone's receive thread, the rest on the main thread.

#include <atomic>
#include <cstdint>
#include <string>

#include "sblimp/dds/domain_claim.h"
#include "sblimp/dds/reader.h"

namespace sblimp::agents {

class WorldLock {
 public:
  /// The reader the ticks come through, to tell a gone writer from a live one.
  void Watch(dds_entity_t tick_reader) noexcept { reader_.store(tick_reader); }

  /// True when `writer` (a tick's publication_handle) is the world this
  /// agent flies with; the first writer heard becomes it.
  bool Accept(dds_instance_handle_t writer) noexcept {
    dds_instance_handle_t world = 0;
    if (world_.compare_exchange_strong(world, writer) || world == writer) return true;
    dds_guid_t participant{};
    const dds_entity_t reader = reader_.load();
    if (reader > 0 && !dds::MatchedWriterParticipant(reader, world, &participant) &&
        world_.compare_exchange_strong(world, writer)) {
      changes_.fetch_add(1);
      return true;
    }
    dds_instance_handle_t none = 0;
    second_.compare_exchange_strong(none, writer);
    return false;
  }
  /// True once per hand-over to a new world since the last call.
  bool TakeChange() noexcept { return changes_.exchange(0) > 0; }
  /// Throws dds::DomainConflict once a second world's tick came.
  void Check(std::uint16_t vehicle_id, int domain) const {
    if (second_.load() == 0) return;
    throw dds::DomainConflict(
        "vehicle " + std::to_string(vehicle_id) + ": ticks from two worlds at once on DDS domain " +
        std::to_string(domain) +
        " (two runs on one domain); flying on a mix of them is refused: give each run a domain "
        "of its own with --domain N (0..232) or $SBLIMP_DOMAIN");
  }

 private:
  std::atomic<dds_entity_t> reader_{0};
  std::atomic<dds_instance_handle_t> world_{0};
  std::atomic<dds_instance_handle_t> second_{0};
  std::atomic<int> changes_{0};
};

}  // namespace sblimp::agents
