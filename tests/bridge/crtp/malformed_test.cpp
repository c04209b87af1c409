// Every class of malformed packet decodes to an error with its reason, and no
// input of any header and length is accepted unless it re-encodes to itself.

#include <gtest/gtest.h>

#include <algorithm>
#include <string>
#include <vector>

#include "crtp_test_util.h"
#include "sblimp/crtp/codec.h"

namespace sblimp::crtp {
namespace {

using testing::P;

constexpr Direction kUp = Direction::kToCrazyflie;
constexpr Direction kDown = Direction::kFromCrazyflie;

// Expects an error with `code` and a non-empty reason naming something.
void ExpectError(const Packet& p, Direction dir, ErrorCode code) {
  const auto r = Decode(p, dir);
  ASSERT_FALSE(r.ok()) << "decoded as " << KindName(*r);
  EXPECT_EQ(r.error().code, code) << ToString(r.error().code) << ": " << r.error().reason;
  EXPECT_GT(std::string(r.error().reason).size(), 5u);
}

TEST(Malformed, NoHeaderByte) {
  const auto r = Packet::FromBytes(nullptr, 0);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, ErrorCode::kEmpty);
}

TEST(Malformed, PayloadLongerThan30Bytes) {
  std::vector<std::uint8_t> raw(32, 0);
  raw[0] = 0x7C;
  const auto r = Packet::FromBytes(raw.data(), raw.size());
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, ErrorCode::kTooLong);
  EXPECT_TRUE(Packet::FromBytes(raw.data(), 31).ok());  // exactly 30 payload bytes fit
}

TEST(Malformed, Short) {
  ExpectError(P(0x7C, "08cdcccc3dcdcc4cbecdcc4c3d000020"), kUp, ErrorCode::kTooShort);  // 16 of 17
  ExpectError(P(0x7C, ""), kUp, ErrorCode::kTooShort);  // no type byte
  ExpectError(P(0x6C, "0000803f00000040"), kUp, ErrorCode::kTooShort);
  ExpectError(P(0x7C,
                "06"
                "000000000000000000000000000000000000000000000000000000"),
              kUp,
              ErrorCode::kTooShort);  // full_state 28 of 29
  ExpectError(P(0x8C, "07000000003f00000000000000"), kUp, ErrorCode::kTooShort);
  ExpectError(P(0x2D, "01"), kUp, ErrorCode::kTooShort);
  ExpectError(P(0x52, "030c0b"), kDown, ErrorCode::kTooShort);  // log data without full timestamp
}

TEST(Malformed, Long) {
  ExpectError(P(0x7C, "08cdcccc3dcdcc4cbecdcc4c3d0000204100"), kUp, ErrorCode::kTooLong);
  ExpectError(P(0x7C, "0000"), kUp, ErrorCode::kTooLong);  // stop with a trailing byte
  ExpectError(P(0x9D, "0300"), kUp, ErrorCode::kTooLong);
  ExpectError(P(0x3C, "00000040000080400000204110a400"), kUp, ErrorCode::kTooLong);
  ExpectError(P(0xDD, "0000"), kUp, ErrorCode::kTooLong);
}

TEST(Malformed, PackedItemsNotWhole) {
  ExpectError(P(0x6E,
                "01f40106ffe803"
                "02"),
              kUp, ErrorCode::kBadLength);              // 8 bytes
  ExpectError(P(0x6E, ""), kUp, ErrorCode::kTooShort);  // no items
  ExpectError(P(0x6D,
                "09"
                "03e8030cfefa00150100"),
              kUp, ErrorCode::kBadLength);  // 10-byte item
  ExpectError(P(0x6D, "09"), kUp, ErrorCode::kTooShort);
}

TEST(Malformed, UnknownPorts) {
  for (int port : {1, 10, 11, 12, 14}) {
    const auto h = static_cast<std::uint8_t>(port << 4 | 0x0C);
    ExpectError(P(h, "00"), kUp, ErrorCode::kUnknownPort);
    ExpectError(P(h, "00"), kDown, ErrorCode::kUnknownPort);
  }
}

