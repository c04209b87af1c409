// UdpReceiver on loopback: a frame sent to 127.0.0.1 (unicast) arrives
// whole and decodes; the command socket sends NAT_CONNECT ("Ping") and
// NAT_KEEPALIVE to the server and receives its NAT_SERVERINFO; a timeout
// returns 0; bad options are refused by name.
#include "sblimp/natnet/receiver.h"

#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <ctime>
#include <memory>
#include <stdexcept>
#include <vector>

#include "natnet_writer.h"
#include "sblimp/natnet/decoder.h"

namespace sblimp::natnet {
namespace {

// A plain loopback UDP socket standing in for Motive.
class FakeServer {
 public:
  FakeServer() {
    fd_ = socket(AF_INET, SOCK_DGRAM, 0);
    sockaddr_in a = Loopback(0);
    EXPECT_EQ(bind(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
    socklen_t len = sizeof a;
    getsockname(fd_, reinterpret_cast<sockaddr*>(&a), &len);
    port_ = ntohs(a.sin_port);
    timeval tv{2, 0};
    setsockopt(fd_, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
  }
  ~FakeServer() { close(fd_); }
  static sockaddr_in Loopback(std::uint16_t port) {
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    a.sin_port = htons(port);
    return a;
  }
  void SendTo(std::uint16_t port, const std::vector<std::uint8_t>& bytes) {
    sockaddr_in to = Loopback(port);
    ASSERT_EQ(
        sendto(fd_, bytes.data(), bytes.size(), 0, reinterpret_cast<sockaddr*>(&to), sizeof to),
        static_cast<ssize_t>(bytes.size()));
  }
  // One datagram and its sender's port (0 on timeout).
  std::vector<std::uint8_t> Receive(std::uint16_t* from_port) {
    std::vector<std::uint8_t> buf(2048);
    sockaddr_in from{};
    socklen_t len = sizeof from;
    const ssize_t n =
        recvfrom(fd_, buf.data(), buf.size(), 0, reinterpret_cast<sockaddr*>(&from), &len);
    buf.resize(n > 0 ? static_cast<std::size_t>(n) : 0);
    *from_port = n > 0 ? ntohs(from.sin_port) : 0;
    return buf;
  }
  std::uint16_t port() const { return port_; }

 private:
  int fd_ = -1;
  std::uint16_t port_ = 0;
};

ReceiverOptions UnicastOnLoopback() {
  ReceiverOptions o;
  o.local_ip = "127.0.0.1";
  o.multicast_group = "";
  o.data_port = 0;  // ephemeral: tests run in parallel
  return o;
}

int ReceiveWithin(UdpReceiver* r, std::vector<std::uint8_t>* buf, DatagramInfo* info) {
  for (int i = 0; i < 40; ++i) {
    const int got = r->Receive(50, buf->data(), buf->size(), info);
    if (got != 0) return got;
  }
  return 0;
}

TEST(NatNetReceiver, UnicastFrameOnLoopbackDecodes) {
  UdpReceiver receiver(UnicastOnLoopback());
  ASSERT_NE(receiver.data_port(), 0);
  EXPECT_FALSE(receiver.multicast());
  EXPECT_FALSE(receiver.has_command_socket());
  testing::WireFrame wire;
  wire.frame_number = 5;
  testing::WireRigidBody body;
  body.id = 3;
  body.x = 1.5f;
  wire.rigid_bodies = {body};
  const testing::Written w = testing::WriteFrame(wire, false);
  FakeServer server;
  timespec before{};
  clock_gettime(CLOCK_REALTIME, &before);
  server.SendTo(receiver.data_port(), w.bytes);

  std::vector<std::uint8_t> buf(kMaxDatagramBytes);
  DatagramInfo info;
  ASSERT_EQ(ReceiveWithin(&receiver, &buf, &info), 1);
  EXPECT_EQ(info.size, w.bytes.size());
  EXPECT_EQ(info.socket, SocketKind::kData);
  EXPECT_FALSE(info.truncated);
  // Stamped by the kernel on arrival, on the host's CLOCK_REALTIME.
  const std::int64_t before_ns =
      static_cast<std::int64_t>(before.tv_sec) * 1'000'000'000 + before.tv_nsec;
  EXPECT_GE(info.receipt_realtime_ns, before_ns);
  EXPECT_LT(info.receipt_realtime_ns, before_ns + 2'000'000'000);
  EXPECT_EQ(FormatAddress(info.from_ipv4, info.from_port),
            "127.0.0.1:" + std::to_string(server.port()));
  auto frame = std::make_unique<Frame>();
  const DecodeStatus s = DecodeFrame(buf.data(), info.size, Version{3, 0, 0, 0}, frame.get());
  ASSERT_TRUE(s.ok()) << Describe(s);
  EXPECT_EQ(frame->frame_number, 5);
  ASSERT_EQ(frame->rigid_body_count, 1u);
  EXPECT_EQ(frame->rigid_bodies[0].p_M_m[0], 1.5f);
}

TEST(NatNetReceiver, JoinsTheMulticastGroupOnLoopback) {
  ReceiverOptions o;
  o.local_ip = "127.0.0.1";  // join on lo: no network needed
  o.data_port = 0;
  std::unique_ptr<UdpReceiver> receiver;
  try {
    receiver = std::make_unique<UdpReceiver>(o);
  } catch (const std::runtime_error& e) {
    GTEST_SKIP() << "this host refuses a multicast join on lo: " << e.what();
  }
  EXPECT_TRUE(receiver->multicast());
  const int fd = socket(AF_INET, SOCK_DGRAM, 0);
  in_addr lo{};
  lo.s_addr = htonl(INADDR_LOOPBACK);
  ASSERT_EQ(setsockopt(fd, IPPROTO_IP, IP_MULTICAST_IF, &lo, sizeof lo), 0);
  sockaddr_in group{};
  group.sin_family = AF_INET;
  inet_pton(AF_INET, kMulticastGroup, &group.sin_addr);
  group.sin_port = htons(receiver->data_port());
  const std::uint8_t datagram[] = {10, 0, 0, 0};
  ASSERT_EQ(sendto(fd, datagram, sizeof datagram, 0, reinterpret_cast<sockaddr*>(&group),
                   sizeof group),
            4);
  close(fd);
  std::vector<std::uint8_t> buf(64);
  DatagramInfo info;
  ASSERT_EQ(ReceiveWithin(receiver.get(), &buf, &info), 1);
  EXPECT_EQ(info.size, 4u);
  EXPECT_EQ(buf[0], 10);
}

TEST(NatNetReceiver, ConnectsToTheServerAndGetsItsServerInfo) {
  FakeServer server;
  ReceiverOptions o = UnicastOnLoopback();
  o.server_ip = "127.0.0.1";
  o.command_port = server.port();
  UdpReceiver receiver(o);
  ASSERT_TRUE(receiver.has_command_socket());

  ASSERT_TRUE(receiver.SendConnect());
  std::uint16_t client_port = 0;
  const std::vector<std::uint8_t> connect = server.Receive(&client_port);
  // NAT_CONNECT, count 5, "Ping\0".
  EXPECT_EQ(connect, (std::vector<std::uint8_t>{0, 0, 5, 0, 'P', 'i', 'n', 'g', 0}));
  ASSERT_NE(client_port, 0);

  server.SendTo(client_port, testing::WriteServerInfo(testing::WireServerInfo{}));
  std::vector<std::uint8_t> buf(kMaxDatagramBytes);
  DatagramInfo info;
  ASSERT_EQ(ReceiveWithin(&receiver, &buf, &info), 1);
  EXPECT_EQ(info.socket, SocketKind::kCommand);
  ServerInfo si;
  ASSERT_TRUE(DecodeServerInfo(buf.data(), info.size, &si).ok());
  EXPECT_EQ(si.natnet_version, (Version{4, 1, 0, 0}));

  ASSERT_TRUE(receiver.SendKeepAlive());
  const std::vector<std::uint8_t> keepalive = server.Receive(&client_port);
  EXPECT_EQ(keepalive, (std::vector<std::uint8_t>{10, 0, 0, 0}));
}

TEST(NatNetReceiver, TimesOutWithNothingSent) {
  UdpReceiver receiver(UnicastOnLoopback());
  std::vector<std::uint8_t> buf(64);
  DatagramInfo info;
  EXPECT_EQ(receiver.Receive(10, buf.data(), buf.size(), &info), 0);
  EXPECT_FALSE(receiver.SendConnect());  // no server configured
}

TEST(NatNetReceiver, ReportsADatagramLargerThanTheBuffer) {
  UdpReceiver receiver(UnicastOnLoopback());
  FakeServer server;
  server.SendTo(receiver.data_port(), std::vector<std::uint8_t>(100, 7));
  std::vector<std::uint8_t> buf(16);
  DatagramInfo info;
  ASSERT_EQ(ReceiveWithin(&receiver, &buf, &info), 1);
  EXPECT_TRUE(info.truncated);
  EXPECT_EQ(info.size, 16u);
}

TEST(NatNetReceiver, RefusesBadOptions) {
  ReceiverOptions o = UnicastOnLoopback();
  o.local_ip = "localhost";
  EXPECT_THROW(o.Validate(), std::invalid_argument);
  o = UnicastOnLoopback();
  o.multicast_group = "10.0.0.1";  // not multicast
  EXPECT_THROW(o.Validate(), std::invalid_argument);
  o = UnicastOnLoopback();
  o.server_ip = "1.2.3";
  EXPECT_THROW(o.Validate(), std::invalid_argument);
  o = UnicastOnLoopback();
  o.receive_buffer_bytes = 10;
  EXPECT_THROW(o.Validate(), std::invalid_argument);
  ReceiverOptions defaults;
  EXPECT_NO_THROW(defaults.Validate());
  EXPECT_EQ(defaults.multicast_group, "239.255.42.99");
  EXPECT_EQ(defaults.data_port, 1511);
  EXPECT_EQ(defaults.command_port, 1510);
}

}  // namespace
}  // namespace sblimp::natnet
