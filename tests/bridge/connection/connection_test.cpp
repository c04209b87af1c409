// Connection against an in-memory fake Crazyflie, in fake time: connect
// sequence, TOC cache, param writes, log blocks by name, telemetry decode,
// setpoint re-send, keepalive, legacy protocol encoding, loss and reconnect.

#include "sblimp/connection/connection.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "fake_crazyflie.h"
#include "sblimp/crtp/codec.h"

namespace sblimp::connection {
namespace {

namespace fs = std::filesystem;
using testing::FakeCrazyflie;
using testing::FakeLink;
using testing::Received;

constexpr std::int64_t kMs = 1000000;

class ConnectionTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    cache_dir_ = (fs::path(::testing::TempDir()) /
                  (std::string("sblimp_connection_") + info->name()))
                     .string();
    fs::remove_all(cache_dir_);
  }
  void TearDown() override { fs::remove_all(cache_dir_); }

  ConnectionOptions Opts() const {
    ConnectionOptions o;
    o.toc_cache_dir = cache_dir_;
    return o;
  }

  std::unique_ptr<Connection> Make(const ConnectionOptions& o) {
    auto c = std::make_unique<Connection>(o, [this]() {
      open_times_ms_.push_back(t_ms_);
      link::OpenedLink opened;
      if (fail_open_) {
        opened.error = "fake radio unplugged";
        return opened;
      }
      auto l = std::make_unique<FakeLink>(&cf_, link_has_acks_);
      link_ = l.get();
      opened.link = std::move(l);
      return opened;
    });
    c->set_imu_callback([this](const ImuSample& s) { imu_.push_back(s); });
    c->set_estimate_callback([this](const EstimateSample& s) { est_.push_back(s); });
    c->set_battery_callback([this](const BatterySample& s) { bat_.push_back(s); });
    c->set_state_callback([this](State s, const std::string&) {
      states_.push_back({t_ms_, s});
    });
    return c;
  }

  void Step(Connection& c, int step_ms = 5) {
    t_ms_ += step_ms;
    cf_.Advance(t_ms_);
    c.Poll(t_ms_ * kMs);
  }
  void RunFor(Connection& c, int ms, int step_ms = 5) {
    for (int t = 0; t < ms; t += step_ms) Step(c, step_ms);
  }
  bool RunUntil(Connection& c, const std::function<bool()>& done, int max_ms, int step_ms = 5) {
    for (int t = 0; t < max_ms; t += step_ms) {
      Step(c, step_ms);
      if (done()) return true;
    }
    return false;
  }
  bool Connect(Connection& c, int max_ms = 2000) {
    return RunUntil(c, [&] { return c.state() == State::kConnected; }, max_ms);
  }

  std::uint16_t LogId(const std::string& group, const std::string& name) const {
    for (std::size_t i = 0; i < cf_.log_toc.size(); ++i) {
      if (cf_.log_toc[i].group == group && cf_.log_toc[i].name == name) {
        return static_cast<std::uint16_t>(i);
      }
    }
    ADD_FAILURE() << "no " << group << "." << name;
    return 0;
  }

  std::string cache_dir_;
  FakeCrazyflie cf_;
  FakeLink* link_ = nullptr;
  bool fail_open_ = false;
  bool link_has_acks_ = true;  // false: the link is UDP-like
  std::int64_t t_ms_ = 1000;
  std::vector<std::int64_t> open_times_ms_;
  std::vector<ImuSample> imu_;
  std::vector<EstimateSample> est_;
  std::vector<BatterySample> bat_;
  std::vector<std::pair<std::int64_t, State>> states_;
};

// --- connect sequence --------------------------------------------------------

TEST_F(ConnectionTest, ConnectsInCflibOrder) {
  auto c = Make(Opts());
  ASSERT_TRUE(Connect(*c)) << c->status().reason;
  const Status s = c->status();
  EXPECT_EQ(s.protocol_version, 12);
  EXPECT_EQ(s.uri, "fake://0");
  EXPECT_TRUE(s.log_toc.known);
  EXPECT_EQ(s.log_toc.count, cf_.log_toc.size());
  EXPECT_EQ(s.log_toc.crc, cf_.log_crc);
  EXPECT_FALSE(s.log_toc.from_cache);
  EXPECT_EQ(s.param_toc.count, cf_.param_toc.size());
  EXPECT_EQ(s.param_toc.crc, cf_.param_crc);
  EXPECT_EQ(s.blocks_active, 4);
  EXPECT_TRUE(s.warnings.empty());
  EXPECT_EQ(s.counters.connects, 1u);
  EXPECT_EQ(s.counters.decode_errors, 0u);
  EXPECT_GE(s.link.rtt_s, 0.0);
  EXPECT_EQ(c->log_toc().items.size(), cf_.log_toc.size());

  // The order of the first request of each kind: probe, log TOC, param TOC,
  // log reset, blocks.
  auto first = [&](auto pred) {
    for (std::size_t i = 0; i < cf_.rx.size(); ++i) {
      if (cf_.rx[i].decoded && pred(cf_.rx[i].message)) return static_cast<int>(i);
    }
    return -1;
  };
  const int probe = first([](const crtp::Message& m) {
    return std::holds_alternative<crtp::ProtocolVersionRequest>(m);
  });
  const int log_info =
      first([](const crtp::Message& m) { return std::holds_alternative<crtp::LogTocInfoRequest>(m); });
  const int log_item =
      first([](const crtp::Message& m) { return std::holds_alternative<crtp::LogTocItemRequest>(m); });
  const int param_info = first(
      [](const crtp::Message& m) { return std::holds_alternative<crtp::ParamTocInfoRequest>(m); });
  const int reset =
      first([](const crtp::Message& m) { return std::holds_alternative<crtp::LogReset>(m); });
  const int create =
      first([](const crtp::Message& m) { return std::holds_alternative<crtp::LogCreateBlock>(m); });
  EXPECT_EQ(probe, 0);
  EXPECT_LT(probe, log_info);
  EXPECT_LT(log_info, log_item);
  EXPECT_LT(log_item, param_info);
  EXPECT_LT(param_info, reset);
  EXPECT_LT(reset, create);
  EXPECT_EQ(cf_.log_item_requests, static_cast<int>(cf_.log_toc.size()));
  EXPECT_EQ(cf_.param_item_requests, static_cast<int>(cf_.param_toc.size()));
  // No param write unless asked for.
  EXPECT_TRUE(cf_.Seen<crtp::ParamWriteRequest>().empty());
}

