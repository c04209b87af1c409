// The codec's bytes, against docs/crtp.md's examples and against reference bytes
// computed with Python's struct module following cflib's code (the script's
// lines are quoted next to each case).

#include "sblimp/crtp/codec.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "crtp_test_util.h"
#include "sblimp/crtp/quantize.h"

namespace sblimp::crtp {
namespace {

using testing::Hex;
using testing::P;

Packet MustEncode(const Message& m, std::uint8_t proto = kLatestProtocolVersion) {
  const auto r = Encode(m, proto);
  EXPECT_TRUE(r.ok()) << ToString(r.error().code) << ": " << r.error().reason;
  return r.ok() ? *r : Packet{};
}

// --- docs/crtp.md "Example encodings (cflib-exact)" ---------------------------------

TEST(CrtpMdExample, VelocityWorldProtocol9) {
  const Packet p = MustEncode(VelocityWorld{0.1f, -0.2f, 0.05f, 10.0f}, 9);
  EXPECT_EQ(p.header(), 0x7C);
  EXPECT_EQ(Hex(p), "08cdcccc3dcdcc4cbecdcc4c3d00002041");
}

TEST(CrtpMdExample, Stop) {
  const Packet p = MustEncode(Stop{});
  EXPECT_EQ(p.header(), 0x7C);
  EXPECT_EQ(Hex(p), "00");
}

TEST(CrtpMdExample, ExtPos) {
  const Packet p = MustEncode(ExtPos{1.0f, 2.0f, 0.5f});
  EXPECT_EQ(p.header(), 0x6C);
  EXPECT_EQ(Hex(p), "0000803f000000400000003f");
}

// --- cflib-exact bytes for every uplink kind -----------------------------------

struct Case {
  const char* name;
  Message message;
  std::uint8_t protocol;
  std::uint8_t header;
  const char* payload;
};

PackedExtPos TwoPositions() {
  PackedExtPos m;
  (void)m.items.push_back(MakePackedPositionItem(1, 0.5, -0.25, 1.0).value());
  (void)m.items.push_back(MakePackedPositionItem(2, 1.5, 2.0, 0.3).value());
  return m;
}

PackedExtPose TwoPoses() {
  PackedExtPose m;
  (void)m.items.push_back(
      MakePackedPoseItem(3, 1.0, -0.5, 0.25, 0, 0, 0.38268343, 0.92387953).value());
  (void)m.items.push_back(MakePackedPoseItem(7, -2.0, 0.001, 1.5, 0.5, 0.5, 0.5, 0.5).value());
  return m;
}

FullState ReferenceFullState() {
  FullStateSi si;
  si.p_m = {0.1234, -1.9999, 2.5};
  si.v_m_s = {0.3, 0.0, -0.25};
  si.a_m_s2 = {0.0, 9.81, -0.001};
  si.q_xyzw = {0.1, -0.2, 0.3, 0.9};
  si.omega_rad_s = {0.01, -0.02, 1.5};
  return MakeFullState(si).value();
}

LogCreateBlock TwoFloatsAndAU16() {
  LogCreateBlock m;
  m.block_id = 1;
  (void)m.entries.push_back(LogBlockEntry{0x77, 12});
  (void)m.entries.push_back(LogBlockEntry{0x77, 13});
  (void)m.entries.push_back(LogBlockEntry{0x22, 0x1234});
  return m;
}

ParamSetByName SetByName(const char* group, const char* name, ParamValue value, ParamType type) {
  ParamSetByName m;
  EXPECT_TRUE(Name::Make(group, &m.group));
  EXPECT_TRUE(Name::Make(name, &m.name));
  m.type = type;
  m.value = value;
  return m;
}

const Case kCases[] = {
    // struct.pack('<Bffff', TYPE, ...) in commander.py
    {"velocity_world_v9", VelocityWorld{0.1f, -0.2f, 0.05f, 10.0f}, 9, 0x7C,
     "08cdcccc3dcdcc4cbecdcc4c3d00002041"},
    {"velocity_world_legacy", VelocityWorld{0.1f, -0.2f, 0.05f, 10.0f}, 8, 0x7C,
     "01cdcccc3dcdcc4cbecdcc4c3d000020c1"},  // -yawrate
    {"zdistance_v9", ZDistance{1.5f, -2.5f, 30.0f, 0.4f}, 9, 0x7C,
     "090000c03f000020c00000f041cdcccc3e"},
    {"zdistance_legacy", ZDistance{1.5f, -2.5f, 30.0f, 0.4f}, 8, 0x7C,
     "020000c03f000020c00000f041cdcccc3e"},  // unchanged (docs/crtp.md)
    {"hover_v9", Hover{0.3f, -0.1f, 15.0f, 0.5f}, 9, 0x7C, "0a9a99993ecdccccbd000070410000003f"},
    {"hover_legacy", Hover{0.3f, -0.1f, 15.0f, 0.5f}, 8, 0x7C,
     "059a99993ecdccccbd000070c10000003f"},  // -yawrate
    {"position", Position{1.0f, -2.0f, 0.75f, 90.0f}, 12, 0x7C,
     "070000803f000000c00000403f0000b442"},
    {"stop", Stop{}, 12, 0x7C, "00"},
    {"notify_stop", NotifySetpointStop{250}, 12, 0x7D, "00fa000000"},
    // '<BfffHB', TYPE_MANUAL, roll, -pitch, yawrate, thrust, rate
    {"manual", Manual{5.0f, 3.0f, 20.0f, 30000, true}, 12, 0x7C,
     "0b0000a040000040c00000a041307501"},
    // '<fffH', roll, -pitch, yawrate, thrust
    {"rpyt", Rpyt{2.0f, -4.0f, 10.0f, 42000}, 12, 0x3C, "00000040000080400000204110a4"},
    // '<BhhhhhhhhhIhhh' with int(v * 1000) and compress_quaternion
    {"full_state", ReferenceFullState(), 12, 0x7C,
     "067b0031f8c4092c01000006ff00005226ffffde50aac40a00ecffdc05"},
    {"extpos", ExtPos{1.0f, 2.0f, 0.5f}, 12, 0x6C, "0000803f000000400000003f"},
    {"extpose", ExtPose{1.0f, 2.0f, 0.5f, 0.0f, 0.0f, 0.70710678f, 0.70710678f}, 12, 0x6D,
     "080000803f000000400000003f0000000000000000f304353ff304353f"},
    {"packed_extpose", TwoPoses(), 12, 0x6D, "0903e8030cfefa00150100c00730f80100dc0569a59516"},
    {"packed_extpos", TwoPositions(), 12, 0x6E, "01f40106ffe80302dc05d0072c01"},
    {"emergency_stop_v12", EmergencyStop{}, 12, 0x9D, "03"},
    {"emergency_stop_legacy", EmergencyStop{}, 11, 0x6D, "03"},
    {"emergency_stop_watchdog_v12", EmergencyStopWatchdog{}, 12, 0x9D, "04"},
    {"emergency_stop_watchdog_legacy", EmergencyStopWatchdog{}, 11, 0x6D, "04"},
    {"arming_request", ArmingRequest{true}, 12, 0x9D, "0101"},
    {"crash_recovery_request", CrashRecoveryRequest{}, 12, 0x9D, "02"},
    {"read_bitfield", SupervisorStateRequest{}, 12, 0x9C, "0c"},
    // '<BBff?f', TAKEOFF_2 / LAND_2
    {"takeoff", Takeoff{0, 0.5f, 0.0f, false, 2.0f}, 12, 0x8C, "07000000003f000000000000000040"},
    {"takeoff_current_yaw", Takeoff{3, 1.25f, 0.0f, true, 2.5f}, 12, 0x8C,
     "07030000a03f000000000100002040"},
    {"land", Land{0, 0.0f, 1.5707963f, false, 3.0f}, 12, 0x8C, "080000000000da0fc93f0000004040"},
    {"hl_stop", HlStop{0}, 12, 0x8C, "0300"},
    {"go_to_v8", GoTo{0, false, true, 1.0f, -1.0f, 0.5f, 0.25f, 4.0f}, 8, 0x8C,
     "0c0000010000803f000080bf0000003f0000803e00008040"},
    {"go_to_legacy", GoTo{2, true, false, 1.0f, -1.0f, 0.5f, 0.25f, 4.0f}, 7, 0x8C,
     "0402010000803f000080bf0000003f0000803e00008040"},
    {"start_trajectory", StartTrajectory{0, true, false, false, 4, 1.5f}, 12, 0x8C,
     "0d00010000040000c03f"},
    {"define_trajectory", DefineTrajectory{4, 0, 128, 9}, 12, 0x8C, "060401008000000009"},
    {"log_toc_info", LogTocInfoRequest{}, 12, 0x5C, "03"},
    {"log_toc_item", LogTocItemRequest{300}, 12, 0x5C, "022c01"},
    {"log_reset", LogReset{}, 12, 0x5D, "05"},
    {"log_create_block", TwoFloatsAndAU16(), 12, 0x5D, "0601770c00770d00223412"},
    {"log_start_block", LogStartBlock{1, 10}, 12, 0x5D, "03010a"},
    {"log_stop_block", LogStopBlock{1}, 12, 0x5D, "0401"},
    {"log_delete_block", LogDeleteBlock{1}, 12, 0x5D, "0201"},
    {"param_toc_info", ParamTocInfoRequest{}, 12, 0x2C, "03"},
    {"param_toc_item", ParamTocItemRequest{7}, 12, 0x2C, "020700"},
    {"param_read", ParamReadRequest{513}, 12, 0x2D, "0102"},
    {"param_write_float", ParamWriteRequest{42, MakeParamFloat(ParamType::kFloat, 0.5).value()}, 12,
     0x2E, "2a000000003f"},
    {"param_set_by_name",
     SetByName("stabilizer", "controller", MakeParamUint(ParamType::kUint8, 5).value(),
               ParamType::kUint8),
     12, 0x2F, "0073746162696c697a657200636f6e74726f6c6c6572000805"},
    {"param_set_by_name_float",
     SetByName("pid_rate", "roll_kp", MakeParamFloat(ParamType::kFloat, 250.0).value(),
               ParamType::kFloat),
     12, 0x2F, "007069645f7261746500726f6c6c5f6b70000600007a43"},
    {"protocol_version", ProtocolVersionRequest{}, 12, 0xDD, "00"},
    {"null", NullPacket{}, 12, 0xFF, ""},
    {"safelink", SafelinkEnable{true}, 12, 0xFF, "0501"},
};

class CflibBytes : public ::testing::TestWithParam<Case> {};

TEST_P(CflibBytes, EncodeMatchesReference) {
  const Case& c = GetParam();
  const Packet p = MustEncode(c.message, c.protocol);
  EXPECT_EQ(p.header(), c.header) << std::hex << int{p.header()};
  EXPECT_EQ(Hex(p), c.payload);
}

TEST_P(CflibBytes, DecodeGivesTheMessageBack) {
  const Case& c = GetParam();
  const auto m = Decode(P(c.header, c.payload), Direction::kToCrazyflie);
  ASSERT_TRUE(m.ok()) << ToString(m.error().code) << ": " << m.error().reason;
  EXPECT_TRUE(*m == c.message) << KindName(*m);
}

INSTANTIATE_TEST_SUITE_P(Uplink, CflibBytes, ::testing::ValuesIn(kCases),
                         [](const ::testing::TestParamInfo<Case>& param_info) {
                           return param_info.param.name;
                         });

// --- downlink: what the firmware sends (log.c, param_logic.c, crtp_supervisor.c) --

TEST(FirmwareReplies, LogTocInfo) {
  // p.data[0]=3; count:u16; crc:u32; LOG_MAX_BLOCKS=16; LOG_MAX_OPS=128
  const auto m = Decode(P(0x50,
                          "03fa0178563412"
                          "1080"),
                        Direction::kFromCrazyflie);
  ASSERT_TRUE(m.ok()) << m.error().reason;
  EXPECT_TRUE((*m == Message{LogTocInfo{0x01FA, 0x12345678, 16, 128}}));
}

TEST(FirmwareReplies, LogTocItem) {
  // 02 id:u16 type "stateEstimate\0" "x\0"
  const auto m = Decode(P(0x50,
                          "022a0007"
                          "7374617465457374696d61746500"
                          "7800"),
                        Direction::kFromCrazyflie);
  ASSERT_TRUE(m.ok()) << m.error().reason;
  const auto& item = std::get<LogTocItem>(*m);
  EXPECT_EQ(item.id, 42);
  EXPECT_EQ(item.type, 7);  // float
  EXPECT_EQ(item.group.view(), "stateEstimate");
  EXPECT_EQ(item.name.view(), "x");
}

TEST(FirmwareReplies, LogControlReplyEexist) {
  const auto m = Decode(P(0x51, "060111"), Direction::kFromCrazyflie);
  ASSERT_TRUE(m.ok());
  EXPECT_TRUE((*m == Message{LogControlReply{6, 1, 17}}));
}

TEST(FirmwareReplies, LogData) {
  // block 3, timestamp 0x0A0B0C ms, one float 1.0
  const auto m = Decode(P(0x52, "030c0b0a0000803f"), Direction::kFromCrazyflie);
  ASSERT_TRUE(m.ok());
  const auto& d = std::get<LogData>(*m);
  EXPECT_EQ(d.block_id, 3);
  EXPECT_EQ(d.timestamp_ms, 0x0A0B0Cu);
  ASSERT_EQ(d.values.size(), 4u);
  EXPECT_EQ(d.values[3], 0x3F);
}

TEST(FirmwareReplies, ParamTocItemReadOnlyUint8) {
  const auto m = Decode(P(0x20,
                          "02050048"
                          "706d00"
                          "737461746500"),
                        Direction::kFromCrazyflie);
  ASSERT_TRUE(m.ok()) << m.error().reason;
  const auto& item = std::get<ParamTocItem>(*m);
  EXPECT_EQ(item.id, 5);
  EXPECT_EQ(item.metadata & 0x0F, static_cast<int>(ParamType::kUint8));
  EXPECT_TRUE(item.metadata & kParamReadOnly);
  EXPECT_EQ(item.group.view(), "pm");
  EXPECT_EQ(item.name.view(), "state");
}

TEST(FirmwareReplies, ParamReadReplyOkAndError) {
  const auto ok = Decode(P(0x21,
                           "0102"
                           "00"
                           "05"),
                         Direction::kFromCrazyflie);
  ASSERT_TRUE(ok.ok());
  EXPECT_TRUE(
      (*ok == Message{ParamReadReply{513, 0, MakeParamUint(ParamType::kUint8, 5).value()}}));
  const auto enoent = Decode(P(0x21,
                               "0102"
                               "02"),
                             Direction::kFromCrazyflie);
  ASSERT_TRUE(enoent.ok());
  EXPECT_EQ(std::get<ParamReadReply>(*enoent).status, 2);
  EXPECT_TRUE(std::get<ParamReadReply>(*enoent).value.empty());
}

TEST(FirmwareReplies, ParamSetByNameReply) {
  // the request's names with the type byte replaced by the errno
  const auto m = Decode(P(0x23, "0073746162696c697a657200636f6e74726f6c6c65720000"),
                        Direction::kFromCrazyflie);
  ASSERT_TRUE(m.ok()) << m.error().reason;
  const auto& r = std::get<ParamSetByNameReply>(*m);
  EXPECT_EQ(r.group.view(), "stabilizer");
  EXPECT_EQ(r.name.view(), "controller");
  EXPECT_EQ(r.error_code, 0);
}

// platformservice.c: `*(int*)&p->data[1] = CRTP_PROTOCOL_VERSION; p->size = 5;`
// The SITL firmware (protocol 7) sends exactly these bytes; cflib reads
// data[1] only.
TEST(FirmwareReplies, ProtocolVersionAsTheFirmwareSendsIt) {
  const auto v = Decode(P(0xDD, "0007000000"), Direction::kFromCrazyflie);
  ASSERT_TRUE(v.ok()) << v.error().reason;
  EXPECT_TRUE((*v == Message{ProtocolVersionReply{7}}));
  EXPECT_EQ(MustEncode(ProtocolVersionReply{7}).header() & kHeaderMask, 0xD1);
  const Packet back = MustEncode(ProtocolVersionReply{7});
  ASSERT_EQ(back.size(), 5u);
  EXPECT_EQ(back[0], 0);
  EXPECT_EQ(back[1], 7);
  EXPECT_EQ(back[2] | back[3] | back[4], 0);
}

TEST(FirmwareReplies, ProtocolVersionAndSupervisor) {
  const auto v = Decode(P(0xD1, "000c"), Direction::kFromCrazyflie);
  ASSERT_TRUE(v.ok());
  EXPECT_TRUE((*v == Message{ProtocolVersionReply{12}}));
  const auto s = Decode(P(0x90, "8c1b02"), Direction::kFromCrazyflie);
  ASSERT_TRUE(s.ok());
  EXPECT_TRUE((*s == Message{SupervisorState{0x021B}}));
  const auto a = Decode(P(0x91, "810101"), Direction::kFromCrazyflie);
  ASSERT_TRUE(a.ok());
  EXPECT_TRUE((*a == Message{ArmingReply{true, true}}));
}

TEST(FirmwareReplies, EmptyAckIsNull) {
  // "With nothing queued, the Crazyflie acks with the single byte 0xF3 | down << 2".
  for (std::uint8_t h : {std::uint8_t{0xF3}, std::uint8_t{0xF7}}) {
    const auto m = Decode(Packet(h), Direction::kFromCrazyflie);
    ASSERT_TRUE(m.ok());
    EXPECT_TRUE(std::holds_alternative<NullPacket>(*m));
  }
}

TEST(FirmwareReplies, DownlinkEncodeLeavesLinkBitsClear) {
  const Packet p = MustEncode(LogControlReply{3, 1, 0});
  EXPECT_EQ(p.header(), 0x51);
  EXPECT_EQ(Hex(p), "030100");
}

// --- framing -------------------------------------------------------------------

TEST(Framing, LinkBitsDoNotChangeTheMeaning) {
  for (std::uint8_t bits :
       {std::uint8_t{0x00}, std::uint8_t{0x04}, std::uint8_t{0x08}, std::uint8_t{0x0C}}) {
    Packet p = P(0x7C, "08cdcccc3dcdcc4cbecdcc4c3d00002041");
    p.set_link_bits(bits);
    const auto m = Decode(p, Direction::kToCrazyflie);
    ASSERT_TRUE(m.ok());
    EXPECT_TRUE((*m == Message{VelocityWorld{0.1f, -0.2f, 0.05f, 10.0f}}));
  }
}

TEST(Framing, FromBytesTakesTheHeaderFirst) {
  const std::uint8_t raw[] = {0x7C, 0x00};
  const auto p = Packet::FromBytes(raw, sizeof raw);
  ASSERT_TRUE(p.ok());
  EXPECT_EQ(p->header(), 0x7C);
  EXPECT_EQ(p->size(), 1u);
  std::uint8_t out[31] = {};
  EXPECT_EQ(p->ToBytes(out, sizeof out), 2u);
  EXPECT_EQ(out[0], 0x7C);
  EXPECT_EQ(p->ToBytes(out, 1), 0u);  // too small: nothing written
}

TEST(Framing, PortAndChannelFromHeader) {
  const Packet p(0x7D);
  EXPECT_EQ(p.port_number(), 7);
  EXPECT_EQ(p.channel(), 1);
  EXPECT_EQ(p.link_bits(), 0x0C);
  EXPECT_FALSE(p.is_null());
  EXPECT_TRUE(Packet(0xF3).is_null());
  EXPECT_EQ(MakeHeader(Port::kGenericCommander, 0), 0x7C);
  EXPECT_EQ(MakeHeader(Port::kLink, 3, 0), 0xF3);
}

// --- protocol-version rules and encoder refusals --------------------------------

TEST(ProtocolVersion, LegacyTypesAtEightAndBelow) {
  EXPECT_EQ(MustEncode(VelocityWorld{}, 8)[0], 1);
  EXPECT_EQ(MustEncode(VelocityWorld{}, 9)[0], 8);
  EXPECT_EQ(MustEncode(ZDistance{}, 8)[0], 2);
  EXPECT_EQ(MustEncode(Hover{}, 8)[0], 5);
  EXPECT_EQ(MustEncode(Hover{}, kLatestProtocolVersion)[0], 10);
}

TEST(ProtocolVersion, LegacyYawRateOfZeroIsSentAsMinusZero) {
  // cflib packs -yawrate; for a float 0.0 that is -0.0 (00 00 00 80).
  EXPECT_EQ(Hex(MustEncode(VelocityWorld{0, 0, 0, 0.0f}, 8)),
            "01"
            "00000000"
            "00000000"
            "00000000"
            "00000080");
}

TEST(ProtocolVersion, GoToLinearNeedsEight) {
  const auto r = Encode(GoTo{0, false, true, 0, 0, 0, 0, 1}, 7);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, ErrorCode::kUnsupportedProtocol);
}

TEST(ProtocolVersion, SupervisorCommandsNeedTwelve) {
  for (const Message& m : {Message{ArmingRequest{true}}, Message{CrashRecoveryRequest{}},
                           Message{SupervisorStateRequest{}}}) {
    const auto r = Encode(m, 11);
    ASSERT_FALSE(r.ok()) << KindName(m);
    EXPECT_EQ(r.error().code, ErrorCode::kUnsupportedProtocol);
  }
}

TEST(ProtocolVersion, LogAndParamNeedV2) {
  for (const Message& m : {Message{LogTocInfoRequest{}}, Message{LogReset{}},
                           Message{ParamReadRequest{1}}, Message{ParamTocItemRequest{0}}}) {
    const auto r = Encode(m, 3);
    ASSERT_FALSE(r.ok()) << KindName(m);
    EXPECT_EQ(r.error().code, ErrorCode::kUnsupportedProtocol);
  }
}

TEST(EncodeRefuses, NonFiniteSetpoints) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  for (const Message& m :
       {Message{VelocityWorld{nan, 0, 0, 0}}, Message{Hover{0, 0, inf, 0}},
        Message{ZDistance{0, -inf, 0, 0}}, Message{Position{0, 0, 0, nan}},
        Message{Manual{nan, 0, 0, 0, false}}, Message{Rpyt{0, nan, 0, 0}},
        Message{ExtPos{0, nan, 0}}, Message{ExtPose{0, 0, 0, 0, 0, 0, nan}},
        Message{Takeoff{0, nan, 0, false, 1}}, Message{Land{0, 0, 0, false, inf}},
        Message{GoTo{0, false, false, 0, 0, nan, 0, 1}},
        Message{StartTrajectory{0, false, false, false, 0, nan}}}) {
    const auto r = Encode(m);
    ASSERT_FALSE(r.ok()) << KindName(m);
    EXPECT_EQ(r.error().code, ErrorCode::kNotFinite) << KindName(m);
  }
}

