// One run per domain (domain_claim.h), in process: the older claim stays
// and the younger sees it, the same answer on both sides; processes of one
// run are not rivals; a world with no claim stays over any claim. Domains
// 86..88 (offsets below).
#include "sblimp/dds/domain_claim.h"

#include <gtest/gtest.h>

#include "dds_test_support.h"

namespace sblimp::dds {
namespace {

using testing::TestDomain;
using testing::WaitUntil;

enum Offset : int { kOlderStays = 0, kOneRun = 1, kUnclaimedWorld = 2 };

RunClaim Claim(std::int64_t start_ns, std::int64_t pid, const char* program) {
  RunClaim c;
  c.start_ns = start_ns;
  c.pid = pid;
  c.program = program;
  return c;
}

TEST(RunClaim, TextRoundTripsAndBadTextIsNone) {
  const RunClaim c = RunClaim::New("sblimp-launch");
  const auto back = RunClaim::Parse(c.Text());
  ASSERT_TRUE(back.has_value());
  EXPECT_TRUE(back->SameRun(c));
  EXPECT_EQ(back->program, "sblimp-launch");
  EXPECT_FALSE(RunClaim::Parse("").has_value());
  EXPECT_FALSE(RunClaim::Parse("12 x sblimp-sim").has_value());
  EXPECT_FALSE(RunClaim::Parse("-5 3 sblimp-sim").has_value());
  // Older: earlier start, then the smaller pid.
  EXPECT_TRUE(Claim(1, 9, "a").OlderThan(Claim(2, 1, "b")));
  EXPECT_TRUE(Claim(5, 1, "a").OlderThan(Claim(5, 2, "b")));
  EXPECT_FALSE(Claim(5, 2, "a").OlderThan(Claim(5, 2, "b")));
}

TEST(DomainClaim, TheOlderClaimStaysAndTheYoungerSeesIt) {
  const dds_domainid_t domain = TestDomain(kOlderStays);
  Participant a(domain), b(domain);
  DomainClaim older(a, Claim(1000, 7, "sblimp-launch"));
  DomainClaim younger(b, Claim(1001, 3, "sblimp-sim"));
  ASSERT_TRUE(WaitUntil([&] { return younger.Winner().has_value(); }));
  const Rival holder = *younger.Winner();
  ASSERT_TRUE(holder.claim.has_value());
  EXPECT_TRUE(holder.claim->SameRun(older.claim()));
  EXPECT_NE(holder.Describe().find("sblimp-launch pid 7"), std::string::npos) << holder.Describe();
  ASSERT_TRUE(WaitUntil([&] { return older.Rivals().size() == 1; }));
  EXPECT_FALSE(older.Winner().has_value());
  const std::string message = DomainTakenMessage(static_cast<int>(domain), holder);
  EXPECT_NE(message.find("DDS domain " + std::to_string(domain) + " already has a run"),
            std::string::npos);
  EXPECT_NE(message.find("--domain N"), std::string::npos);
}

TEST(DomainClaim, ProcessesOfOneRunAreNotRivals) {
  const dds_domainid_t domain = TestDomain(kOneRun);
  Participant launcher_side(domain), world_side(domain), stranger_side(domain);
  DomainClaim launcher(launcher_side, Claim(2000, 11, "sblimp-launch"));
  DomainClaim world(world_side, Claim(2000, 11, "sblimp-launch"));
  // A third participant proves discovery has run: both see it, not each other.
  DomainClaim stranger(stranger_side, Claim(3000, 12, "sblimp-sim"));
  ASSERT_TRUE(WaitUntil([&] { return stranger.Rivals().size() == 2; }));
  ASSERT_TRUE(WaitUntil([&] { return launcher.Rivals().size() == 1 && world.Rivals().size() == 1; }));
  EXPECT_FALSE(launcher.Winner().has_value());
  EXPECT_FALSE(world.Winner().has_value());
}

TEST(DomainClaim, AWorldWithoutAClaimStays) {
  const dds_domainid_t domain = TestDomain(kUnclaimedWorld);
  Participant old_world(domain), b(domain);
  Topic<sblimp_SimStatus> topic(old_world);
  Publisher swarm(old_world, kSwarmPartition);
  Writer<sblimp_SimStatus> status(swarm, topic, TopicQos<sblimp_SimStatus>(RunMode::kLockstep));
  DomainClaim claim(b, Claim(1, 1, "sblimp-launch"));  // as old as a claim can be
  ASSERT_TRUE(WaitUntil([&] { return claim.Winner().has_value(); }));
  EXPECT_FALSE(claim.Winner()->claim.has_value());
}

}  // namespace
}  // namespace sblimp::dds