TEST_F(ConnectionTest, RoundTripTimeOfTheLastRequest) {
  cf_.reply_delay_ms = 20;  // e.g. a busy radio channel
  auto c = Make(Opts());
  ASSERT_TRUE(Connect(*c, 5000));
  EXPECT_NEAR(c->status().link.rtt_s, 0.020, 1e-9);
  // With a clock, the round trip is timed by it rather than by Poll's now.
  auto d = Make(Opts());
  std::int64_t fake_clock_ns = 0;
  d->set_clock([&] { return fake_clock_ns += 7 * kMs; });
  ASSERT_TRUE(Connect(*d, 5000));
  EXPECT_GT(d->status().link.rtt_s, 0.0);
  EXPECT_LT(d->status().link.rtt_s, 0.1);
}

TEST_F(ConnectionTest, StaleTocItemRepliesAreIgnored) {
  auto c = Make(Opts());
  Step(*c);  // probe, TOC info and the first items (max_packets_per_poll per Poll)
  ASSERT_EQ(c->state(), State::kConnecting);
  ASSERT_EQ(c->status().log_toc.known, false);
  crtp::LogTocItem stale{0, 7, FakeCrazyflie::N("bogus"), FakeCrazyflie::N("var")};
  cf_.Push(stale, 0);
  ASSERT_TRUE(Connect(*c));
  EXPECT_EQ(c->log_toc().items[0].group, cf_.log_toc[0].group);
  EXPECT_EQ(c->log_toc().Find("bogus.var"), nullptr);
  EXPECT_GE(c->status().counters.ignored_packets, 1u);
}

TEST_F(ConnectionTest, ProbeIsResentWhenUnanswered) {
  cf_.mute = true;
  ConnectionOptions o = Opts();
  o.link_timeout_ms = 5000;
  auto c = Make(o);
  RunFor(*c, 450);
  EXPECT_EQ(cf_.Seen<crtp::ProtocolVersionRequest>().size(), 3u);  // 0, 200, 400 ms
  cf_.mute = false;
  ASSERT_TRUE(Connect(*c));
  EXPECT_GE(c->status().counters.request_resends, 2u);
}

// --- TOC cache ---------------------------------------------------------------

TEST_F(ConnectionTest, SecondConnectionTakesTocsFromTheCache) {
  {
    auto c = Make(Opts());
    ASSERT_TRUE(Connect(*c));
  }
  EXPECT_TRUE(fs::exists(fs::path(cache_dir_) / "log-c0ffee01.toc"));
  EXPECT_TRUE(fs::exists(fs::path(cache_dir_) / "param-badc0de2.toc"));
  const int log_items = cf_.log_item_requests;
  const int param_items = cf_.param_item_requests;

  auto c = Make(Opts());
  ASSERT_TRUE(Connect(*c));
  EXPECT_EQ(cf_.log_item_requests, log_items);
  EXPECT_EQ(cf_.param_item_requests, param_items);
  const Status s = c->status();
  EXPECT_TRUE(s.log_toc.from_cache);
  EXPECT_TRUE(s.param_toc.from_cache);
  EXPECT_EQ(s.log_toc.items_requested, 0u);
  EXPECT_EQ(s.blocks_active, 4);
  EXPECT_EQ(c->log_toc().items.size(), cf_.log_toc.size());
}