TEST(Malformed, PortsWithNothingToDecode) {
  ExpectError(P(0x4C, "00"), kUp, ErrorCode::kUnsupportedPort);    // mem
  ExpectError(P(0x0C, "41"), kUp, ErrorCode::kUnsupportedPort);    // console uplink
  ExpectError(P(0x70, "00"), kDown, ErrorCode::kUnsupportedPort);  // generic commander downlink
  ExpectError(P(0x80, "0300"), kDown, ErrorCode::kUnsupportedPort);
  ExpectError(P(0x60, "00"), kDown, ErrorCode::kUnsupportedPort);  // localization downlink
}

TEST(Malformed, UnknownTypes) {
  for (const char* type : {"03", "04", "0c", "ff"}) {
    ExpectError(P(0x7C, type + std::string(32, '0')), kUp, ErrorCode::kUnknownType);
  }
  ExpectError(P(0x7D, "01fa000000"), kUp, ErrorCode::kUnknownType);  // meta type 1
  ExpectError(P(0x8C, "0b00"), kUp, ErrorCode::kUnknownType);        // spiral not decoded
  ExpectError(P(0x6D, "05"), kUp, ErrorCode::kUnknownType);
  ExpectError(P(0x9D, "09"), kUp, ErrorCode::kUnknownType);
  ExpectError(P(0x9C, "01"), kUp, ErrorCode::kUnknownType);    // single-bit query not decoded
  ExpectError(P(0x5C, "01"), kUp, ErrorCode::kUnknownType);    // log TOC V1
  ExpectError(P(0x5D, "00"), kUp, ErrorCode::kUnknownType);    // log create V1
  ExpectError(P(0x2F, "01"), kUp, ErrorCode::kUnknownType);    // param misc other than set-by-name
  ExpectError(P(0xDD, "01"), kUp, ErrorCode::kUnknownType);    // firmware version request
  ExpectError(P(0xFF, "0601"), kUp, ErrorCode::kUnknownType);  // unknown radio side channel
  ExpectError(P(0x51, "090100"), kDown, ErrorCode::kUnknownType);
}

TEST(Malformed, UnknownChannels) {
  ExpectError(P(0x6F, "00"), kUp, ErrorCode::kUnknownChannel);        // localization ch 3
  ExpectError(P(0x3D, "00"), kUp, ErrorCode::kUnknownChannel);        // rpyt ch 1
  ExpectError(P(0x7E, "00"), kUp, ErrorCode::kUnknownChannel);        // generic commander ch 2
  ExpectError(P(0x5E, "01000000"), kUp, ErrorCode::kUnknownChannel);  // log data never uplink
  ExpectError(P(0xFC, "00"), kUp, ErrorCode::kUnknownChannel);        // link echo
  ExpectError(P(0xD0, "00"), kDown, ErrorCode::kUnknownChannel);
}

TEST(Malformed, BoolBytesOtherThanZeroOrOne) {
  ExpectError(P(0x8C, "07000000003f000000000200000040"), kUp, ErrorCode::kBadValue);  // takeoff
  ExpectError(P(0x8C, "0c0002000000803f000080bf0000003f0000803e00008040"), kUp,
              ErrorCode::kBadValue);                        // go_to relative = 2
  ExpectError(P(0x9D, "01ff"), kUp, ErrorCode::kBadValue);  // arming
  ExpectError(P(0x7C, "0b0000a040000040c00000a041307502"), kUp, ErrorCode::kBadValue);  // manual
  ExpectError(P(0xFF, "0502"), kUp, ErrorCode::kBadValue);                              // safelink
  ExpectError(P(0x91, "810201"), kDown, ErrorCode::kBadValue);
}

TEST(Malformed, NonFiniteFloats) {
  ExpectError(P(0x7C,
                "08"
                "0000c07f"
                "00000000"
                "00000000"
                "00000000"),
              kUp, ErrorCode::kNotFinite);
  ExpectError(P(0x7C,
                "0a"
                "00000000"
                "00000000"
                "0000807f"
                "00000000"),
              kUp, ErrorCode::kNotFinite);
  ExpectError(P(0x6C,
                "00000000"
                "000080ff"
                "00000000"),
              kUp, ErrorCode::kNotFinite);
  ExpectError(P(0x3C,
                "0000c0ff"
                "00000000"
                "00000000"
                "0000"),
              kUp, ErrorCode::kNotFinite);
}

