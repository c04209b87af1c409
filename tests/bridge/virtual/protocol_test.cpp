// The virtual Crazyflie answers CRTP as the firmware does: platform, link
// (safelink), log, param, localization, version-dependent packets, and
// everything malformed is counted, never answered.

#include <gtest/gtest.h>

#include <cerrno>
#include <cmath>
#include <random>
#include <set>
#include <string>

#include "test_util.h"

namespace sblimp::virtual_cf {
namespace {

using namespace test;  // NOLINT

TEST(VirtualCrazyflieProtocol, VersionProbeReportsConfiguredVersion) {
  VirtualCrazyflie cf;
  const auto reply = Ask(&cf, crtp::ProtocolVersionRequest{});
  EXPECT_EQ(reply.header(), 0xD1);  // port 13 ch 1, link bits 0 as the firmware sends
  EXPECT_EQ(Down<crtp::ProtocolVersionReply>(reply).version, 12);

  VirtualCrazyflieParams legacy;
  legacy.protocol_version = 8;
  VirtualCrazyflie old(legacy);
  EXPECT_EQ(Down<crtp::ProtocolVersionReply>(Ask(&old, crtp::ProtocolVersionRequest{})).version, 8);
}

// platformservice.c answers `00` then the version as a 4-byte int (payload
// size 5); a double that answered 2 bytes agreed with a decoder that never
// connected to a real Crazyflie.
TEST(VirtualCrazyflieProtocol, VersionReplyHasTheFirmwaresFiveBytes) {
  VirtualCrazyflie cf;
  const auto reply = Ask(&cf, crtp::ProtocolVersionRequest{});
  ASSERT_EQ(reply.size(), 5u);
  EXPECT_EQ(reply[0], 0);
  EXPECT_EQ(reply[1], 12);
  EXPECT_EQ(reply[2], 0);
  EXPECT_EQ(reply[3], 0);
  EXPECT_EQ(reply[4], 0);
}

TEST(VirtualCrazyflieProtocol, InvalidParamsNameTheField) {
  VirtualCrazyflieParams p;
  p.protocol_version = 3;
  EXPECT_NE(p.Validate().find("protocol_version"), std::string::npos);
  p = {};
  p.battery.empty_V = 5;
  EXPECT_NE(p.Validate().find("battery.empty_V"), std::string::npos);
  p = {};
  p.believed.body.mass_kg = -1;
  EXPECT_NE(p.Validate().find("believed.body.mass_kg"), std::string::npos);
  p = {};
  p.estimator.gate_chi2 = 0;
  EXPECT_NE(p.Validate().find("estimator.gate_chi2"), std::string::npos);
  p = {};
  p.hold_after_s = 3;
  EXPECT_NE(p.Validate().find("hold_after_s"), std::string::npos);
  EXPECT_THROW(VirtualCrazyflie{p}, std::invalid_argument);
  EXPECT_EQ(VirtualCrazyflieParams{}.Validate(), "");
}

TEST(VirtualCrazyflieProtocol, SafelinkEnableIsEchoedAndResendsAreNotExecuted) {
  VirtualCrazyflie cf;
  Replies out;
  const crtp::Packet enable = Up(crtp::SafelinkEnable{true});
  ASSERT_EQ(enable.header(), 0xFF);
  cf.HandlePacket(enable, 0, &out);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0], enable);  // FF 05 01 echoed
  EXPECT_TRUE(cf.safelink());

  // cflib: both bits start at 0 after enabling.
  crtp::Packet probe = Up(crtp::ProtocolVersionRequest{});
  probe.set_link_bits(0x00);  // up 0, down 0
  out.clear();
  cf.HandlePacket(probe, 0, &out);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].link_bits(), 0x00);  // the ack's down bit: the one the client expects
  EXPECT_EQ(cf.counters().count<crtp::ProtocolVersionRequest>(), 1u);

  // The same packet again (our ack was lost): not executed, answer resent.
  out.clear();
  cf.HandlePacket(probe, 0, &out);
  EXPECT_EQ(cf.counters().count<crtp::ProtocolVersionRequest>(), 1u);
  EXPECT_EQ(cf.counters().resends, 1u);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].link_bits(), 0x00);
  EXPECT_EQ(Down<crtp::ProtocolVersionReply>(out[0]).version, 12);

  // Next packet: both bits toggled, executed, the ack carries down = 1.
  probe.set_link_bits(0x0C);
  out.clear();
  cf.HandlePacket(probe, 0, &out);
  EXPECT_EQ(cf.counters().count<crtp::ProtocolVersionRequest>(), 2u);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].link_bits(), 0x04);

  // Without safelink the link bits mean nothing: every copy is executed.
  VirtualCrazyflie plain;
  Replies o2;
  plain.HandlePacket(probe, 0, &o2);
  plain.HandlePacket(probe, 0, &o2);
  EXPECT_EQ(plain.counters().count<crtp::ProtocolVersionRequest>(), 2u);
  EXPECT_EQ(plain.counters().resends, 0u);
}