TEST_F(ConnectionTest, CorruptCacheFileIsIgnoredAndRewritten) {
  {
    auto c = Make(Opts());
    ASSERT_TRUE(Connect(*c));
  }
  const fs::path file = fs::path(cache_dir_) / "log-c0ffee01.toc";
  {
    std::ofstream out(file, std::ios::trunc);
    out << "sblimp-toc 1\nkind log\ncrc 0xc0ffee01\ncount 23\n0 1 radio\n";  // cut short
  }
  const int log_items = cf_.log_item_requests;
  auto c = Make(Opts());
  ASSERT_TRUE(Connect(*c));
  const Status s = c->status();
  EXPECT_FALSE(s.log_toc.from_cache);
  EXPECT_TRUE(s.param_toc.from_cache);
  EXPECT_EQ(cf_.log_item_requests - log_items, static_cast<int>(cf_.log_toc.size()));
  ASSERT_FALSE(s.warnings.empty());
  EXPECT_NE(s.warnings[0].find("corrupt"), std::string::npos) << s.warnings[0];
  // Rewritten: it loads again.
  const auto reloaded = TocCache(cache_dir_).Load(TocKind::kLog, cf_.log_crc);
  ASSERT_TRUE(reloaded.has_value());
  EXPECT_EQ(reloaded->items.size(), cf_.log_toc.size());
}

TEST_F(ConnectionTest, ChangedCrcDownloadsAgain) {
  {
    auto c = Make(Opts());
    ASSERT_TRUE(Connect(*c));
  }
  cf_.log_crc = 0x12345678;  // new firmware build
  const int log_items = cf_.log_item_requests;
  auto c = Make(Opts());
  ASSERT_TRUE(Connect(*c));
  EXPECT_FALSE(c->status().log_toc.from_cache);
  EXPECT_EQ(cf_.log_item_requests - log_items, static_cast<int>(cf_.log_toc.size()));
}

TEST_F(ConnectionTest, TruncatedTocReplyIsACountedDecodeError) {
  cf_.truncate_log_item = 3;
  auto c = Make(Opts());
  ASSERT_TRUE(Connect(*c));
  const Status s = c->status();
  EXPECT_EQ(s.counters.decode_errors, 1u);
  EXPECT_FALSE(s.last_decode_error.empty());
  EXPECT_GE(s.counters.request_resends, 1u);
  EXPECT_EQ(c->log_toc().items.size(), cf_.log_toc.size());
  EXPECT_EQ(c->log_toc().items[3].name, cf_.log_toc[3].name);
}

// --- params ------------------------------------------------------------------

TEST_F(ConnectionTest, ControllerParamIsWrittenWithTocIdAndType) {
  ConnectionOptions o = Opts();
  o.controller = 2;  // Mellinger
  o.param_writes = {{"pid_rate.roll_kp", 250.5}, {"no.such", 1}, {"system.selftestPassed", 1}};
  auto c = Make(o);
  ASSERT_TRUE(Connect(*c));
  const auto writes = cf_.Seen<crtp::ParamWriteRequest>();
  ASSERT_EQ(writes.size(), 2u);
  const auto& w0 = std::get<crtp::ParamWriteRequest>(writes[0].message);
  EXPECT_EQ(w0.id, 4);  // stabilizer.controller's index in the fake param TOC
  ASSERT_EQ(w0.value.size(), 1u);  // uint8
  EXPECT_EQ(w0.value[0], 2);
  const auto& w1 = std::get<crtp::ParamWriteRequest>(writes[1].message);
  EXPECT_EQ(w1.id, 2);
  ASSERT_EQ(w1.value.size(), 4u);  // float
  float f = 0;
  std::memcpy(&f, w1.value.data(), 4);
  EXPECT_EQ(f, 250.5f);
  // Missing and read-only params are warnings, the connection goes on.
  const Status s = c->status();
  ASSERT_EQ(s.warnings.size(), 2u);
  EXPECT_NE(s.warnings[0].find("no.such"), std::string::npos);
  EXPECT_NE(s.warnings[1].find("read-only"), std::string::npos);
  EXPECT_EQ(s.blocks_active, 4);
}

TEST_F(ConnectionTest, ControllerParamThatDoesNotFitIsNotWritten) {
  cf_.param_toc[4].type = 0x00;  // int8 in this build
  ConnectionOptions o = Opts();
  o.param_writes = {{"stabilizer.controller", 300}};
  auto c = Make(o);
  ASSERT_TRUE(Connect(*c));
  EXPECT_TRUE(cf_.Seen<crtp::ParamWriteRequest>().empty());
  ASSERT_EQ(c->status().warnings.size(), 1u);
}

// --- log blocks --------------------------------------------------------------