TEST(EncodeRefuses, EmptyPackedBroadcasts) {
  EXPECT_EQ(Encode(PackedExtPos{}).error().code, ErrorCode::kTooShort);
  EXPECT_EQ(Encode(PackedExtPose{}).error().code, ErrorCode::kTooShort);
}

TEST(EncodeRefuses, SetByNameThatDoesNotFit) {
  ParamSetByName m = SetByName("abcdefghijklm", "nopqrstuvwxyz",
                               MakeParamFloat(ParamType::kDouble, 1.0).value(), ParamType::kDouble);
  // 1 + 14 + 14 + 1 + 8 = 38 bytes > 30
  const auto r = Encode(m);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, ErrorCode::kTooLong);
}

TEST(EncodeRefuses, ValueSizeNotMatchingType) {
  ParamSetByName m =
      SetByName("a", "b", MakeParamUint(ParamType::kUint16, 5).value(), ParamType::kUint8);
  EXPECT_EQ(Encode(m).error().code, ErrorCode::kBadLength);
  ParamWriteRequest w;
  w.id = 1;
  (void)w.value.push_back(1);
  (void)w.value.push_back(2);
  (void)w.value.push_back(3);
  EXPECT_EQ(Encode(w).error().code, ErrorCode::kBadLength);
}