TEST(VirtualCrazyflieProtocol, PacketKindsAreNamedAsTheCodecNamesThem) {
  EXPECT_STREQ(MessageKindName(VariantIndex<crtp::VelocityWorld, crtp::Message>::value),
               "velocity_world");
  EXPECT_STREQ(MessageKindName(VariantIndex<crtp::ExtPose, crtp::Message>::value), "extpose");
  EXPECT_STREQ(MessageKindName(kMessageKinds), "unknown");
}

TEST(VirtualCrazyflieProtocol, NullPacketsAreCountedAndIgnored) {
  VirtualCrazyflie cf;
  Replies out;
  cf.HandlePacket(Up(crtp::NullPacket{}), 0, &out);
  EXPECT_TRUE(out.empty());
  EXPECT_EQ(cf.counters().count<crtp::NullPacket>(), 1u);
  // Whatever rides on a null packet, the Crazyflie ignores it.
  crtp::Packet side(0xFF);
  for (std::uint8_t b : {std::uint8_t{1}, std::uint8_t{1}, std::uint8_t{1}}) (void)side.push_back(b);
  cf.HandlePacket(side, 0, &out);
  EXPECT_TRUE(out.empty());
  EXPECT_EQ(cf.counters().count<crtp::NullPacket>(), 2u);
  EXPECT_EQ(cf.counters().rejected, 0u);
}

TEST(VirtualCrazyflieProtocol, LogTocDownloadsAndEveryItemDecodes) {
  VirtualCrazyflie cf;
  const auto info = Down<crtp::LogTocInfo>(Ask(&cf, crtp::LogTocInfoRequest{}));
  std::size_t n = 0;
  (void)LogToc(&n);
  EXPECT_EQ(info.count, n);
  EXPECT_EQ(info.crc, LogTocCrc());
  EXPECT_EQ(info.max_blocks, 16);
  EXPECT_EQ(info.max_ops, 128);

  std::set<std::string> names;
  for (std::uint16_t i = 0; i < info.count; ++i) {
    const auto item = Down<crtp::LogTocItem>(Ask(&cf, crtp::LogTocItemRequest{i}));
    EXPECT_EQ(item.id, i);
    EXPECT_GT(crtp::LogTypeSize(item.type & 0x0F), 0u);
    const std::string full = std::string(item.group.view()) + "." + std::string(item.name.view());
    EXPECT_TRUE(names.insert(full).second) << "duplicate " << full;
    if (full.rfind("stateEstimate.", 0) == 0 || full.rfind("acc.", 0) == 0 ||
        full.rfind("gyro.", 0) == 0 || full == "pm.vbat" || full.rfind("stabilizer.", 0) == 0) {
      EXPECT_EQ(item.type, static_cast<std::uint8_t>(crtp::LogType::kFloat)) << full;
    }
  }
  for (const char* v : {"x", "y", "z", "vx", "vy", "vz", "qx", "qy", "qz", "qw"})
    EXPECT_EQ(names.count(std::string("stateEstimate.") + v), 1u) << v;
  for (const char* v : {"stabilizer.roll", "stabilizer.pitch", "stabilizer.yaw",
                        "stabilizer.thrust", "pm.vbat", "acc.x", "acc.y", "acc.z", "gyro.x",
                        "gyro.y", "gyro.z"})
    EXPECT_EQ(names.count(v), 1u) << v;
  // Ids are not just the order of the list above.
  EXPECT_GT(FindLogVar("stateEstimate", "x"), 0);

  // Past the end: log.c's one-byte answer, which the codec reports as such.
  Replies out;
  cf.HandlePacket(Up(crtp::LogTocItemRequest{info.count}), 0, &out);
  ASSERT_EQ(out.size(), 1u);
  const auto r = crtp::Decode(out[0], crtp::Direction::kFromCrazyflie);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, crtp::ErrorCode::kTocIndexOutOfRange);
}