TEST(Malformed, BadValues) {
  ExpectError(P(0x8C, "060402008000000009"), kUp, ErrorCode::kBadValue);  // trajectory location 2
  ExpectError(P(0x5D, "0601700c00"), kUp, ErrorCode::kBadValue);          // log entry type 0x70
  ExpectError(P(0x2F,
                "0061006200"
                "0c"
                "05"),
              kUp, ErrorCode::kBadValue);  // set-by-name type 0x0c
}

TEST(Malformed, SetByNameStructure) {
  ExpectError(P(0x2F, "00616263"), kUp, ErrorCode::kBadValue);      // no NUL at all
  ExpectError(P(0x2F, "0061620063"), kUp, ErrorCode::kBadValue);    // one NUL
  ExpectError(P(0x2F, "000062000805"), kUp, ErrorCode::kBadValue);  // empty group
  ExpectError(P(0x2F,
                "006100620009"
                "05"),
              kUp, ErrorCode::kTooShort);                         // uint16 with 1 byte
  ExpectError(P(0x2F, "0061006200"), kUp, ErrorCode::kTooShort);  // no type byte
  ExpectError(P(0x2F,
                "006100620008"
                "0506"),
              kUp, ErrorCode::kTooLong);  // bytes after value
}

// --- bad TOC replies -------------------------------------------------------------

TEST(BadTocReply, LogItemNamesNotTerminated) {
  ExpectError(P(0x50,
                "022a0007"
                "7374617465"),
              kDown, ErrorCode::kBadToc);  // no NUL
  ExpectError(P(0x50,
                "022a0007"
                "737461746500"
                "78"),
              kDown, ErrorCode::kBadToc);  // one NUL
}

TEST(BadTocReply, LogItemEmptyOrUnprintableName) {
  ExpectError(P(0x50,
                "022a0007"
                "00"
                "787800"),
              kDown, ErrorCode::kBadToc);  // empty group
  ExpectError(P(0x50,
                "022a0007"
                "737400"
                "00"),
              kDown, ErrorCode::kBadToc);  // empty name
  ExpectError(P(0x50,
                "022a0007"
                "73740a00"
                "7800"),
              kDown, ErrorCode::kBadToc);  // newline
  ExpectError(P(0x50,
                "022a0007"
                "7374ff00"
                "7800"),
              kDown, ErrorCode::kBadToc);  // not ASCII
}

// cflib's LogTocElement splits on NUL and keeps the first two strings, so
// bytes after the name are not an error (the firmware's own replies end at
// the name; a longer one must still connect).
TEST(LongerReply, LogItemBytesAfterTheNameAreIgnored) {
  const auto m = Decode(P(0x50,
                          "022a0007"
                          "737400"
                          "7800"
                          "41"),
                        kDown);
  ASSERT_TRUE(m.ok()) << m.error().reason;
  EXPECT_EQ(std::get<LogTocItem>(*m).name.view(), "x");
}

TEST(BadTocReply, LogItemTypeNotALogType) {
  ExpectError(P(0x50,
                "022a0000"
                "737400"
                "7800"),
              kDown, ErrorCode::kBadToc);
  ExpectError(P(0x50,
                "022a0009"
                "737400"
                "7800"),
              kDown, ErrorCode::kBadToc);
}

TEST(BadTocReply, ItemIndexOutOfRange) {
  ExpectError(P(0x50, "02"), kDown, ErrorCode::kTocIndexOutOfRange);
  ExpectError(P(0x20, "02"), kDown, ErrorCode::kTocIndexOutOfRange);
}

TEST(BadTocReply, InfoTooShort) {
  ExpectError(P(0x50, "03fa017856341210"), kDown, ErrorCode::kTooShort);
  ExpectError(P(0x20, "03fa01785634"), kDown, ErrorCode::kTooShort);
}

// cflib's toc.py unpacks the info's fields from the front and ignores the rest.
TEST(LongerReply, TocInfoBytesAfterTheFieldsAreIgnored) {
  const auto log = Decode(P(0x50, "03fa0178563412108000"), kDown);
  ASSERT_TRUE(log.ok()) << log.error().reason;
  EXPECT_TRUE((*log == Message{LogTocInfo{0x01FA, 0x12345678, 16, 128}}));
  const auto param = Decode(P(0x20, "03fa017856341200"), kDown);
  ASSERT_TRUE(param.ok()) << param.error().reason;
  EXPECT_TRUE((*param == Message{ParamTocInfo{0x01FA, 0x12345678}}));
}