TEST(EncodeRefuses, BadLogEntryType) {
  LogCreateBlock m;
  (void)m.entries.push_back(LogBlockEntry{0x70, 1});  // low nibble 0 is no log type
  EXPECT_EQ(Encode(m).error().code, ErrorCode::kBadValue);
}

TEST(Kinds, NamesFollowCflib) {
  EXPECT_STREQ(KindName(VelocityWorld{}), "velocity_world");
  EXPECT_STREQ(KindName(PackedExtPose{}), "packed_extpose");
  EXPECT_STREQ(KindName(HlStop{}), "hl_stop");
  EXPECT_EQ(DirectionOf(LogData{}), Direction::kFromCrazyflie);
  EXPECT_EQ(DirectionOf(Takeoff{}), Direction::kToCrazyflie);
}

}  // namespace
}  // namespace sblimp::crtp

namespace sblimp::crtp {
namespace {

// --- downlink bytes from a trace of the real firmware ------------------------
// CrazySim's SITL fork (6a4d2d00, protocol 7) behind tests/bridge/sitl's
// plugin, connected by the bridge: every packet below is one it sent,
// header byte first as on the wire (its link bits are set: 0xDD, 0x5D, ...).

Message FromFirmware(const char* header_and_payload_hex) {
  const std::vector<std::uint8_t> bytes = testing::Bytes(header_and_payload_hex);
  const auto p = Packet::FromBytes(bytes.data(), bytes.size());
  EXPECT_TRUE(p.ok());
  const auto m = Decode(p.value(), Direction::kFromCrazyflie);
  EXPECT_TRUE(m.ok()) << header_and_payload_hex << ": " << m.error().reason;
  return m.ok() ? m.value() : Message{NullPacket{}};
}

TEST(FirmwareTrace, ProtocolVersionReply) {
  EXPECT_TRUE((FromFirmware("dd0007000000") == Message{ProtocolVersionReply{7}}));
}

TEST(FirmwareTrace, TocInfoReplies) {
  // 337 log variables, CRC 1e0cd7f8, 16 blocks, 128 ops; 205 params, CRC 584f5d8a.
  EXPECT_TRUE((FromFirmware("50035101f8d70c1e1080") == Message{LogTocInfo{337, 0x1e0cd7f8, 16, 128}}));
  EXPECT_TRUE((FromFirmware("2003cd008a5d4f58") == Message{ParamTocInfo{205, 0x584f5d8a}}));
}

TEST(FirmwareTrace, TocItems) {
  const auto log = std::get<LogTocItem>(FromFirmware("5002000002637274700072785261746500"));
  EXPECT_EQ(log.id, 0);
  EXPECT_EQ(log.type, 2);  // uint16
  EXPECT_EQ(log.group.view(), "crtp");
  EXPECT_EQ(log.name.view(), "rxRate");
  const auto param =
      std::get<ParamTocItem>(FromFirmware("20022d00286b616c6d616e00726573657445737469"
                                          "6d6174696f6e00"));
  EXPECT_EQ(param.id, 0x2d);
  EXPECT_EQ(param.metadata, 0x28);  // uint8, core
  EXPECT_EQ(param.group.view(), "kalman");
  EXPECT_EQ(param.name.view(), "resetEstimation");
}

TEST(FirmwareTrace, LogControlParamAndDataReplies) {
  EXPECT_TRUE((FromFirmware("5d050000") == Message{LogControlReply{5, 0, 0}}));  // reset
  EXPECT_TRUE((FromFirmware("5d060100") == Message{LogControlReply{6, 1, 0}}));  // create 1
  EXPECT_TRUE((FromFirmware("5d030100") == Message{LogControlReply{3, 1, 0}}));  // start 1
  // stabilizer.controller (id 0x27) written to 2 (echoed), then read back.
  const auto echo = std::get<ParamWriteReply>(FromFirmware("2e270002"));
  EXPECT_EQ(echo.id, 0x27);
  ASSERT_EQ(echo.value.size(), 1u);
  EXPECT_EQ(echo.value[0], 2);
  const auto read = std::get<ParamReadReply>(FromFirmware("2d27000002"));
  EXPECT_EQ(read.id, 0x27);
  EXPECT_EQ(read.status, 0);
  ASSERT_EQ(read.value.size(), 1u);
  EXPECT_EQ(read.value[0], 2);
  const auto data = std::get<LogData>(
      FromFirmware("5201a50c000000000000000000e9ff7f3f000000000000000000000000"));
  EXPECT_EQ(data.block_id, 1);
  EXPECT_EQ(data.timestamp_ms, 0x0ca5u);
  EXPECT_EQ(data.values.size(), 24u);
}

}  // namespace
}  // namespace sblimp::crtp
