// The connection's rooms on their own (bridge/connection/src/*.h): each is
// handed what the Connection would hand it, and nothing sends anything.
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <variant>

#include "link_quality.h"
#include "log_blocks.h"
#include "param_writer.h"
#include "sblimp/crtp/quantize.h"
#include "toc_fetcher.h"

namespace sblimp::connection::detail {
namespace {

constexpr auto kFloat = static_cast<std::uint8_t>(crtp::LogType::kFloat);

crtp::Name N(const char* s) {
  crtp::Name n;
  EXPECT_TRUE(crtp::Name::Make(s, &n)) << s;
  return n;
}

// A log TOC with the imu block's six floats at ids 10..15, nothing else.
Toc ImuToc() {
  Toc toc;
  toc.crc = 0x1234;
  const char* names[] = {"x", "y", "z"};
  std::uint16_t id = 10;
  for (const char* group : {"acc", "gyro"})
    for (const char* n : names) toc.items.push_back(TocItem{id++, kFloat, group, n});
  return toc;
}

crtp::LogData Record(std::uint8_t block_id, std::uint32_t tick, int floats) {
  crtp::LogData d;
  d.block_id = block_id;
  d.timestamp_ms = tick;
  for (int i = 0; i < floats; ++i) {
    const float v = static_cast<float>(i + 1);
    std::uint8_t b[4];
    std::memcpy(b, &v, 4);
    for (std::uint8_t x : b) (void)d.values.push_back(x);
  }
  return d;
}

TEST(LogBlocks, OnlyTheBlocksWhoseVariablesAreInTheTocAreCreated) {
  ConnectionOptions o;
  LogBlocks blocks(o);
  std::vector<std::string> warnings;
  const auto create = blocks.NextCreate(ImuToc(), &warnings);
  ASSERT_TRUE(create.has_value());
  EXPECT_EQ(create->block_id, 1);  // imu
  ASSERT_EQ(create->entries.size(), 6u);
  EXPECT_EQ(create->entries[0].var_id, 10);
  EXPECT_EQ(create->entries[5].var_id, 15);
  blocks.CurrentStarted();
  // position, quaternion and battery are not in this TOC: skipped, saying why.
  EXPECT_FALSE(blocks.NextCreate(ImuToc(), &warnings).has_value());
  EXPECT_EQ(warnings.size(), 3u);
  EXPECT_EQ(blocks.active_count(), 1);
  EXPECT_EQ(blocks.status()[3].reason, "not in the log TOC: pm.vbat");
}

TEST(LogBlocks, RecordsDecodeIntoSamplesWithUnwrappedTicks) {
  ConnectionOptions o;
  LogBlocks blocks(o);
  std::vector<ImuSample> got;
  blocks.set_imu_callback([&](const ImuSample& s) { got.push_back(s); });
  std::vector<std::string> warnings;
  EXPECT_EQ(blocks.OnLogData(Record(1, 5, 6), 1), LogBlocks::RecordOutcome::kNotOurs);
  ASSERT_TRUE(blocks.NextCreate(ImuToc(), &warnings).has_value());
  blocks.CurrentStarted();
  EXPECT_EQ(blocks.OnLogData(Record(1, 5, 5), 2), LogBlocks::RecordOutcome::kBadLength);
  EXPECT_EQ(blocks.OnLogData(Record(1, 0xFFFFFE, 6), 3), LogBlocks::RecordOutcome::kDecoded);
  EXPECT_EQ(blocks.OnLogData(Record(1, 3, 6), 4), LogBlocks::RecordOutcome::kDecoded);
  ASSERT_EQ(got.size(), 2u);
  EXPECT_EQ(got[1].firmware_ms - got[0].firmware_ms, 5);  // across the 24-bit wrap
  EXPECT_FLOAT_EQ(got[0].accel_g[0], 1.0f);
  EXPECT_FLOAT_EQ(got[0].gyro_dps[2], 6.0f);
  EXPECT_EQ(got[1].host_ns, 4);
  EXPECT_EQ(blocks.last_record_ns(), 4);
  EXPECT_EQ(blocks.records_decoded(), 2u);
  blocks.OnLinkLost();
  EXPECT_EQ(blocks.active_count(), 0);
  EXPECT_EQ(blocks.status()[0].reason, "link lost");
}

TEST(TocFetcher, DownloadsInOrderIgnoresADuplicateAndThenComesFromTheCache) {
  const auto dir = std::filesystem::temp_directory_path() / "sblimp_rooms_test_toc";
  std::filesystem::remove_all(dir);
  const TocCache cache(dir.string());
  std::vector<std::string> warnings;
  crtp::Message next;
  TocFetcher first(TocKind::kLog, cache);
  ASSERT_FALSE(first.OnInfo(2, 0xABCD, &warnings, &next));
  EXPECT_EQ(std::get<crtp::LogTocItemRequest>(next).index, 0);
  EXPECT_EQ(first.OnItem(0, kFloat, N("acc"), N("x"), &warnings, &next),
            TocFetcher::ItemOutcome::kNext);
  EXPECT_EQ(std::get<crtp::LogTocItemRequest>(next).index, 1);
  EXPECT_EQ(first.OnItem(0, kFloat, N("acc"), N("x"), &warnings, &next),
            TocFetcher::ItemOutcome::kIgnored);
  EXPECT_EQ(first.OnItem(1, kFloat, N("acc"), N("y"), &warnings, &next),
            TocFetcher::ItemOutcome::kDone);
  EXPECT_TRUE(first.status().known);
  EXPECT_EQ(first.status().items_requested, 2u);
  EXPECT_TRUE(warnings.empty());

  TocFetcher second(TocKind::kLog, cache);
  EXPECT_TRUE(second.OnInfo(2, 0xABCD, &warnings, &next));
  EXPECT_TRUE(second.status().from_cache);
  EXPECT_EQ(second.status().items_requested, 0u);
  ASSERT_NE(second.toc().Find("acc.y"), nullptr);
  EXPECT_EQ(second.toc().Find("acc.y")->id, 1);
  std::filesystem::remove_all(dir);
}

TEST(ParamWriter, WritesByTocIdAndTypeAndWarnsForWhatItCannotWrite) {
  Toc toc;
  toc.items.push_back(TocItem{7, static_cast<std::uint8_t>(crtp::ParamType::kUint8), "stabilizer",
                              "controller"});
  toc.items.push_back(TocItem{8, static_cast<std::uint8_t>(crtp::ParamType::kFloat) |
                                     crtp::kParamReadOnly,
                              "pm", "lowVoltage"});
  ConnectionOptions o;
  o.controller = 2;
  o.param_writes = {{"pm.lowVoltage", 3.0}, {"no.such", 1.0}};
  ParamWriter writer;
  std::vector<std::string> warnings;
  writer.Plan(toc, o, &warnings);
  ASSERT_EQ(warnings.size(), 2u);
  EXPECT_EQ(warnings[0], "param pm.lowVoltage is read-only; not written");
  EXPECT_EQ(warnings[1], "param no.such is not in the param TOC; not written");
  const auto w = writer.Current();
  ASSERT_TRUE(w.has_value());
  EXPECT_EQ(w->id, 7);
  EXPECT_EQ(w->value, crtp::MakeParamInt(crtp::ParamType::kUint8, 2).value());
  EXPECT_FALSE(writer.OnReply(crtp::ParamWriteReply{8, w->value}, &warnings));  // not ours
  EXPECT_TRUE(writer.OnReply(crtp::ParamWriteReply{7, w->value}, &warnings));
  EXPECT_FALSE(writer.Current().has_value());
  EXPECT_EQ(warnings.size(), 2u);
}

TEST(LinkQualityMeter, RadioAckRateOverAFullSecondAndEchoProbesOnlyWithoutAcks) {
  constexpr std::int64_t kMs = 1000000;
  LinkQualityMeter radio;
  radio.Reset(true);
  link::LinkCounters c;
  radio.Update(c, 0);
  EXPECT_EQ(radio.quality().ack_rate, -1);
  c.packets_sent = 100;
  c.attempts = 110;
  c.acked = 99;
  radio.Update(c, 999 * kMs);  // under a second: no rate yet
  EXPECT_EQ(radio.quality().ack_rate, -1);
  EXPECT_EQ(radio.quality().retries, 10u);
  radio.Update(c, 1000 * kMs);
  EXPECT_EQ(radio.quality().ack_source, AckSource::kRadioAcks);
  EXPECT_DOUBLE_EQ(radio.quality().ack_rate, 0.9);
  EXPECT_DOUBLE_EQ(radio.quality().tx_packets_per_s, 100.0);
  EXPECT_FALSE(radio.EchoProbeDue(5000 * kMs));

  LinkQualityMeter udp;
  udp.Reset(false);
  udp.NullSent(0);
  EXPECT_FALSE(udp.EchoProbeDue(499 * kMs));
  EXPECT_TRUE(udp.EchoProbeDue(500 * kMs));
  link::LinkCounters u;
  u.has_acks = false;
  udp.Update(u, 0);
  u.echo_requests = 2;  // a peer that never echoes: unknown, not 0 and not 1
  udp.Update(u, 1000 * kMs);
  EXPECT_EQ(udp.quality().ack_source, AckSource::kNone);
  EXPECT_EQ(udp.quality().ack_rate, -1);
}

}  // namespace
}  // namespace sblimp::connection::detail