TEST_F(ConnectionTest, BlocksAreCreatedByNameWithTocIds) {
  ConnectionOptions o = Opts();
  o.imu_period_ms = 20;
  auto c = Make(o);
  ASSERT_TRUE(Connect(*c));
  ASSERT_EQ(cf_.blocks.size(), 4u);
  auto ids = [&](std::uint8_t block) {
    std::vector<std::uint16_t> v;
    for (const auto& e : cf_.blocks.at(block).entries) {
      EXPECT_EQ(e.type, 0x77);  // float fetched as stored
      v.push_back(e.var_id);
    }
    return v;
  };
  EXPECT_EQ(ids(1), (std::vector<std::uint16_t>{LogId("acc", "x"), LogId("acc", "y"),
                                                LogId("acc", "z"), LogId("gyro", "x"),
                                                LogId("gyro", "y"), LogId("gyro", "z")}));
  EXPECT_EQ(ids(2), (std::vector<std::uint16_t>{
                        LogId("stateEstimate", "x"), LogId("stateEstimate", "y"),
                        LogId("stateEstimate", "z"), LogId("stateEstimate", "vx"),
                        LogId("stateEstimate", "vy"), LogId("stateEstimate", "vz")}));
  EXPECT_EQ(ids(3), (std::vector<std::uint16_t>{
                        LogId("stateEstimate", "qx"), LogId("stateEstimate", "qy"),
                        LogId("stateEstimate", "qz"), LogId("stateEstimate", "qw")}));
  EXPECT_EQ(ids(4), (std::vector<std::uint16_t>{LogId("pm", "vbat")}));
  EXPECT_EQ(cf_.blocks.at(1).period_ms, 20);
  EXPECT_EQ(cf_.blocks.at(2).period_ms, 50);
  EXPECT_EQ(cf_.blocks.at(4).period_ms, 500);
}

TEST_F(ConnectionTest, MissingVariableSkipsOnlyItsBlock) {
  cf_.log_toc[LogId("pm", "vbat")].name = "vbatMV";
  auto c = Make(Opts());
  ASSERT_TRUE(Connect(*c));
  const Status s = c->status();
  EXPECT_EQ(s.blocks_active, 3);
  EXPECT_FALSE(s.blocks[3].active);
  EXPECT_NE(s.blocks[3].reason.find("pm.vbat"), std::string::npos) << s.blocks[3].reason;
  ASSERT_EQ(s.warnings.size(), 1u);
  EXPECT_EQ(cf_.blocks.count(4), 0u);
}

TEST_F(ConnectionTest, BlockErrnoIsCheckedAndEexistIsOk) {
  cf_.create_errno[1] = 12;  // ENOMEM: imu refused
  cf_.create_errno[2] = 17;  // EEXIST: fine (the fake then has no block 2, start says ENOENT)
  auto c = Make(Opts());
  ASSERT_TRUE(Connect(*c));
  const Status s = c->status();
  EXPECT_FALSE(s.blocks[0].active);
  EXPECT_NE(s.blocks[0].reason.find("errno 12"), std::string::npos);
  // EEXIST on create went on to start; the fake's ENOENT on start is reported.
  EXPECT_FALSE(s.blocks[1].active);
  EXPECT_NE(s.blocks[1].reason.find("start refused, errno 2"), std::string::npos)
      << s.blocks[1].reason;
  EXPECT_TRUE(s.blocks[2].active);
  EXPECT_TRUE(s.blocks[3].active);
  EXPECT_EQ(s.blocks_active, 2);
}

// --- telemetry ---------------------------------------------------------------

TEST_F(ConnectionTest, TelemetryDecodesValuesAndUnwraps24BitTimestamps) {
  cf_.ts_offset_ms = 0xFFFFFF - 300;  // the firmware tick wraps 300 ms after t = 0
  cf_.ts_offset_ms -= 1000;           // (the test clock starts at 1000 ms)
  auto c = Make(Opts());
  ASSERT_TRUE(Connect(*c));
  RunFor(*c, 1000);
  ASSERT_GE(imu_.size(), 90u);
  const ImuSample& s = imu_.back();
  EXPECT_EQ(s.accel_g[0], 0.01f);
  EXPECT_EQ(s.accel_g[1], -0.02f);
  EXPECT_EQ(s.accel_g[2], 1.0f);
  EXPECT_EQ(s.gyro_dps[0], 10.5f);
  EXPECT_EQ(s.gyro_dps[1], -20.25f);
  EXPECT_EQ(s.gyro_dps[2], 30.0f);
  EXPECT_EQ(s.host_ns, t_ms_ * kMs);
  // Unwrapped: strictly 10 ms apart, across the wrap.
  bool wrapped = false;
  for (std::size_t i = 1; i < imu_.size(); ++i) {
    EXPECT_EQ(imu_[i].firmware_ms - imu_[i - 1].firmware_ms, 10) << i;
    wrapped |= imu_[i].firmware_ms > 0xFFFFFF;
  }
  EXPECT_TRUE(wrapped);

  ASSERT_GE(est_.size(), 15u);
  const EstimateSample& e = est_.back();
  EXPECT_TRUE(e.has_position);
  EXPECT_TRUE(e.has_quaternion);
  EXPECT_EQ(e.p_m[0], 1.25f);
  EXPECT_EQ(e.p_m[1], -0.5f);
  EXPECT_EQ(e.p_m[2], 0.75f);
  EXPECT_EQ(e.v_mps[0], 0.1f);
  EXPECT_EQ(e.v_mps[1], 0.2f);
  EXPECT_EQ(e.v_mps[2], -0.3f);
  EXPECT_EQ(e.q_xyzw[2], 0.70710677f);
  EXPECT_EQ(e.q_xyzw[3], 1.0f);
  EXPECT_EQ(e.position_firmware_ms, e.firmware_ms);  // same period, same tick

  ASSERT_GE(bat_.size(), 2u);
  EXPECT_EQ(bat_.back().vbat_V, 3.95f);
  const Status st = c->status();
  EXPECT_EQ(st.counters.log_packets, imu_.size() + 2 * est_.size() + bat_.size());
  EXPECT_EQ(st.counters.decode_errors, 0u);
}

