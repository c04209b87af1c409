// The world's side of one run per domain (world_guard.h), in process: a
// world refuses a domain an older run holds, and a running world that
// meets an older run later is stopped with the refusal. Domains 107-108.
#include "world_guard.h"

#include <gtest/gtest.h>
#include <stdlib.h>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <string>
#include <thread>

namespace sblimp::sim {
namespace {

dds_domainid_t Domain(int offset) {
  const char* base = std::getenv("SBLIMP_TEST_DOMAIN");
  return static_cast<dds_domainid_t>((base != nullptr ? std::atoi(base) : 107) + offset);
}

// Older than any claim made now.
dds::RunClaim OldClaim() {
  dds::RunClaim c;
  c.start_ns = 1;
  c.pid = 1;
  c.program = "sblimp-launch";
  return c;
}

bool WaitFor(const std::atomic<bool>& flag, std::chrono::seconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (!flag.load() && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  return flag.load();
}

TEST(WorldGuard, RefusesADomainAnOlderRunHolds) {
  ::unsetenv(dds::kRunClaimEnv);  // a world started alone
  const dds_domainid_t domain = Domain(0);
  dds::Participant holder_side(domain), world_side(domain);
  const dds::DomainClaim holder(holder_side, OldClaim());
  const std::atomic<bool> stop{false};
  try {
    WorldGuard guard(world_side, stop);
    FAIL() << "a second world started on a domain that has a run";
  } catch (const dds::DomainConflict& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("DDS domain " + std::to_string(domain) + " already has a run"),
              std::string::npos) << what;
    EXPECT_NE(what.find("--domain N"), std::string::npos) << what;
  }
}

TEST(WorldGuard, AnOlderRunSeenLateStopsTheWorld) {
  ::setenv(dds::kRunClaimEnv, dds::RunClaim::New("sblimp-launch").Text().c_str(), 1);
  const dds_domainid_t domain = Domain(1);
  dds::Participant world_side(domain), late_side(domain);
  std::atomic<bool> stop{false};
  WorldGuard guard(world_side, stop);  // launched: no window, the domain is free
  guard.Watch(&stop);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  EXPECT_FALSE(stop.load()) << "stopped with no rival";
  EXPECT_EQ(guard.conflict(), "");
  const dds::DomainClaim late(late_side, OldClaim());
  ASSERT_TRUE(WaitFor(stop, std::chrono::seconds(10))) << "the older run did not stop the world";
  EXPECT_NE(guard.conflict().find("already has a run (sblimp-launch pid 1"), std::string::npos)
      << guard.conflict();
  ::unsetenv(dds::kRunClaimEnv);
}

}  // namespace
}  // namespace sblimp::sim