TEST(BadTocReply, ParamItemMetadataNotAParamType) {
  ExpectError(P(0x20,
                "02050004"
                "706d00"
                "737400"),
              kDown, ErrorCode::kBadToc);  // 1-byte float
  ExpectError(P(0x20,
                "0205000c"
                "706d00"
                "737400"),
              kDown, ErrorCode::kBadToc);
  ExpectError(P(0x20,
                "02050088"
                "706d00"
                "737400"),
              kDown, ErrorCode::kBadToc);  // group bit
}

TEST(BadTocReply, ParamItemTooShort) {
  ExpectError(P(0x20, "0205000800"), kDown, ErrorCode::kTooShort);
}

TEST(BadReply, ParamReadReplies) {
  ExpectError(P(0x21,
                "010202"
                "05"),
              kDown, ErrorCode::kTooLong);  // errno with a value
  ExpectError(P(0x21,
                "010200"
                "050607"),
              kDown, ErrorCode::kBadLength);                    // 3-byte value
  ExpectError(P(0x21, "010200"), kDown, ErrorCode::kTooShort);  // ok without a value
  ExpectError(P(0x22, "0102"), kDown, ErrorCode::kTooShort);
}

TEST(BadReply, ControlReplyTooShort) {
  ExpectError(P(0x51, "0601"), kDown, ErrorCode::kTooShort);
}

// cflib's log.py reads cmd, id and errno and ignores the rest.
TEST(LongerReply, ControlReplyBytesAfterTheFieldsAreIgnored) {
  const auto m = Decode(P(0x51, "06011100"), kDown);
  ASSERT_TRUE(m.ok()) << m.error().reason;
  EXPECT_TRUE((*m == Message{LogControlReply{6, 1, 17}}));
}

TEST(BadReply, ProtocolVersionReplyWithoutTheVersion) {
  ExpectError(P(0xD1, "00"), kDown, ErrorCode::kTooShort);
}

// --- exhaustive sweep -------------------------------------------------------------

// For every header, every length 0..30 and a few fill patterns, in both
// directions: decoding either refuses with a reason or gives a message that
// re-encodes to the same bytes at some protocol version, or (a downlink reply
// read as cflib reads it, IgnoresTrailingBytes) to its canonical packet,
// which decodes to the same message. (The fuzzer explores the same property
// with arbitrary bytes.)
TEST(Sweep, EveryHeaderAndLengthRefusesOrRoundTrips) {
  const std::uint8_t fills[] = {0x00, 0x01, 0x3F, 0x80, 0xFF};
  int decoded = 0;
  for (int h = 0; h < 256; ++h) {
    for (std::size_t n = 0; n <= kMaxPayload; ++n) {
      for (std::uint8_t fill : fills) {
        for (std::uint8_t first : {fill, std::uint8_t{0x02}, std::uint8_t{0x08}}) {
          std::vector<std::uint8_t> payload(n, fill);
          if (n > 0) payload[0] = first;
          const Packet p =
              Packet::FromParts(static_cast<std::uint8_t>(h), payload.data(), n).value();
          for (Direction dir : {kUp, kDown}) {
            const auto m = Decode(p, dir);
            if (!m.ok()) {
              EXPECT_NE(m.error().code, ErrorCode::kNone);
              EXPECT_NE(std::string(m.error().reason), "");
              continue;
            }
            ++decoded;
            bool same = false;
            for (std::uint8_t proto :
                 {std::uint8_t{7}, std::uint8_t{8}, std::uint8_t{11}, std::uint8_t{12}}) {
              const auto back = Encode(*m, proto);
              if (back.ok() && (back->header() & kHeaderMask) == (p.header() & kHeaderMask) &&
                  back->size() == p.size() &&
                  std::equal(p.data(), p.data() + p.size(), back->data())) {
                same = true;
              }
            }
            if (!same && dir == kDown && IgnoresTrailingBytes(*m)) {
              const auto back = Encode(*m);
              ASSERT_TRUE(back.ok());
              const auto again = Decode(*back, dir);
              same = again.ok() && *again == *m;
            }
            EXPECT_TRUE(same) << "header " << h << " size " << n << " decoded as " << KindName(*m);
          }
        }
      }
    }
  }
  EXPECT_GT(decoded, 100);
}

}  // namespace
}  // namespace sblimp::crtp