TEST_F(ConnectionTest, IntegerLogVariablesAreDecodedByTocType) {
  cf_.log_toc[LogId("pm", "vbat")].type = 2;  // uint16 in this build
  cf_.log_toc[LogId("pm", "vbat")].value = 4012;
  auto c = Make(Opts());
  ASSERT_TRUE(Connect(*c));
  RunFor(*c, 1100);
  EXPECT_EQ(cf_.blocks.at(4).entries[0].type, 0x22);
  ASSERT_FALSE(bat_.empty());
  EXPECT_EQ(bat_.back().vbat_V, 4012.0f);
}

TEST_F(ConnectionTest, LogDataOfTheWrongSizeIsADecodeError) {
  auto c = Make(Opts());
  ASSERT_TRUE(Connect(*c));
  crtp::LogData d;
  d.block_id = 4;  // battery: 4 bytes
  d.values.push_back(1);
  cf_.Push(d);
  Step(*c);
  EXPECT_EQ(c->status().counters.decode_errors, 1u);
  EXPECT_TRUE(bat_.empty() || bat_.back().vbat_V == 3.95f);
}

// --- setpoints, keepalive --------------------------------------------------------

TEST_F(ConnectionTest, SetpointIsResentWhileValidThenStops) {
  auto c = Make(Opts());
  ASSERT_TRUE(Connect(*c));
  const std::int64_t t0 = t_ms_;
  ASSERT_TRUE(c->SendSetpoint(crtp::VelocityWorld{0.1f, -0.2f, 0.05f, 10}, t0 * kMs, 350 * kMs));
  RunFor(*c, 1000);
  const auto sent = cf_.Seen<crtp::VelocityWorld>();
  ASSERT_EQ(sent.size(), 4u);  // t0, +100, +200, +300; not after +350
  for (std::size_t i = 0; i < sent.size(); ++i) {
    EXPECT_EQ(sent[i].t_ms, t0 + 100 * static_cast<std::int64_t>(i));
  }
  // cflib-exact bytes at protocol 12.
  EXPECT_EQ(sent[0].packet.header(), 0x7C);
  EXPECT_EQ(sent[0].packet[0], 8);
  const Status s = c->status();
  EXPECT_EQ(s.counters.setpoints_sent, 1u);
  EXPECT_EQ(s.counters.setpoint_resends, 3u);
}

TEST_F(ConnectionTest, ANewerSetpointReplacesTheOld) {
  auto c = Make(Opts());
  ASSERT_TRUE(Connect(*c));
  ASSERT_TRUE(c->SendSetpoint(crtp::VelocityWorld{1, 0, 0, 0}, t_ms_ * kMs, 1000 * kMs));
  RunFor(*c, 50);
  ASSERT_TRUE(c->SendSetpoint(crtp::Stop{}, t_ms_ * kMs, 1000 * kMs));
  RunFor(*c, 300);
  EXPECT_EQ(cf_.Seen<crtp::VelocityWorld>().size(), 1u);
  EXPECT_EQ(cf_.Seen<crtp::Stop>().size(), 4u);  // +0, +100, +200, +300
}

TEST_F(ConnectionTest, SetpointsAreRefusedBeforeTheProbeAndWhenNotFinite) {
  cf_.mute = true;
  auto c = Make(Opts());
  Step(*c);
  EXPECT_FALSE(c->SendSetpoint(crtp::Stop{}, t_ms_ * kMs, 100 * kMs));
  cf_.mute = false;
  ASSERT_TRUE(Connect(*c));
  EXPECT_FALSE(c->SendSetpoint(crtp::VelocityWorld{NAN, 0, 0, 0}, t_ms_ * kMs, 100 * kMs));
  EXPECT_FALSE(c->SendSetpoint(crtp::LogTocInfo{}, t_ms_ * kMs, 100 * kMs));  // downlink type
  EXPECT_EQ(c->status().counters.setpoints_rejected, 3u);
}

TEST_F(ConnectionTest, KeepaliveNullPacketWhenIdle) {
  auto c = Make(Opts());
  ASSERT_TRUE(Connect(*c));
  const int before = cf_.nulls;
  const std::size_t rx_before = cf_.rx.size();
  RunFor(*c, 1000);
  // Only null packets went up, every 250 ms.
  EXPECT_EQ(cf_.nulls - before, 4);
  EXPECT_EQ(cf_.rx.size() - rx_before, 4u);
  EXPECT_EQ(c->status().counters.keepalives, static_cast<std::uint64_t>(cf_.nulls));
  // Setpoints being re-sent are traffic enough: no null packets meanwhile.
  ASSERT_TRUE(c->SendSetpoint(crtp::Stop{}, t_ms_ * kMs, 1000 * kMs));
  const int during = cf_.nulls;
  RunFor(*c, 900);
  EXPECT_EQ(cf_.nulls, during);
}

