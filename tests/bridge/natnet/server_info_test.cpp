// DecodeServerInfo on NAT_SERVERINFO laid out as docs/natnet.md sect. 3 gives it:
// [0..255] name, [256..259] app version, [260..263] NatNet version, then
// (3.0+) u64 clock, u16 data port, u8 multicast, u8[4] group: 279 bytes.
#include <gtest/gtest.h>

#include <cstdint>
#include <string>
#include <vector>

#include "natnet_writer.h"
#include "sblimp/natnet/decoder.h"
#include "test_frames.h"

namespace sblimp::natnet {
namespace {

using testing::WireServerInfo;
using testing::WriteServerInfo;

TEST(NatNetServerInfo, HandWrittenMotive31Reply) {
  const auto b = testing::LoadHexFrame("serverinfo_motive31.hex");
  ASSERT_EQ(b.size(), 4u + kServerInfoBytes);
  ServerInfo info;
  ASSERT_TRUE(DecodeServerInfo(b.data(), b.size(), &info));
  EXPECT_STREQ(info.application_name.data(), "Motive");
  EXPECT_EQ(info.application_version, (Version{3, 1, 0, 0}));
  EXPECT_EQ(info.natnet_version, (Version{4, 1, 0, 0}));
  EXPECT_EQ(LayoutFor(info.natnet_version), FrameLayout::kV41);
  ASSERT_TRUE(info.has_connection_info);
  EXPECT_EQ(info.clock_frequency_hz, 10'000'000u);
  EXPECT_EQ(info.data_port, kDataPort);
  EXPECT_TRUE(info.multicast);
  EXPECT_EQ(info.multicast_group, (std::array<std::uint8_t, 4>{239, 255, 42, 99}));
}

TEST(NatNetServerInfo, WriterMatchesTheHandWrittenReply) {
  EXPECT_EQ(WriteServerInfo(WireServerInfo()), testing::LoadHexFrame("serverinfo_motive31.hex"));
}

TEST(NatNetServerInfo, VersionIsReadAtPayloadOffset260NotAfterAStructPad) {
  // docs/natnet.md sect. 3 pitfall: overlaying the sample's sPacket on LP64 Linux
  // moves the payload to offset 8 and reads the clock as the version.
  WireServerInfo w;
  w.natnet_version = {3, 0, 1, 2};
  w.clock_hz = 0x0102030405060708u;
  const auto b = WriteServerInfo(w);
  ServerInfo info;
  ASSERT_TRUE(DecodeServerInfo(b.data(), b.size(), &info));
  EXPECT_EQ(info.natnet_version, (Version{3, 0, 1, 2}));
  EXPECT_EQ(info.clock_frequency_hz, 0x0102030405060708u);
}

TEST(NatNetServerInfo, LegacyServerWithoutTheTail) {
  WireServerInfo w;
  w.natnet_version = {2, 10, 0, 0};
  w.connection_info = false;
  const auto b = WriteServerInfo(w);
  ASSERT_EQ(b.size(), 4u + kServerInfoLegacyBytes);
  ServerInfo info;
  ASSERT_TRUE(DecodeServerInfo(b.data(), b.size(), &info));
  EXPECT_EQ(info.natnet_version, (Version{2, 10, 0, 0}));
  EXPECT_FALSE(info.has_connection_info);
  EXPECT_EQ(LayoutFor(info.natnet_version), FrameLayout::kUnsupported);
}

TEST(NatNetServerInfo, NatNet3ServerMissingTheTailIsTruncated) {
  WireServerInfo w;
  w.natnet_version = {3, 0, 0, 0};
  w.connection_info = false;
  const auto b = WriteServerInfo(w);
  ServerInfo info;
  const DecodeStatus s = DecodeServerInfo(b.data(), b.size(), &info);
  EXPECT_EQ(s.error(), DecodeError::kTruncated);
  EXPECT_STREQ(s.field(), "connection_info");
  EXPECT_EQ(s.offset(), 4u + kServerInfoLegacyBytes);
}

TEST(NatNetServerInfo, CutAtEveryLengthIsRefused) {
  const auto full = WriteServerInfo(WireServerInfo());
  ServerInfo info;
  for (std::size_t len = 0; len < full.size(); ++len) {
    std::vector<std::uint8_t> cut(full.begin(), full.begin() + static_cast<std::ptrdiff_t>(len));
    EXPECT_FALSE(DecodeServerInfo(cut.data(), cut.size(), &info)) << len;  // header says 279
    if (len >= 4) {
      testing::FixHeaderCount(&cut);
      EXPECT_EQ(DecodeServerInfo(cut.data(), cut.size(), &info).error(), DecodeError::kTruncated)
          << len;
    }
  }
}

TEST(NatNetServerInfo, NameWithoutNulIsRefused) {
  WireServerInfo w;
  w.application = std::string(256, 'M');
  const auto b = WriteServerInfo(w);
  ServerInfo info;
  const DecodeStatus s = DecodeServerInfo(b.data(), b.size(), &info);
  EXPECT_EQ(s.error(), DecodeError::kBadString);
  EXPECT_STREQ(s.field(), "application_name");
  w.application = std::string(255, 'M');
  const auto ok = WriteServerInfo(w);
  ASSERT_TRUE(DecodeServerInfo(ok.data(), ok.size(), &info));
  EXPECT_EQ(std::string(info.application_name.data()), std::string(255, 'M'));
}

TEST(NatNetServerInfo, MulticastFlagMustBeZeroOrOne) {
  WireServerInfo w;
  w.multicast = 2;
  const auto b = WriteServerInfo(w);
  ServerInfo info;
  const DecodeStatus s = DecodeServerInfo(b.data(), b.size(), &info);
  EXPECT_EQ(s.error(), DecodeError::kOutOfRange);
  EXPECT_STREQ(s.field(), "multicast");
  EXPECT_EQ(s.offset(), 4u + 274u);
  w.multicast = 0;
  const auto unicast = WriteServerInfo(w);
  ASSERT_TRUE(DecodeServerInfo(unicast.data(), unicast.size(), &info));
  EXPECT_FALSE(info.multicast);
}

TEST(NatNetServerInfo, LongerPayloadFromALaterServerIsAccepted) {
  auto b = WriteServerInfo(WireServerInfo());
  b.insert(b.end(), {1, 2, 3, 4, 5});
  testing::FixHeaderCount(&b);
  ServerInfo info;
  ASSERT_TRUE(DecodeServerInfo(b.data(), b.size(), &info));
  EXPECT_EQ(info.data_port, kDataPort);
}

TEST(NatNetServerInfo, OtherMessageIsRefused) {
  auto b = WriteServerInfo(WireServerInfo());
  b[0] = 7;
  ServerInfo info;
  const DecodeStatus s = DecodeServerInfo(b.data(), b.size(), &info);
  EXPECT_EQ(s.error(), DecodeError::kWrongMessage);
  EXPECT_EQ(s.value(), 7);
}

TEST(NatNetServerInfo, ZeroClockDecodesButGivesNoLatency) {
  WireServerInfo w;
  w.clock_hz = 0;
  const auto b = WriteServerInfo(w);
  ServerInfo info;
  ASSERT_TRUE(DecodeServerInfo(b.data(), b.size(), &info));
  Frame f;
  f.data_received_ticks = 1;
  f.transmit_ticks = 2;
  EXPECT_FALSE(ComputeLatency(f, info.clock_frequency_hz));
}

}  // namespace
}  // namespace sblimp::natnet
