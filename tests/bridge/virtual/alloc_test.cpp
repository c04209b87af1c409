// HandlePacket, CollectDue, OnImu and Step allocate nothing once the vehicle
// is built: the firmware's per-packet and per-tick paths stay off the heap.

#include <gtest/gtest.h>

#include "allocation_counter.h"
#include "test_util.h"

namespace sblimp::virtual_cf {
namespace {

using namespace test;  // NOLINT

TEST(VirtualCrazyflieAllocation, PacketAndControlPathsAllocateNothing) {
  VirtualCrazyflie cf;
  // Everything encoded up front (the test's own packets may allocate).
  const crtp::Packet pose = Up(crtp::ExtPose{0, 0, 1, 0, 0, 0, 1});
  const crtp::Packet velocity = Up(crtp::VelocityWorld{0.1f, 0, 0, 5});
  const crtp::Packet full = Up(crtp::MakeFullState(crtp::FullStateSi{{0, 0, 1}, {}, {}, {0, 0, 0, 1}, {}}).value());
  const crtp::Packet version = Up(crtp::ProtocolVersionRequest{});
  const crtp::Packet toc_item = Up(crtp::LogTocItemRequest{3});
  const crtp::Packet param_read = Up(crtp::ParamReadRequest{2});
  crtp::LogCreateBlock create;
  create.block_id = 1;
  (void)create.entries.push_back(Entry("stateEstimate", "x"));
  (void)create.entries.push_back(Entry("pm", "vbat"));
  const crtp::Packet create_p = Up(create);
  const crtp::Packet start_p = Up(crtp::LogStartBlock{1, 1});
  crtp::Packet junk(crtp::MakeHeader(static_cast<crtp::Port>(1), 0));

  Replies out;
  const long before = sblimp::test::Allocations();
  cf.HandlePacket(create_p, 0, &out);
  cf.HandlePacket(start_p, 0, &out);
  for (std::int64_t t = 0; t < 2 * kS; t += 2 * kMs) {
    out.clear();
    cf.OnImu(Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, 9.81), t);
    if (t % (8 * kMs) == 0) cf.HandlePacket(pose, t, &out);
    if (t % (100 * kMs) == 0) {
      cf.HandlePacket(t < kS ? velocity : full, t, &out);
      cf.HandlePacket(version, t, &out);
      cf.HandlePacket(toc_item, t, &out);
      cf.HandlePacket(param_read, t, &out);
      cf.HandlePacket(junk, t, &out);
    }
    (void)cf.Step(t);
    cf.CollectDue(t, &out);
  }
  EXPECT_EQ(sblimp::test::Allocations() - before, 0);
  EXPECT_GT(cf.counters().log_packets, 100u);
  EXPECT_EQ(cf.counters().pose_rejected, 0u);
}

}  // namespace
}  // namespace sblimp::virtual_cf