TEST_F(ConnectionTest, QuietDownlinkIsPingedNotDeclaredLost) {
  ConnectionOptions o = Opts();
  o.log_imu = o.log_estimate = o.log_battery = false;  // nothing flows by itself
  auto c = Make(o);
  ASSERT_TRUE(Connect(*c));
  RunFor(*c, 3000);
  EXPECT_EQ(c->state(), State::kConnected);
  EXPECT_GE(c->status().counters.pings, 5u);
  EXPECT_EQ(c->status().counters.reconnects, 0u);
}

TEST_F(ConnectionTest, Protocol8GetsLegacyEncodings) {
  cf_.protocol_version = 8;
  auto c = Make(Opts());
  ASSERT_TRUE(Connect(*c));
  EXPECT_EQ(c->protocol_version(), 8);
  ASSERT_TRUE(c->SendSetpoint(crtp::VelocityWorld{0.1f, -0.2f, 0.05f, 10}, t_ms_ * kMs, 0));
  ASSERT_TRUE(c->SendEmergencyStop());
  ASSERT_GE(cf_.rx.size(), 2u);
  const crtp::Packet& vw = cf_.rx[cf_.rx.size() - 2].packet;
  EXPECT_EQ(vw.header(), 0x7C);
  EXPECT_EQ(vw[0], 1);  // legacy velocity_world type
  float yawrate = 0;
  std::memcpy(&yawrate, vw.data() + 13, 4);
  EXPECT_EQ(yawrate, -10.0f);  // cflib negates the legacy yaw rate
  const crtp::Packet& estop = cf_.rx.back().packet;
  EXPECT_EQ(estop.port_number(), 6);  // localization, not the supervisor
  EXPECT_EQ(estop[0], 3);
  // valid_for 0: sent once.
  RunFor(*c, 300);
  EXPECT_EQ(cf_.Seen<crtp::VelocityWorld>().size(), 1u);
}

TEST_F(ConnectionTest, EmergencyStopUsesTheSupervisorAndClearsTheSetpoint) {
  auto c = Make(Opts());
  ASSERT_TRUE(Connect(*c));
  ASSERT_TRUE(c->SendSetpoint(crtp::VelocityWorld{1, 0, 0, 0}, t_ms_ * kMs, 1000 * kMs));
  ASSERT_TRUE(c->SendEmergencyStop());
  EXPECT_EQ(cf_.rx.back().packet.port_number(), 9);
  RunFor(*c, 500);
  EXPECT_EQ(cf_.Seen<crtp::VelocityWorld>().size(), 1u);
  ASSERT_TRUE(c->SendNow(crtp::ExtPos{1, 2, 0.5f}));
  EXPECT_EQ(cf_.rx.back().packet.header(), 0x6C);
  EXPECT_EQ(c->status().counters.sent_now, 2u);
}

// A radio retries the e-stop until acked; a UDP datagram may be lost (a
// starved SITL firmware dropped one and its motors ran on), so there Poll
// repeats it every 20 ms for 200 ms, setpoints sent meanwhile or not.
TEST_F(ConnectionTest, EmergencyStopIsRepeatedOnlyOnALinkWithoutAcks) {
  for (const bool acks : {true, false}) {
    SCOPED_TRACE(acks ? "radio" : "udp");
    link_has_acks_ = acks;
    cf_.rx.clear();
    auto c = Make(Opts());
    ASSERT_TRUE(Connect(*c));
    const auto supervisor_packets = [&] {
      std::size_t n = 0;
      for (const auto& r : cf_.rx) n += r.packet.port_number() == 9;
      return n;
    };
    const std::size_t before = supervisor_packets();
    ASSERT_TRUE(c->SendEmergencyStop());
    for (int t = 0; t < 400; t += 5) {
      if (t % 100 == 0) c->SendSetpoint(crtp::VelocityWorld{0, 0, 0.1f, 0}, t_ms_ * kMs, 300 * kMs);
      Step(*c);
    }
    const std::size_t sent = supervisor_packets() - before;
    if (acks) {
      EXPECT_EQ(sent, 1u);
      EXPECT_EQ(c->status().counters.estop_resends, 0u);
    } else {
      EXPECT_GE(sent, 9u);  // 200 ms / 20 ms, the first included
      EXPECT_LE(sent, 11u);
      EXPECT_EQ(c->status().counters.estop_resends, sent - 1);
    }
  }
}

TEST_F(ConnectionTest, EmergencyStopBeforeTheProbeSendsBothForms) {
  cf_.mute = true;
  auto c = Make(Opts());
  Step(*c);
  ASSERT_EQ(c->protocol_version(), -1);
  const std::size_t n = cf_.rx.size();
  ASSERT_TRUE(c->SendEmergencyStop());
  ASSERT_EQ(cf_.rx.size(), n + 2);
  EXPECT_EQ(cf_.rx[n].packet.port_number(), 9);
  EXPECT_EQ(cf_.rx[n + 1].packet.port_number(), 6);
}

TEST_F(ConnectionTest, ConsoleTextReachesItsCallback) {
  auto c = Make(Opts());
  std::string text;
  c->set_console_callback([&](std::string_view t) { text += t; });
  ASSERT_TRUE(Connect(*c));
  crtp::ConsoleText m;
  for (char ch : std::string("SYS: hi\n")) m.text.push_back(static_cast<std::uint8_t>(ch));
  cf_.Push(m, 0);
  Step(*c);
  EXPECT_EQ(text, "SYS: hi\n");
}