TEST(VirtualCrazyflieProtocol, TocCrcIsTheFirmwaresChainedCrc32AndStable) {
  const std::uint8_t check[] = {'1', '2', '3', '4', '5', '6', '7', '8', '9'};
  EXPECT_EQ(Crc32(check, sizeof check), 0xCBF43926u);  // the CRC-32 check value
  EXPECT_EQ(LogTocCrc(), LogTocCrc());
  EXPECT_NE(LogTocCrc(), 0u);
  EXPECT_NE(LogTocCrc(), ParamTocCrc());
  VirtualCrazyflie a, b;
  EXPECT_EQ(Down<crtp::LogTocInfo>(Ask(&a, crtp::LogTocInfoRequest{})).crc,
            Down<crtp::LogTocInfo>(Ask(&b, crtp::LogTocInfoRequest{})).crc);
}

// An estimate at (1, 2, 1.5) held still: one IMU sample at rest and a pose.
void Localize(VirtualCrazyflie* cf, std::int64_t t_ns) {
  cf->OnImu(Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, 9.81), t_ns);
  Replies out;
  cf->HandlePacket(Up(crtp::ExtPose{1.f, 2.f, 1.5f, 0.f, 0.f, 0.f, 1.f}), t_ns, &out);
  EXPECT_TRUE(out.empty());
  cf->OnImu(Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, 9.81), t_ns + 2 * kMs);
}

TEST(VirtualCrazyflieProtocol, StartedBlockEmitsLogDataAtItsPeriod) {
  VirtualCrazyflie cf;
  const std::int64_t boot = 5 * kS;
  Localize(&cf, boot);
  crtp::LogCreateBlock create;
  create.block_id = 7;
  (void)create.entries.push_back(Entry("stateEstimate", "z"));
  (void)create.entries.push_back(Entry("pm", "vbat"));
  (void)create.entries.push_back(Entry("motor", "m1", 0x22));     // u16
  (void)create.entries.push_back(Entry("stateEstimate", "x", 0x71));  // stored float, sent u8
  const auto reply = Down<crtp::LogControlReply>(Ask(&cf, create, boot));
  EXPECT_EQ(reply.command, 6);
  EXPECT_EQ(reply.block_id, 7);
  EXPECT_EQ(reply.error_code, 0);
  const std::int64_t start = boot + 10 * kMs;
  const auto started = Down<crtp::LogControlReply>(Ask(&cf, crtp::LogStartBlock{7, 10}, start));
  EXPECT_EQ(started.command, 3);
  EXPECT_EQ(started.error_code, 0);

  Replies out;
  cf.CollectDue(start + 99 * kMs, &out);
  EXPECT_TRUE(out.empty()) << "not due before one period";
  cf.CollectDue(start + 100 * kMs, &out);
  ASSERT_EQ(out.size(), 1u);
  const auto data = Down<crtp::LogData>(out[0]);
  EXPECT_EQ(data.block_id, 7);
  EXPECT_EQ(data.timestamp_ms, 110u);  // ms since boot
  ASSERT_EQ(data.values.size(), 4u + 4u + 2u + 1u);
  EXPECT_NEAR(F32(data.values.data()), 1.5f, 0.01f);
  EXPECT_NEAR(F32(data.values.data() + 4), 4.1f, 1e-3f);
  EXPECT_EQ(data.values[8] | (data.values[9] << 8), 0);  // motors off
  EXPECT_EQ(data.values[10], 1);                         // x = 1 m as u8

  out.clear();
  cf.CollectDue(start + 150 * kMs, &out);
  EXPECT_TRUE(out.empty());
  cf.CollectDue(start + 200 * kMs, &out);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(Down<crtp::LogData>(out[0]).timestamp_ms, 210u);
  // A late collection gives one packet, not a burst, and keeps the phase.
  out.clear();
  cf.CollectDue(start + 450 * kMs, &out);
  EXPECT_EQ(out.size(), 1u);
  out.clear();
  cf.CollectDue(start + 499 * kMs, &out);
  EXPECT_TRUE(out.empty());
  cf.CollectDue(start + 500 * kMs, &out);
  EXPECT_EQ(out.size(), 1u);
  EXPECT_EQ(cf.counters().log_packets, 4u);

  // Stopped: silent.
  EXPECT_EQ(Down<crtp::LogControlReply>(Ask(&cf, crtp::LogStopBlock{7}, start)).error_code, 0);
  out.clear();
  cf.CollectDue(start + 2 * kS, &out);
  EXPECT_TRUE(out.empty());
}

