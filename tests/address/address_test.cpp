// Link URIs: cflib's forms parse to their parts; every malformed part is named.
#include "sblimp/address/address.h"

#include <gtest/gtest.h>

namespace sblimp::address {
namespace {

TEST(LinkUri, RadioUriParsesItsParts) {
  const auto r = ParseUri("radio://0/80/2M/E7E7E7E701");
  ASSERT_TRUE(r.ok) << r.error;
  const auto& u = std::get<RadioUri>(r.uri);
  EXPECT_EQ(u.dongle, 0);
  EXPECT_EQ(u.channel, 80);
  EXPECT_EQ(u.rate, DataRate::k2M);
  EXPECT_EQ(u.address, (std::array<std::uint8_t, 5>{0xE7, 0xE7, 0xE7, 0xE7, 0x01}));
  EXPECT_EQ(ToString(r.uri), "radio://0/80/2M/E7E7E7E701");
}

TEST(LinkUri, RadioAddressDefaultsAndRates) {
  const auto r = ParseUri("radio://1/125/250K");
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_EQ(std::get<RadioUri>(r.uri).address[4], 0xE7);
  EXPECT_EQ(std::get<RadioUri>(r.uri).rate, DataRate::k250K);
  EXPECT_TRUE(ParseUri("radio://0/0/1M/0123456789").ok);
}

TEST(LinkUri, UdpUriParsesHostAndPort) {
  const auto r = ParseUri("udp://127.0.0.1:19850");
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_EQ(std::get<UdpUri>(r.uri).host, "127.0.0.1");
  EXPECT_EQ(std::get<UdpUri>(r.uri).port, 19850);
  EXPECT_EQ(ToString(r.uri), "udp://127.0.0.1:19850");
}

TEST(LinkUri, EachMalformedPartIsNamed) {
  const struct {
    const char* uri;
    const char* expect;
  } cases[] = {
      {"usb://0", "must start with"},
      {"radio://0/80", "expected radio://"},
      {"radio://16/80/2M", "dongle"},
      {"radio://0/126/2M", "channel"},
      {"radio://0/-1/2M", "channel"},
      {"radio://0/80/3M", "data rate"},
      {"radio://0/80/2M/E7E7E7E7", "address"},
      {"radio://0/80/2M/E7E7E7E7XY", "address"},
      {"radio://0/80/2M/E7E7E7E701/9", "expected radio://"},
      {"udp://127.0.0.1", "expected udp://"},
      {"udp://:19850", "expected udp://"},
      {"udp://127.0.0.1:0", "port"},
      {"udp://127.0.0.1:70000", "port"},
      {"udp://127.0.0.1:19x50", "port"},
  };
  for (const auto& c : cases) {
    const auto r = ParseUri(c.uri);
    EXPECT_FALSE(r.ok) << c.uri;
    EXPECT_NE(r.error.find(c.expect), std::string::npos) << c.uri << ": " << r.error;
  }
}

}  // namespace
}  // namespace sblimp::address