// --- loss and reconnect ------------------------------------------------------------

TEST_F(ConnectionTest, SilenceIsLostThenReconnectsWithBackoffFromTheCache) {
  auto c = Make(Opts());
  ASSERT_TRUE(Connect(*c));
  const int log_items = cf_.log_item_requests;
  ASSERT_TRUE(c->SendSetpoint(crtp::Stop{}, t_ms_ * kMs, 60000 * kMs));

  cf_.mute = true;
  const std::int64_t muted_at = t_ms_;
  ASSERT_TRUE(RunUntil(*c, [&] { return c->state() == State::kLost; }, 2000));
  EXPECT_NEAR(static_cast<double>(t_ms_ - muted_at), 1000, 10);
  EXPECT_NE(c->status().reason.find("no downlink packet"), std::string::npos);
  EXPECT_EQ(c->status().blocks_active, 0);
  const std::size_t opens_before = open_times_ms_.size();
  const std::int64_t lost_at = t_ms_;

  RunFor(*c, 12000);  // still silent: reopen attempts back off
  const std::vector<std::int64_t> opens(open_times_ms_.begin() + opens_before,
                                        open_times_ms_.end());
  ASSERT_GE(opens.size(), 4u);
  EXPECT_NEAR(static_cast<double>(opens[0] - lost_at), 500, 10);
  // Each attempt dies of silence after 1000 ms, then waits 1, 2, 4, 4 s.
  EXPECT_NEAR(static_cast<double>(opens[1] - opens[0]), 1000 + 1000, 10);
  EXPECT_NEAR(static_cast<double>(opens[2] - opens[1]), 1000 + 2000, 10);
  EXPECT_NEAR(static_cast<double>(opens[3] - opens[2]), 1000 + 4000, 10);
  if (opens.size() > 4) {
    EXPECT_NEAR(static_cast<double>(opens[4] - opens[3]), 1000 + 4000, 10);
  }

  cf_.mute = false;
  ASSERT_TRUE(RunUntil(*c, [&] { return c->state() == State::kConnected; }, 10000));
  const Status s = c->status();
  EXPECT_EQ(s.counters.reconnects, 1u);
  EXPECT_EQ(s.counters.connects, 2u);
  EXPECT_GE(s.counters.reconnect_attempts, 4u);
  EXPECT_TRUE(s.log_toc.from_cache);
  EXPECT_TRUE(s.param_toc.from_cache);
  EXPECT_EQ(cf_.log_item_requests, log_items);
  EXPECT_EQ(s.blocks_active, 4);
  // Telemetry flows again.
  const std::size_t n = imu_.size();
  RunFor(*c, 200);
  EXPECT_GT(imu_.size(), n);
}

TEST_F(ConnectionTest, RebootThatKeepsAnsweringIsLostByItsStalledLogThenReconnects) {
  auto c = Make(Opts());
  ASSERT_TRUE(Connect(*c));
  ASSERT_EQ(c->status().blocks_active, 4);
  RunFor(*c, 200);
  ASSERT_FALSE(imu_.empty());

  // A reboot: the blocks are gone, the link still answers (pings, probes).
  cf_.blocks.clear();
  const std::int64_t rebooted_at = t_ms_;
  ASSERT_TRUE(RunUntil(*c, [&] { return c->state() == State::kLost; }, 3000));
  EXPECT_NEAR(static_cast<double>(t_ms_ - rebooted_at), 1000, 20);
  EXPECT_NE(c->status().reason.find("no log record"), std::string::npos) << c->status().reason;
  EXPECT_EQ(c->status().counters.log_stalls, 1u);

  // The reconnect creates the blocks again, and telemetry flows.
  ASSERT_TRUE(RunUntil(*c, [&] { return c->state() == State::kConnected; }, 5000));
  EXPECT_EQ(c->status().counters.reconnects, 1u);
  EXPECT_EQ(c->status().blocks_active, 4);
  const std::size_t n = imu_.size();
  RunFor(*c, 200);
  EXPECT_GT(imu_.size(), n);
  EXPECT_EQ(c->status().counters.log_stalls, 1u);
}

TEST_F(ConnectionTest, NoStallCheckWithoutBlocksOrWhenOff) {
  ConnectionOptions none = Opts();
  none.log_imu = none.log_estimate = none.log_battery = false;  // pinged, never stalled
  auto c = Make(none);
  ASSERT_TRUE(Connect(*c));
  RunFor(*c, 3000);
  EXPECT_EQ(c->state(), State::kConnected);
  EXPECT_EQ(c->status().counters.log_stalls, 0u);
}