TEST(VirtualCrazyflieProtocol, BatteryDrainsSlowlyFromFull) {
  VirtualCrazyflie cf;
  (void)cf.Step(0);
  EXPECT_DOUBLE_EQ(cf.BatteryVoltage(0), 4.1);
  const double after_min = cf.BatteryVoltage(60 * kS);
  EXPECT_LT(after_min, 4.1);
  EXPECT_GT(after_min, 4.0);
  EXPECT_DOUBLE_EQ(cf.BatteryVoltage(1000000 * kS), 3.0);  // never below empty
}

std::uint8_t ControlErrno(VirtualCrazyflie* cf, const crtp::Message& m) {
  return Down<crtp::LogControlReply>(Ask(cf, m)).error_code;
}

TEST(VirtualCrazyflieProtocol, LogControlAnswersWithTheFirmwaresErrnos) {
  VirtualCrazyflie cf;
  EXPECT_EQ(ControlErrno(&cf, crtp::LogStartBlock{3, 10}), ENOENT);
  EXPECT_EQ(ControlErrno(&cf, crtp::LogStopBlock{3}), ENOENT);
  EXPECT_EQ(ControlErrno(&cf, crtp::LogDeleteBlock{3}), ENOENT);
  crtp::LogAppendBlock append;
  append.block_id = 3;
  (void)append.entries.push_back(Entry("pm", "vbat"));
  EXPECT_EQ(ControlErrno(&cf, append), ENOENT);

  crtp::LogCreateBlock create;
  create.block_id = 1;
  (void)create.entries.push_back(Entry("pm", "vbat"));
  EXPECT_EQ(ControlErrno(&cf, create), 0);
  EXPECT_EQ(ControlErrno(&cf, create), EEXIST);

  // 7 floats are 28 bytes: the 7th does not fit in 26.
  crtp::LogCreateBlock big;
  big.block_id = 2;
  for (int i = 0; i < 7; ++i) (void)big.entries.push_back(Entry("stateEstimate", "x"));
  EXPECT_EQ(ControlErrno(&cf, big), E2BIG);

  crtp::LogCreateBlock unknown_var;
  unknown_var.block_id = 3;
  (void)unknown_var.entries.push_back(crtp::LogBlockEntry{0x77, 999});
  EXPECT_EQ(ControlErrno(&cf, unknown_var), ENOENT);

  // 16 blocks at most (1, 2 and 3 exist now).
  for (std::uint8_t id = 10; id < 23; ++id) {
    crtp::LogCreateBlock c;
    c.block_id = id;
    (void)c.entries.push_back(Entry("pm", "vbat"));
    EXPECT_EQ(ControlErrno(&cf, c), 0) << int{id};
  }
  crtp::LogCreateBlock one_more;
  one_more.block_id = 99;
  EXPECT_EQ(ControlErrno(&cf, one_more), ENOMEM);

  EXPECT_EQ(ControlErrno(&cf, crtp::LogDeleteBlock{1}), 0);
  EXPECT_EQ(ControlErrno(&cf, crtp::LogDeleteBlock{1}), ENOENT);
  EXPECT_EQ(ControlErrno(&cf, one_more), 0);  // a slot is free again
  EXPECT_EQ(ControlErrno(&cf, crtp::LogReset{}), 0);
  EXPECT_EQ(ControlErrno(&cf, crtp::LogStartBlock{99, 10}), ENOENT);  // reset deleted it

  // A command log.c does not know: answered ENOEXEC (the codec has no
  // struct for it, so the bytes are built here).
  crtp::Packet odd(crtp::MakeHeader(crtp::Port::kLog, 1));
  (void)odd.push_back(0x42);
  (void)odd.push_back(1);
  Replies out;
  cf.HandlePacket(odd, 0, &out);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0][0], 0x42);
  EXPECT_EQ(out[0][2], ENOEXEC);
}

