#pragma once
// The one world an agent flies with: the writer of the first tick it hears
// (a world writes each vehicle's ticks through one writer). A tick from any
// other writer is a second world on the domain (two runs mixed, or a world
// restarted under a running agent): it is never served, and the agent's
// main loop refuses to go on (dds::DomainConflict). Accept runs on
// Cyclone's receive thread, the rest on the main thread.

#include <dds/dds.h>

#include <atomic>
#include <cstdint>
#include <string>

#include "sblimp/dds/domain_claim.h"

namespace sblimp::agents {

class WorldLock {
 public:
  /// True when `writer` (a tick's publication_handle) is the world this
  /// agent flies with; the first writer heard becomes it.
  bool Accept(dds_instance_handle_t writer) noexcept {
    dds_instance_handle_t expected = 0;
    if (world_.compare_exchange_strong(expected, writer) || expected == writer) return true;
    dds_instance_handle_t none = 0;
    second_.compare_exchange_strong(none, writer);
    return false;
  }
  /// Throws dds::DomainConflict once a second world's tick came.
  void Check(std::uint16_t vehicle_id, int domain) const {
    if (second_.load() == 0) return;
    throw dds::DomainConflict(
        "vehicle " + std::to_string(vehicle_id) + ": ticks from two worlds on DDS domain " +
        std::to_string(domain) +
        " (two runs on one domain, or a world restarted under this agent); flying on a mix of "
        "them is refused: give each run a domain of its own with --domain N (0..232) or "
        "$SBLIMP_DOMAIN");
  }

 private:
  std::atomic<dds_instance_handle_t> world_{0};
  std::atomic<dds_instance_handle_t> second_{0};
};

}  // namespace sblimp::agents