TEST_F(ConnectionTest, LinkLostFlagAndFailingOpensAreHandled) {
  auto c = Make(Opts());
  ASSERT_TRUE(Connect(*c));
  fail_open_ = true;
  link_->lost_ = true;
  Step(*c);
  EXPECT_EQ(c->state(), State::kLost);
  EXPECT_NE(c->status().reason.find("lost"), std::string::npos);
  RunFor(*c, 2000);
  EXPECT_EQ(c->state(), State::kLost);
  EXPECT_NE(c->status().reason.find("fake radio unplugged"), std::string::npos);
  EXPECT_FALSE(c->SendSetpoint(crtp::Stop{}, t_ms_ * kMs, 100 * kMs));
  EXPECT_FALSE(c->SendNow(crtp::Stop{}));
  fail_open_ = false;
  ASSERT_TRUE(RunUntil(*c, [&] { return c->state() == State::kConnected; }, 10000));
  EXPECT_EQ(c->status().counters.reconnects, 1u);
}

TEST_F(ConnectionTest, OldProtocolIsRefusedWithAReason) {
  cf_.protocol_version = 3;
  auto c = Make(Opts());
  RunFor(*c, 100);
  EXPECT_EQ(c->state(), State::kLost);
  EXPECT_NE(c->status().reason.find("protocol version 3"), std::string::npos);
}

TEST_F(ConnectionTest, StartsFromAnOpenLink) {
  auto l = std::make_unique<FakeLink>(&cf_);
  Connection c(Opts(), std::move(l), nullptr);
  ASSERT_TRUE(Connect(c));
  EXPECT_TRUE(open_times_ms_.empty());
}

TEST_F(ConnectionTest, LinkQualityFromCounterSnapshots) {
  auto c = Make(Opts());
  ASSERT_TRUE(Connect(*c));
  RunFor(*c, 2100);
  const Status s = c->status();
  EXPECT_DOUBLE_EQ(s.link.ack_rate, 1.0);
  EXPECT_EQ(s.link.retries, 0u);
  EXPECT_GT(s.link.counters.packets_received, 0u);
}

// --- options -------------------------------------------------------------------------

TEST(ConnectionOptionsTest, DefaultsAreValid) {
  const ConnectionOptions o;
  EXPECT_EQ(o.Validate(), "");
  EXPECT_EQ(o.imu_period_ms, 10);
  EXPECT_EQ(o.estimate_period_ms, 50);
  EXPECT_EQ(o.battery_period_ms, 500);
  EXPECT_EQ(o.setpoint_resend_ms, 100);
  EXPECT_EQ(o.keepalive_ms, 250);
  EXPECT_EQ(o.link_timeout_ms, 1000);
  EXPECT_EQ(o.log_stall_ms, 1000);
  EXPECT_EQ(o.reconnect_backoff_ms, 500);
  EXPECT_EQ(o.reconnect_backoff_max_ms, 4000);
}

TEST(ConnectionOptionsTest, EachBadFieldIsNamed) {
  struct Case {
    std::function<void(ConnectionOptions&)> spoil;
    const char* field;
  };
  const Case cases[] = {
      {[](ConnectionOptions& o) { o.controller = 6; }, "controller"},
      {[](ConnectionOptions& o) { o.controller = -2; }, "controller"},
      {[](ConnectionOptions& o) { o.imu_period_ms = 5; }, "imu_period_ms"},
      {[](ConnectionOptions& o) { o.estimate_period_ms = 3000; }, "estimate_period_ms"},
      {[](ConnectionOptions& o) { o.battery_period_ms = 0; }, "battery_period_ms"},
      {[](ConnectionOptions& o) { o.setpoint_resend_ms = 500; }, "setpoint_resend_ms"},
      {[](ConnectionOptions& o) { o.keepalive_ms = 0; }, "keepalive_ms"},
      {[](ConnectionOptions& o) { o.link_timeout_ms = 10; }, "link_timeout_ms"},
      {[](ConnectionOptions& o) { o.log_stall_ms = -1; }, "log_stall_ms"},
      {[](ConnectionOptions& o) { o.log_stall_ms = 900; }, "log_stall_ms"},  // battery 500 ms
      {[](ConnectionOptions& o) { o.reconnect_backoff_ms = -1; }, "reconnect_backoff_ms"},
      {[](ConnectionOptions& o) { o.reconnect_backoff_max_ms = 100; }, "reconnect_backoff_max_ms"},
      {[](ConnectionOptions& o) { o.request_timeout_ms = 0; }, "request_timeout_ms"},
      {[](ConnectionOptions& o) { o.request_retries = -1; }, "request_retries"},
      {[](ConnectionOptions& o) { o.receive_wait_ms = 50; }, "receive_wait_ms"},
      {[](ConnectionOptions& o) { o.max_packets_per_poll = 0; }, "max_packets_per_poll"},
      {[](ConnectionOptions& o) { o.param_writes = {{"nodot", 1}}; }, "param_writes[0]"},
      {[](ConnectionOptions& o) { o.param_writes = {{"a.b", NAN}}; }, "param_writes[0]"},
  };
  for (const Case& k : cases) {
    ConnectionOptions o;
    k.spoil(o);
    const std::string err = o.Validate();
    EXPECT_EQ(err.rfind(k.field, 0), 0u) << k.field << ": " << err;
    EXPECT_THROW(Connection(o, nullptr), std::invalid_argument) << k.field;
  }
}

}  // namespace
}  // namespace sblimp::connection