TEST(VirtualCrazyflieProtocol, LogStartV2TakesMilliseconds) {
  VirtualCrazyflie cf;
  crtp::LogCreateBlock create;
  create.block_id = 4;
  (void)create.entries.push_back(Entry("pm", "vbat"));
  EXPECT_EQ(ControlErrno(&cf, create), 0);
  // CONTROL_START_BLOCK_V2 `08 id period_ms:u16` (not in the codec).
  crtp::Packet start(crtp::MakeHeader(crtp::Port::kLog, 1));
  for (std::uint8_t b : {std::uint8_t{8}, std::uint8_t{4}, std::uint8_t{25}, std::uint8_t{0}})
    (void)start.push_back(b);
  Replies out;
  cf.HandlePacket(start, 0, &out);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(Down<crtp::LogControlReply>(out[0]).error_code, 0);
  out.clear();
  cf.CollectDue(24 * kMs, &out);
  EXPECT_TRUE(out.empty());
  cf.CollectDue(25 * kMs, &out);
  EXPECT_EQ(out.size(), 1u);
}

crtp::ParamValue ReadParam(VirtualCrazyflie* cf, const char* group, const char* name) {
  const int id = FindParam(group, name);
  EXPECT_GE(id, 0);
  const auto r = Down<crtp::ParamReadReply>(
      Ask(cf, crtp::ParamReadRequest{static_cast<std::uint16_t>(id)}));
  EXPECT_EQ(r.id, id);
  EXPECT_EQ(r.status, 0);
  return r.value;
}

TEST(VirtualCrazyflieProtocol, ParamTocReadWriteAndSetByName) {
  VirtualCrazyflie cf;
  const auto info = Down<crtp::ParamTocInfo>(Ask(&cf, crtp::ParamTocInfoRequest{}));
  std::size_t n = 0;
  (void)ParamToc(&n);
  EXPECT_EQ(info.count, n);
  EXPECT_EQ(info.crc, ParamTocCrc());
  std::set<std::string> names;
  for (std::uint16_t i = 0; i < info.count; ++i) {
    const auto item = Down<crtp::ParamTocItem>(Ask(&cf, crtp::ParamTocItemRequest{i}));
    EXPECT_EQ(item.id, i);
    names.insert(std::string(item.group.view()) + "." + std::string(item.name.view()));
  }
  EXPECT_EQ(names.count("stabilizer.controller"), 1u);
  EXPECT_EQ(names.count("commander.enHighLevel"), 1u);
  EXPECT_EQ(names.count("sblimp.kv"), 1u);

  using crtp::ParamType;
  const auto controller = static_cast<std::uint16_t>(FindParam("stabilizer", "controller"));
  EXPECT_EQ(crtp::ParamAsUint(ParamType::kUint8, ReadParam(&cf, "stabilizer", "controller")).value(),
            0u);
  // Write by id: echoed, then read back.
  const auto one = crtp::MakeParamUint(ParamType::kUint8, 1).value();
  const auto echo = Down<crtp::ParamWriteReply>(Ask(&cf, crtp::ParamWriteRequest{controller, one}));
  EXPECT_EQ(echo.id, controller);
  EXPECT_EQ(echo.value, one);
  EXPECT_EQ(crtp::ParamAsUint(ParamType::kUint8, ReadParam(&cf, "stabilizer", "controller")).value(),
            1u);
  // Set by name.
  crtp::ParamSetByName set{N("stabilizer"), N("controller"), ParamType::kUint8,
                           crtp::MakeParamUint(ParamType::kUint8, 2).value()};
  auto r = Down<crtp::ParamSetByNameReply>(Ask(&cf, set));
  EXPECT_EQ(r.error_code, 0);
  EXPECT_EQ(r.name, N("controller"));
  EXPECT_EQ(crtp::ParamAsUint(ParamType::kUint8, ReadParam(&cf, "stabilizer", "controller")).value(),
            2u);
  // Type mismatch, unknown name, read-only.
  set.type = ParamType::kFloat;
  set.value = crtp::MakeParamFloat(ParamType::kFloat, 2).value();
  EXPECT_EQ(Down<crtp::ParamSetByNameReply>(Ask(&cf, set)).error_code, EINVAL);
  crtp::ParamSetByName nope{N("stabilizer"), N("nope"), ParamType::kUint8,
                            crtp::MakeParamUint(ParamType::kUint8, 1).value()};
  EXPECT_EQ(Down<crtp::ParamSetByNameReply>(Ask(&cf, nope)).error_code, ENOENT);
  crtp::ParamSetByName ro{N("firmware"), N("revision0"), ParamType::kUint32,
                          crtp::MakeParamUint(ParamType::kUint32, 1).value()};
  EXPECT_EQ(Down<crtp::ParamSetByNameReply>(Ask(&cf, ro)).error_code, EACCES);

  // Read-only write by id: no answer (param_logic.c); unknown id: `id ENOENT`.
  Replies out;
  cf.HandlePacket(Up(crtp::ParamWriteRequest{static_cast<std::uint16_t>(
                                                 FindParam("firmware", "revision0")),
                                             crtp::MakeParamUint(ParamType::kUint32, 9).value()}),
                  0, &out);
  EXPECT_TRUE(out.empty());
  const auto unknown = Down<crtp::ParamWriteReply>(Ask(&cf, crtp::ParamWriteRequest{500, one}));
  ASSERT_EQ(unknown.value.size(), 1u);
  EXPECT_EQ(unknown.value[0], ENOENT);
  const auto unknown_read = Down<crtp::ParamReadReply>(Ask(&cf, crtp::ParamReadRequest{500}));
  EXPECT_EQ(unknown_read.status, ENOENT);
}

