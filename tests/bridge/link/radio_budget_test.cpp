// Radio budget arithmetic and the run-time link health check.

#include "sblimp/link/radio_budget.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

namespace sblimp::link {
namespace {

VehicleRates V(int id, double setpoint_hz, double mocap_hz, double downlink_hz) {
  return VehicleRates{id, setpoint_hz, mocap_hz, downlink_hz};
}

TEST(RadioBudget, TwoVehiclesFitAPaWithTheArithmeticSpelledOut) {
  RadioPlan plan;
  plan.radio_index = 0;
  plan.vehicles = {V(3, 100, 100, 142), V(4, 100, 100, 142)};
  const BudgetReport r = CheckRadioBudget({plan});
  EXPECT_TRUE(r.ok);
  ASSERT_EQ(r.radios.size(), 1u);
  EXPECT_DOUBLE_EQ(r.radios[0].load_pkt_s, 400.0);
  EXPECT_DOUBLE_EQ(r.radios[0].capacity_pkt_s, 450.0);
  EXPECT_EQ(r.explanation,
            "radio 0 (Crazyradio PA, 450 pkt/s): "
            "vehicle 3: 100 setpoint + 100 extpose + max(0, 142 downlink - 200) polls = 200; "
            "vehicle 4: 100 setpoint + 100 extpose + max(0, 142 downlink - 200) polls = 200; "
            "total 400 <= 450 ok");
}

TEST(RadioBudget, OverCapacityIsRefusedWithTheArithmetic) {
  RadioPlan plan;
  plan.vehicles = {V(1, 100, 100, 142), V(2, 100, 100, 142), V(3, 100, 100, 142)};
  const BudgetReport r = CheckRadioBudget({plan});
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.explanation.find("total 600 > 450 over capacity"), std::string::npos) << r.explanation;
  EXPECT_NE(r.explanation.find("vehicle 3: 100 setpoint + 100 extpose"), std::string::npos);
}

TEST(RadioBudget, DownlinkBeyondUplinkNeedsPolls) {
  RadioPlan plan;
  plan.vehicles = {V(7, 10, 0, 100)};
  const BudgetReport r = CheckRadioBudget({plan});
  EXPECT_TRUE(r.ok);
  EXPECT_DOUBLE_EQ(r.radios[0].load_pkt_s, 100.0);  // 10 setpoints + 90 polls
  EXPECT_NE(r.explanation.find("max(0, 100 downlink - 10) polls = 100"), std::string::npos)
      << r.explanation;
}

TEST(RadioBudget, PackedBroadcastSharesPosesTwoPerPacket) {
  RadioPlan plan;
  plan.extpose = ExtposeMode::kPackedBroadcast;
  plan.vehicles = {V(1, 50, 100, 100), V(2, 50, 100, 100), V(3, 50, 100, 100)};
  BudgetReport r = CheckRadioBudget({plan});
  // Each vehicle: 50 setpoints + 50 polls (broadcasts carry no acks); poses:
  // ceil(3/2) = 2 packets per frame at 100 Hz.
  EXPECT_DOUBLE_EQ(r.radios[0].load_pkt_s, 500.0);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.explanation.find("extpose broadcast: ceil(3/2) = 2 packets x 100 Hz = 200"),
            std::string::npos)
      << r.explanation;
  plan.model = RadioModel::kCrazyradio2;  // 1000 pkt/s
  r = CheckRadioBudget({plan});
  EXPECT_TRUE(r.ok) << r.explanation;
  EXPECT_NE(r.explanation.find("Crazyradio 2.0, 1000 pkt/s"), std::string::npos);
}

