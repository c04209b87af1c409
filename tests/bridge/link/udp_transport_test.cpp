// CRTP over UDP on loopback, against a plain socket playing the simulated
// Crazyflie: packets go out byte for byte, replies come back, malformed or
// foreign datagrams are counted and dropped.
#include "sblimp/link/udp_transport.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <vector>

namespace sblimp::link {
namespace {

// A UDP socket on 127.0.0.1 with an ephemeral port.
struct Peer {
  Peer() {
    fd = ::socket(AF_INET, SOCK_DGRAM, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    EXPECT_EQ(::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
    socklen_t len = sizeof a;
    ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len);
    port = ntohs(a.sin_port);
    timeval tv{2, 0};
    ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
  }
  ~Peer() { ::close(fd); }
  // Receives one datagram; remembers who sent it.
  std::vector<std::uint8_t> Receive() {
    std::uint8_t buf[64];
    socklen_t len = sizeof last_sender;
    const ssize_t n =
        ::recvfrom(fd, buf, sizeof buf, 0, reinterpret_cast<sockaddr*>(&last_sender), &len);
    return n > 0 ? std::vector<std::uint8_t>(buf, buf + n) : std::vector<std::uint8_t>{};
  }
  void SendTo(const sockaddr_in& to, const std::vector<std::uint8_t>& bytes) {
    ::sendto(fd, bytes.data(), bytes.size(), 0, reinterpret_cast<const sockaddr*>(&to), sizeof to);
  }
  int fd = -1;
  std::uint16_t port = 0;
  sockaddr_in last_sender{};
};

UdpUri Loopback(std::uint16_t port) { return UdpUri{"127.0.0.1", port}; }

TEST(UdpTransport, SendsOnePacketPerDatagramHeaderFirst) {
  Peer cf;
  UdpTransport link(Loopback(cf.port));
  ASSERT_TRUE(link.ok()) << link.error();
  // velocity_world(0.1, -0.2, 0.05, 10): docs/crtp.md's example bytes.
  const std::vector<std::uint8_t> payload = {0x08, 0xcd, 0xcc, 0xcc, 0x3d, 0xcd, 0xcc, 0x4c, 0xbe,
                                             0xcd, 0xcc, 0x4c, 0x3d, 0x00, 0x00, 0x20, 0x41};
  const auto packet = crtp::Packet::FromParts(0x7C, payload.data(), payload.size());
  ASSERT_TRUE(packet);
  ASSERT_EQ(link.Send(packet.value()), UdpTransport::Outcome::kOk);
  std::vector<std::uint8_t> expected = {0x7C};
  expected.insert(expected.end(), payload.begin(), payload.end());
  EXPECT_EQ(cf.Receive(), expected);
  EXPECT_EQ(link.sent(), 1u);
}

TEST(UdpTransport, ReceivesTheReplyAndDropsWhatIsNotAPacket) {
  Peer cf;
  UdpTransport link(Loopback(cf.port));
  ASSERT_TRUE(link.ok());
  ASSERT_EQ(link.Send(crtp::Packet(0xFF)), UdpTransport::Outcome::kOk);  // a null packet
  ASSERT_EQ(cf.Receive(), std::vector<std::uint8_t>{0xFF});
  const sockaddr_in bridge = cf.last_sender;
  cf.SendTo(bridge, {});                                   // empty: not a packet
  cf.SendTo(bridge, std::vector<std::uint8_t>(40, 0x11));  // longer than 31 bytes
  Peer stranger;                                           // right shape, wrong sender
  stranger.SendTo(bridge, {0x50, 0x01});
  cf.SendTo(bridge, {0x50, 0x02, 0x2a});                   // a log TOC reply
  crtp::Packet got;
  ASSERT_EQ(link.Receive(&got, 2000), UdpTransport::Outcome::kOk);
  EXPECT_EQ(got.header(), 0x50);
  ASSERT_EQ(got.size(), 2u);
  EXPECT_EQ(got[0], 0x02);
  EXPECT_EQ(got[1], 0x2a);
  EXPECT_EQ(link.received(), 1u);
  EXPECT_EQ(link.rejected(), 3u);
}

// No acks over UDP: a datagram sent is not a datagram delivered. What it can
// count is the null packets CrazySim's plugin echoes.
TEST(UdpTransport, CountsNoAcksButTheEchoesOfNullPackets) {
  Peer cf;
  UdpTransport link(Loopback(cf.port));
  ASSERT_TRUE(link.ok());
  for (int i = 0; i < 4; ++i) {
    ASSERT_EQ(link.Send(crtp::Packet(0xFF)), UdpTransport::Outcome::kOk);
    ASSERT_EQ(cf.Receive(), std::vector<std::uint8_t>{0xFF});
  }
  const std::vector<std::uint8_t> setpoint = {0x7C, 0x00};
  ASSERT_EQ(link.Send(crtp::Packet::FromBytes(setpoint.data(), setpoint.size()).value()),
            UdpTransport::Outcome::kOk);
  const sockaddr_in bridge = cf.last_sender;
  cf.SendTo(bridge, {0xFF});  // three of the four nulls echoed
  cf.SendTo(bridge, {0xFF});
  cf.SendTo(bridge, {0xFF});
  cf.SendTo(bridge, {0xD1, 0x00, 0x07, 0x00, 0x00, 0x00});  // then a real reply
  crtp::Packet got;
  ASSERT_EQ(link.Receive(&got, 2000), UdpTransport::Outcome::kOk);
  EXPECT_EQ(got.header(), 0xD1);  // the echoes are counted, not returned
  const LinkCounters c = link.counters();
  EXPECT_FALSE(c.has_acks);
  EXPECT_EQ(c.packets_sent, 5u);
  EXPECT_EQ(c.acked, 0u);
  EXPECT_EQ(c.echo_requests, 4u);
  EXPECT_EQ(c.echo_replies, 3u);
  EXPECT_GE(c.echo_rtt_s, 0.0);
  EXPECT_LT(c.echo_rtt_s, 30.0);
  EXPECT_EQ(c.packets_received, 1u);
}

TEST(UdpTransport, TimesOutWhenNothingArrives) {
  Peer cf;
  UdpTransport link(Loopback(cf.port));
  crtp::Packet got;
  EXPECT_EQ(link.Receive(&got, 30), UdpTransport::Outcome::kTimeout);
  EXPECT_EQ(link.Receive(&got, 0), UdpTransport::Outcome::kTimeout);
}

TEST(UdpTransport, AnUnknownHostIsAClearError) {
  UdpTransport link(UdpUri{"no-such-host.invalid", 19850});
  EXPECT_FALSE(link.ok());
  EXPECT_NE(link.error().find("no-such-host.invalid"), std::string::npos) << link.error();
  EXPECT_EQ(link.Send(crtp::Packet(0xFF)), UdpTransport::Outcome::kError);
}

}  // namespace
}  // namespace sblimp::link