TEST(VirtualCrazyflieProtocol, VelocityGainParamRetunesTheController) {
  VirtualCrazyflie cf;
  const auto kv = static_cast<std::uint16_t>(FindParam("sblimp", "kv"));
  EXPECT_NEAR(crtp::ParamAsFloat(crtp::ParamType::kFloat, ReadParam(&cf, "sblimp", "kv")).value(),
              0.18, 1e-6);
  (void)Ask(&cf, crtp::ParamWriteRequest{kv, crtp::MakeParamFloat(crtp::ParamType::kFloat, 0.3).value()});
  EXPECT_NEAR(cf.believed().gains.k_vxy_Nspm, 0.3, 1e-6);
  // Out of the gain table's range: echoed, not applied, counted.
  (void)Ask(&cf, crtp::ParamWriteRequest{kv, crtp::MakeParamFloat(crtp::ParamType::kFloat, -5).value()});
  EXPECT_NEAR(cf.believed().gains.k_vxy_Nspm, 0.3, 1e-6);
  EXPECT_EQ(cf.counters().param_rejected, 1u);
}

TEST(VirtualCrazyflieProtocol, UnknownAndMalformedPacketsAreCountedNeverAnswered) {
  VirtualCrazyflie cf;
  Replies out;
  crtp::Packet port1(crtp::MakeHeader(static_cast<crtp::Port>(1), 0));
  (void)port1.push_back(0);
  cf.HandlePacket(port1, 0, &out);
  EXPECT_TRUE(out.empty());
  EXPECT_EQ(cf.counters().rejected, 1u);
  EXPECT_EQ(cf.counters().unknown_port, 1u);

  crtp::Packet short_velocity = Up(crtp::VelocityWorld{0.1f, 0, 0, 0});
  crtp::Packet cut(short_velocity.header());
  for (int i = 0; i < 3; ++i) (void)cut.push_back(short_velocity[static_cast<std::size_t>(i)]);
  cf.HandlePacket(cut, 0, &out);
  EXPECT_TRUE(out.empty());
  EXPECT_EQ(cf.counters().rejected, 2u);
  EXPECT_EQ(cf.counters().unknown_port, 1u);
  EXPECT_EQ(cf.counters().count<crtp::VelocityWorld>(), 0u);

  // Random bytes: counted somewhere, never a crash.
  std::mt19937 rng(7);
  for (int i = 0; i < 20000; ++i) {
    std::uint8_t bytes[31];
    const std::size_t len = 1 + rng() % 31;
    for (std::size_t k = 0; k < len; ++k) bytes[k] = static_cast<std::uint8_t>(rng());
    const auto p = crtp::Packet::FromBytes(bytes, len);
    ASSERT_TRUE(p.ok());
    out.clear();
    cf.HandlePacket(p.value(), i * kMs, &out);
    if (i % 10 == 0) (void)cf.Step(i * kMs);
  }
  EXPECT_EQ(cf.counters().packets, 20002u);
}