TEST(RadioBudget, CapacityIsConfigurableAndEveryRadioIsChecked) {
  RadioPlan a;
  a.radio_index = 0;
  a.capacity_pkt_s = 300;
  a.vehicles = {V(1, 100, 100, 0)};
  RadioPlan b;
  b.radio_index = 1;
  b.capacity_pkt_s = 150;
  b.vehicles = {V(2, 100, 100, 0)};
  const BudgetReport r = CheckRadioBudget({a, b});
  EXPECT_FALSE(r.ok);
  ASSERT_EQ(r.radios.size(), 2u);
  EXPECT_TRUE(r.radios[0].ok);
  EXPECT_FALSE(r.radios[1].ok);
  EXPECT_NE(r.explanation.find("\nradio 1 (Crazyradio PA, 150 pkt/s)"), std::string::npos)
      << r.explanation;
}

TEST(RadioBudget, BadRatesAreRefusedByName) {
  RadioPlan plan;
  plan.vehicles = {V(5, std::numeric_limits<double>::quiet_NaN(), 100, 0)};
  BudgetReport r = CheckRadioBudget({plan});
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.explanation.find("vehicle 5: setpoint_hz"), std::string::npos) << r.explanation;
  plan.vehicles = {V(5, 100, -1, 0)};
  r = CheckRadioBudget({plan});
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.explanation.find("mocap_hz -1"), std::string::npos) << r.explanation;
  plan.vehicles = {};
  plan.capacity_pkt_s = -5;
  r = CheckRadioBudget({plan});
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.explanation.find("capacity -5"), std::string::npos) << r.explanation;
}

TEST(RadioBudget, NoRadiosNoVehicles) {
  EXPECT_TRUE(CheckRadioBudget({}).ok);
  RadioPlan empty;
  const BudgetReport r = CheckRadioBudget({empty});
  EXPECT_TRUE(r.ok);
  EXPECT_NE(r.explanation.find("no vehicles; total 0 <= 450 ok"), std::string::npos) << r.explanation;
}

LinkCounters C(std::uint64_t attempts, std::uint64_t acked, std::uint64_t failures = 0) {
  LinkCounters c;
  c.attempts = attempts;
  c.acked = acked;
  c.send_failures = failures;
  return c;
}

TEST(LinkHealth, HealthyLinkHasNoWarnings) {
  EXPECT_TRUE(CheckLinkHealth("cf1", C(100, 100), C(200, 195), 0.002).empty());
}

TEST(LinkHealth, LowAckRateWarns) {
  const auto w = CheckLinkHealth("cf1", C(100, 100), C(200, 185), 0.002);
  ASSERT_EQ(w.size(), 1u);
  EXPECT_EQ(w[0], "cf1: ack rate 0.85 (85 of 100) < 0.9");
}

TEST(LinkHealth, HighLatencyWarns) {
  const auto w = CheckLinkHealth("cf1", C(0, 0), C(100, 100), 0.012);
  ASSERT_EQ(w.size(), 1u);
  EXPECT_EQ(w[0], "cf1: latency 12 ms > 10 ms");
  EXPECT_EQ(CheckLinkHealth("cf1", C(0, 0), C(100, 100), std::nan("")).size(), 1u);
}

TEST(LinkHealth, FailuresAndSilenceWarn) {
  auto w = CheckLinkHealth("cf1", C(0, 0, 0), C(100, 95, 2), 0.001);
  ASSERT_EQ(w.size(), 1u);
  EXPECT_NE(w[0].find("2 packets not delivered"), std::string::npos);
  w = CheckLinkHealth("cf1", C(100, 100), C(100, 100), 0.001);
  ASSERT_EQ(w.size(), 1u);
  EXPECT_NE(w[0].find("no transmissions"), std::string::npos);
}

TEST(LinkHealth, ThresholdsAreConfigurable) {
  LinkHealthLimits strict;
  strict.min_ack_rate = 0.99;
  strict.max_latency_s = 0.001;
  EXPECT_EQ(CheckLinkHealth("cf1", C(0, 0), C(100, 98), 0.002, strict).size(), 2u);
}

}  // namespace
}  // namespace sblimp::link
