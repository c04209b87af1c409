// Crazyradio over a recording fake USB device: the cflib open sequence,
// setters that skip unchanged values, ack status decoding, broadcasts and
// the Crazyradio 2.0 limits.

#include "sblimp/link/crazyradio.h"

#include <gtest/gtest.h>

#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "fake_usb_device.h"
#include "sblimp/crtp/packet.h"
#include "sblimp/link/radio_link.h"
#include "sblimp/link/uri.h"

namespace sblimp::link {
namespace {

using testing::Bytes;
using testing::FakeCrazyflie;
using testing::FakeUsbDevice;
using testing::FakeUsbLog;

std::vector<std::string> ReadExpectation(const std::string& path) {
  std::ifstream in(path);
  EXPECT_TRUE(in.good()) << "cannot read " << path;
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#') continue;
    lines.push_back(line);
  }
  return lines;
}

// A line-by-line diff: "  same", "- expected only", "+ actual only" (LCS).
std::string Diff(const std::vector<std::string>& want, const std::vector<std::string>& got) {
  const std::size_t n = want.size(), m = got.size();
  std::vector<std::vector<std::size_t>> lcs(n + 1, std::vector<std::size_t>(m + 1, 0));
  for (std::size_t i = n; i-- > 0;) {
    for (std::size_t j = m; j-- > 0;) {
      lcs[i][j] = want[i] == got[j] ? lcs[i + 1][j + 1] + 1 : std::max(lcs[i + 1][j], lcs[i][j + 1]);
    }
  }
  std::ostringstream out;
  std::size_t i = 0, j = 0;
  while (i < n || j < m) {
    if (i < n && j < m && want[i] == got[j]) {
      out << "  " << want[i++] << "\n";
      ++j;
    } else if (j < m && (i == n || lcs[i][j + 1] >= lcs[i + 1][j])) {
      out << "+ " << got[j++] << "\n";
    } else {
      out << "- " << want[i++] << "\n";
    }
  }
  return out.str();
}

struct Rig {
  std::shared_ptr<FakeUsbLog> log = std::make_shared<FakeUsbLog>();
  std::shared_ptr<Crazyradio> radio;
  explicit Rig(std::uint16_t bcd = 0x9955) {
    radio = std::make_shared<Crazyradio>(std::make_unique<FakeUsbDevice>(log, bcd));
  }
};

RadioUri Uri(const std::string& text) {
  const UriResult r = ParseUri(text);
  EXPECT_TRUE(r.ok) << r.error;
  return std::get<RadioUri>(r.uri);
}

TEST(Crazyradio, OpenSequenceMatchesRecording) {
  Rig rig;
  ASSERT_TRUE(rig.radio->ok()) << rig.radio->error();
  FakeCrazyflie cf;
  rig.log->responder = [&cf](const Bytes& out) { return cf.Answer(out); };

  RadioLink link(rig.radio, Uri("radio://0/80/2M/E7E7E7E701"));
  ASSERT_TRUE(link.ok()) << link.error();
  EXPECT_EQ(link.Send(crtp::Packet::FromBytes(Bytes{0x7C, 0x00}.data(), 2).value()),
            LinkOutcome::kOk);
  cf.tx.push_back({0x00, 0x68, 0x69});  // console "hi", for the next ack
  crtp::Packet got;
  ASSERT_EQ(link.Receive(&got, 0), LinkOutcome::kOk);
  EXPECT_EQ(got.header(), 0x00);
  ASSERT_EQ(got.size(), 2u);
  EXPECT_EQ(got[0], 0x68);

  const auto want = ReadExpectation(SBLIMP_LINK_TEST_DATA "/crazyradio_open.expected");
  const auto& actual = rig.log->lines;
  EXPECT_EQ(want, actual) << "USB requests differ from crazyradio_open.expected "
                             "(- expected, + actual):\n"
                          << Diff(want, actual);
}

TEST(Crazyradio, OpenSequenceFailureIsReported) {
  auto log = std::make_shared<FakeUsbLog>();
  log->fail_control = true;
  Crazyradio radio(std::make_unique<FakeUsbDevice>(log));
  EXPECT_FALSE(radio.ok());
  EXPECT_NE(radio.error().find("open sequence failed"), std::string::npos) << radio.error();
  EXPECT_EQ(log->controls, 1u);  // stops at the first failed request
}

TEST(Crazyradio, NullDeviceIsAnError) {
  Crazyradio radio(nullptr);
  EXPECT_FALSE(radio.ok());
}

TEST(Crazyradio, SettersSkipUnchangedValues) {
  Rig rig;
  rig.log->Take();
  EXPECT_TRUE(rig.radio->SetChannel(2));  // already 2 from the open sequence
  EXPECT_TRUE(rig.radio->SetDataRate(DataRate::k2M));
  EXPECT_TRUE(rig.radio->SetAddress({0xE7, 0xE7, 0xE7, 0xE7, 0xE7}));
  EXPECT_TRUE(rig.radio->SetAckEnable(true));
  EXPECT_TRUE(rig.log->lines.empty());
  EXPECT_TRUE(rig.radio->SetChannel(80));
  EXPECT_TRUE(rig.radio->SetChannel(80));
  EXPECT_EQ(rig.log->Take(), (std::vector<std::string>{"ctrl 0x40 req=0x01 value=80 index=0 data="}));
}

TEST(Crazyradio, FailedRequestIsResentNextTime) {
  Rig rig;
  rig.log->fail_control = true;
  EXPECT_FALSE(rig.radio->SetChannel(80));
  rig.log->fail_control = false;
  rig.log->Take();
  EXPECT_TRUE(rig.radio->SetChannel(80));
  EXPECT_EQ(rig.log->Take().size(), 1u);
  EXPECT_NE(rig.radio->last_error().find("fake: control failed"), std::string::npos);
}

TEST(Crazyradio, AckStatusBitsAreDecoded) {
  Rig rig;
  // status 0x33: acked, power detector, 3 retries; payload 5C 01.
  rig.log->script = {{0x33, 0x5C, 0x01}, {0x00}};
  const std::uint8_t frame[] = {0xFF};
  RadioAck ack = rig.radio->SendPacket(frame, 1);
  ASSERT_TRUE(ack.transfer_ok);
  EXPECT_TRUE(ack.acked);
  EXPECT_TRUE(ack.power_detector);
  EXPECT_EQ(ack.retries, 3);
  ASSERT_EQ(ack.payload_size, 2u);
  EXPECT_EQ(ack.payload[0], 0x5C);
  // Status 0: no ack; cflib reports ARC (3) as the retry count.
  ack = rig.radio->SendPacket(frame, 1);
  ASSERT_TRUE(ack.transfer_ok);
  EXPECT_FALSE(ack.acked);
  EXPECT_EQ(ack.retries, 3);
  EXPECT_EQ(ack.payload_size, 0u);
}

TEST(Crazyradio, UsbTimeoutIsNotAnAck) {
  Rig rig;  // nothing scripted: bulk IN times out
  const std::uint8_t frame[] = {0xFF};
  const RadioAck ack = rig.radio->SendPacket(frame, 1);
  EXPECT_FALSE(ack.transfer_ok);
  EXPECT_FALSE(ack.acked);
  EXPECT_FALSE(rig.radio->last_error().empty());
}

TEST(Crazyradio, RejectsFramesOfBadLength) {
  Rig rig;
  rig.log->Take();
  const std::uint8_t frame[40] = {};
  EXPECT_FALSE(rig.radio->SendPacket(frame, 0).transfer_ok);
  EXPECT_FALSE(rig.radio->SendPacket(frame, 33).transfer_ok);
  EXPECT_TRUE(rig.log->lines.empty());
}

TEST(Crazyradio, BroadcastUsesBroadcastAddressWithoutAckAndRestores) {
  Rig rig;
  ASSERT_TRUE(rig.radio->SetAddress({0xE7, 0xE7, 0xE7, 0xE7, 0x01}));
  rig.log->Take();
  // Packed positions, port 6 ch 2: 6E then one item.
  const std::uint8_t frame[] = {0x6E, 0x01, 0x10, 0x00, 0x20, 0x00, 0x30, 0x00};
  ASSERT_TRUE(rig.radio->SendBroadcast(frame, sizeof frame));
  const std::vector<std::string> want{
      "ctrl 0x40 req=0x02 value=0 index=0 data=ffe7e7e7e7",
      "ctrl 0x40 req=0x10 value=0 index=0 data=",
      "bulk_out ep=0x01 6e01100020003000",  // no bulk IN: ack is off
      "ctrl 0x40 req=0x10 value=1 index=0 data=",
      "ctrl 0x40 req=0x02 value=0 index=0 data=e7e7e7e701",
  };
  EXPECT_EQ(rig.log->Take(), want);
  // Restored: a unicast packet to the same address needs no request.
  rig.log->script = {{0x01}};
  const std::uint8_t null_frame[] = {0xFF};
  ASSERT_TRUE(rig.radio->Exchange(RadioTarget{2, DataRate::k2M, {0xE7, 0xE7, 0xE7, 0xE7, 0x01}},
                                  null_frame, 1)
                  .acked);
  EXPECT_EQ(rig.log->CountPrefix("ctrl"), 0u);
}

TEST(Crazyradio, BroadcastOnTargetChannelAndUpTo64Bytes) {
  Rig rig;
  rig.log->Take();
  std::vector<std::uint8_t> two(64, 0x6E);  // two 32-byte packets in one OUT
  ASSERT_TRUE(rig.radio->SendBroadcast(RadioTarget{90, DataRate::k2M, {}}, two.data(), two.size()));
  const auto lines = rig.log->Take();
  ASSERT_FALSE(lines.empty());
  EXPECT_EQ(lines[0], "ctrl 0x40 req=0x01 value=90 index=0 data=");
  std::vector<std::uint8_t> too_long(65, 0x6E);
  EXPECT_FALSE(rig.radio->SendBroadcast(too_long.data(), too_long.size()));
}

TEST(Crazyradio, ModelFromBcdDevice) {
  EXPECT_EQ(ModelFromBcdDevice(0x9955), RadioModel::kCrazyradioPA);  // last official PA firmware
  EXPECT_EQ(ModelFromBcdDevice(0x0053), RadioModel::kCrazyradioPA);  // PA firmware 0.53
  EXPECT_EQ(ModelFromBcdDevice(0x0502), RadioModel::kCrazyradio2);   // Crazyradio 2.0 v5.2
  EXPECT_EQ(ModelFromBcdDevice(0x0302), RadioModel::kCrazyradio2);
}

TEST(Crazyradio, Crazyradio2RefusesWhatItCannotDo) {
  Rig rig(0x0504);
  ASSERT_TRUE(rig.radio->ok());
  EXPECT_EQ(rig.radio->model(), RadioModel::kCrazyradio2);
  const std::string no_250k = rig.radio->CheckUri(Uri("radio://0/80/250K"));
  EXPECT_NE(no_250k.find("Crazyradio 2.0"), std::string::npos) << no_250k;
  EXPECT_NE(no_250k.find("250K"), std::string::npos) << no_250k;
  const std::string no_120 = rig.radio->CheckUri(Uri("radio://0/120/2M"));
  EXPECT_NE(no_120.find("channel 120"), std::string::npos) << no_120;
  EXPECT_EQ(rig.radio->CheckUri(Uri("radio://0/100/1M")), "");
  rig.log->Take();
  EXPECT_FALSE(rig.radio->SetDataRate(DataRate::k250K));
  EXPECT_FALSE(rig.radio->SetChannel(101));
  EXPECT_TRUE(rig.log->lines.empty());
  RadioLink link(rig.radio, Uri("radio://0/110/2M"));
  EXPECT_FALSE(link.ok());
  EXPECT_NE(link.error().find("channel 110"), std::string::npos) << link.error();
}

TEST(Crazyradio, PaCarriesAllUriChannelsAndRates) {
  Rig rig(0x9955);
  EXPECT_EQ(rig.radio->CheckUri(Uri("radio://0/125/250K")), "");
}

}  // namespace
}  // namespace sblimp::link