TEST(VirtualCrazyflieProtocol, LegacyVersionRefusesNewTypesAndTakesLegacyOnes) {
  VirtualCrazyflieParams p;
  p.protocol_version = 8;
  VirtualCrazyflie cf(p);
  Replies out;
  cf.HandlePacket(Up(crtp::VelocityWorld{0.1f, 0, 0, 0}, 12), 0, &out);  // type 8
  EXPECT_EQ(cf.counters().count<crtp::VelocityWorld>(), 0u);
  EXPECT_EQ(cf.counters().rejected, 1u);
  cf.HandlePacket(Up(crtp::VelocityWorld{0.1f, 0, 0, 10}, 8), 0, &out);  // legacy type 1
  EXPECT_EQ(cf.counters().count<crtp::VelocityWorld>(), 1u);
  // The supervisor port is 12+; the legacy localization emergency stop works.
  cf.HandlePacket(Up(crtp::EmergencyStop{}, 12), 0, &out);
  EXPECT_EQ(cf.counters().rejected, 2u);
  EXPECT_EQ(cf.Step(0).stage, Stage::kFlying);
  cf.HandlePacket(Up(crtp::EmergencyStop{}, 8), 0, &out);  // port 6 ch 1 type 3
  EXPECT_EQ(cf.Step(1 * kMs).stage, Stage::kEmergencyStop);
  EXPECT_TRUE(out.empty());
}

TEST(VirtualCrazyflieProtocol, PackedLocalizationTakesOnlyOurItems) {
  VirtualCrazyflieParams p;
  p.radio_address_low_byte = 0x05;
  VirtualCrazyflie cf(p);
  cf.OnImu(Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, 9.81), 0);
  crtp::PackedExtPose poses;
  (void)poses.items.push_back(crtp::MakePackedPoseItem(0x04, 9, 9, 9, 0, 0, 0, 1).value());
  (void)poses.items.push_back(crtp::MakePackedPoseItem(0x05, 0.5, -0.25, 1.25, 0, 0, 0, 1).value());
  cf.HandleBroadcast(Up(poses), 1 * kMs);
  EXPECT_EQ(cf.counters().packed_items_for_others, 1u);
  cf.OnImu(Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, 9.81), 2 * kMs);
  core::EstimatorOutput est;
  ASSERT_TRUE(cf.estimator().Estimate(2 * kMs, &est).ok());
  EXPECT_NEAR(est.state.p_W_m.x(), 0.5, 1e-3);
  EXPECT_NEAR(est.state.p_W_m.y(), -0.25, 1e-3);
  EXPECT_NEAR(est.state.p_W_m.z(), 1.25, 1e-3);

  crtp::PackedExtPos positions;
  (void)positions.items.push_back(crtp::MakePackedPositionItem(0x05, 0.5, -0.25, 1.25).value());
  (void)positions.items.push_back(crtp::MakePackedPositionItem(0x06, 0, 0, 0).value());
  cf.HandleBroadcast(Up(positions), 3 * kMs);
  EXPECT_EQ(cf.counters().packed_items_for_others, 2u);
  EXPECT_EQ(cf.counters().pose_rejected, 0u);
  EXPECT_EQ(cf.counters().count<crtp::PackedExtPos>(), 1u);
}

TEST(VirtualCrazyflieProtocol, SupervisorStateAndArming) {
  VirtualCrazyflie cf;
  const auto arm = Down<crtp::ArmingReply>(Ask(&cf, crtp::ArmingRequest{true}));
  EXPECT_TRUE(arm.success);
  EXPECT_TRUE(arm.is_armed);
  auto state = Down<crtp::SupervisorState>(Ask(&cf, crtp::SupervisorStateRequest{}));
  EXPECT_TRUE(state.bitfield & 0x08);     // can fly
  EXPECT_FALSE(state.bitfield & 0x40);    // not locked
  Replies out;
  cf.HandlePacket(Up(crtp::EmergencyStop{}), 0, &out);
  state = Down<crtp::SupervisorState>(Ask(&cf, crtp::SupervisorStateRequest{}));
  EXPECT_TRUE(state.bitfield & 0x40);
  EXPECT_FALSE(state.bitfield & 0x08);
}

}  // namespace
}  // namespace sblimp::virtual_cf
