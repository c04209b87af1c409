#pragma once
/// @file
/// One world per domain, the world's side (dds::DomainClaim). Before the
/// world creates a single writer it claims the domain for its run (the
/// launcher's claim from $SBLIMP_RUN_CLAIM, or its own when started
/// alone) and refuses when a run that stays over it is already there; a
/// world started alone first watches discovery for kClaimWindow (the
/// launcher has done that for its own). While the world runs, a thread
/// keeps looking, so a rival with an older claim discovered late still
/// stops the younger run; one without a claim is logged and ignored then.

#include <atomic>
#include <chrono>
#include <mutex>
#include <string>
#include <thread>

#include "sblimp/dds/domain_claim.h"

namespace sblimp::sim {

class WorldGuard {
 public:
  /// Claims the domain; throws dds::DomainConflict (the message names the
  /// domain and --domain) when another run holds it. `stop` cuts the wait.
  WorldGuard(const dds::Participant& participant, const std::atomic<bool>& stop);
  ~WorldGuard();  ///< joins the watch
  WorldGuard(const WorldGuard&) = delete;
  WorldGuard& operator=(const WorldGuard&) = delete;

  /// From now on a rival that stays over this run sets `*stop`, checked
  /// every 100 ms on a thread of its own, until the guard is destroyed.
  void Watch(std::atomic<bool>* stop);
  /// The refusal that stopped the run, "" when none.
  std::string conflict() const;

 private:
  dds::DomainClaim claim_;
  mutable std::mutex mutex_;
  std::string conflict_;
  std::atomic<bool> done_{false};
  std::thread watch_;
};

}  // namespace sblimp::sim
