// DecodeHeader, DecodeFrame and ComputeLatency on datagrams laid out byte by
// byte as docs/natnet.md sect. 2 and 4 describe: hand-written hex frames (one per
// supported version), frames from the test-side writer for every supported
// version, every truncation, absurd counts and the pitfalls docs/natnet.md lists.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "natnet_writer.h"
#include "sblimp/natnet/decoder.h"
#include "test_frames.h"

namespace sblimp::natnet {
namespace {

using testing::FixHeaderCount;
using testing::PatchI32;
using testing::WireFrame;
using testing::WireRigidBody;
using testing::Written;

constexpr Version V(std::uint8_t major, std::uint8_t minor) { return Version{major, minor, 0, 0}; }

// Test names: v30, v31, v40, v41, ...
std::string VersionName(const ::testing::TestParamInfo<Version>& param) {
  return "v" + std::to_string(param.param.major) + std::to_string(param.param.minor);
}

std::unique_ptr<Frame> NewFrame() { return std::make_unique<Frame>(); }

DecodeStatus Decode(const std::vector<std::uint8_t>& b, Version v, Frame* f) {
  return DecodeFrame(b.data(), b.size(), v, f);
}

// A frame with something in every section, so every skip path runs.
WireFrame RichFrame() {
  WireFrame f;
  f.frame_number = 123456;
  f.marker_sets = {{"blimp1", {{0.1f, 0.2f, 0.3f}, {0.4f, 0.5f, 0.6f}}}, {"all", {}}};
  f.unlabeled_markers = {{1, 2, 3}, {4, 5, 6}, {7, 8, 9}};
  WireRigidBody a;
  a.id = 1;
  a.x = 1.5f;
  a.y = -2.0f;
  a.z = 0.25f;
  a.qx = 0.0f;
  a.qy = 0.6f;
  a.qz = 0.0f;
  a.qw = 0.8f;
  a.mean_error = 0.0005f;
  a.params = 1;
  WireRigidBody b;
  b.id = 2;
  b.params = 0;  // not tracked
  f.rigid_bodies = {a, b};
  f.skeletons = {{3, {a, b, a}}, {4, {}}};
  f.assets = {{5, {a}, {{9, 1, 2, 3, 0.01f, 2, 0.001f}}}, {6, {}, {}}};
  f.labeled_markers = {{10, 1, 1, 1, 0.01f, 1, 0.0f}, {11, 2, 2, 2, 0.02f, 0x10, 0.0f}};
  f.force_plates = {{1, {{1.0f, 2.0f, 3.0f}, {}}}};
  f.devices = {{2, {{4.0f}}}, {3, {}}};
  f.timecode = 0x01020304;
  f.timecode_subframe = 5;
  f.timestamp_s = 3600.125;
  f.mid_exposure = 1'000'000;
  f.data_received = 1'020'000;
  f.transmit = 1'050'000;
  f.precision_s = 1700000000;
  f.precision_fraction = 123;
  f.params = kFrameRecording | kFrameModelListChanged;
  return f;
}

// ---------------------------------------------------------------------------
// The header (docs/natnet.md sect. 2).

TEST(NatNetHeader, ReadsIdAndCount) {
  const std::vector<std::uint8_t> b = {0x07, 0x00, 0x02, 0x00, 0xAA, 0xBB};
  MessageHeader h;
  ASSERT_TRUE(DecodeHeader(b.data(), b.size(), &h));
  EXPECT_EQ(h.message_id, 7);
  EXPECT_EQ(h.payload_bytes, 2);
}

TEST(NatNetHeader, ShorterThanFourBytesIsTruncated) {
  const std::vector<std::uint8_t> b = {0x07, 0x00, 0x00, 0x00};
  MessageHeader h;
  for (std::size_t len = 0; len < 4; ++len) {
    const DecodeStatus s = DecodeHeader(b.data(), len, &h);
    EXPECT_EQ(s.error(), DecodeError::kTruncated) << len;
    EXPECT_STREQ(s.field(), "header");
  }
  EXPECT_EQ(DecodeHeader(nullptr, 0, &h).error(), DecodeError::kTruncated);
}

TEST(NatNetHeader, DatagramShorterThanCountIsRefused) {
  // docs/natnet.md sect. 2: reject if len < 4 + count (PC41 never checks).
  const std::vector<std::uint8_t> b = {0x07, 0x00, 0x05, 0x00, 1, 2, 3, 4};
  MessageHeader h;
  const DecodeStatus s = DecodeHeader(b.data(), b.size(), &h);
  EXPECT_EQ(s.error(), DecodeError::kTruncated);
  EXPECT_STREQ(s.field(), "header.payload_bytes");
  EXPECT_EQ(s.offset(), 2u);
  EXPECT_EQ(s.value(), 5);
}

TEST(NatNetHeader, CountAboveNatNetMaximumIsRefused) {
  std::vector<std::uint8_t> b(4 + 65504, 0);
  b[0] = 7;
  b[2] = 0xE0;  // 65504 = 0xFFE0
  b[3] = 0xFF;
  MessageHeader h;
  EXPECT_EQ(DecodeHeader(b.data(), b.size(), &h).error(), DecodeError::kPayloadTooLarge);
  b[2] = 0xDF;  // 65503 is the maximum
  EXPECT_TRUE(DecodeHeader(b.data(), b.size(), &h));
}

TEST(NatNetHeader, BytesAfterThePayloadAreIgnored) {
  Written w = testing::WriteFrame(WireFrame(), false);
  w.bytes.push_back(0xEE);  // the header count still says 78
  const auto f = NewFrame();
  EXPECT_TRUE(Decode(w.bytes, V(3, 0), f.get()));
}

// ---------------------------------------------------------------------------
// The hand-written frames: one per supported version, bytes typed from
// docs/natnet.md sect. 4 (tests/bridge/natnet/frames/*.hex).

TEST(NatNetHandWrittenFrame, Version30OneBody) {
  const auto b = testing::LoadHexFrame("natnet30_one_body.hex");
  const auto f = NewFrame();
  ASSERT_TRUE(Decode(b, V(3, 0), f.get())) << Describe(Decode(b, V(3, 0), f.get()));
  EXPECT_EQ(f->frame_number, 42);
  EXPECT_EQ(f->timestamp_s, 1.5);
  EXPECT_EQ(f->mid_exposure_ticks, 1000u);
  EXPECT_EQ(f->data_received_ticks, 2000u);
  EXPECT_EQ(f->transmit_ticks, 3000u);
  EXPECT_FALSE(f->has_precision_timestamp);
  ASSERT_EQ(f->rigid_body_count, 1u);
  const RigidBody& rb = f->rigid_bodies[0];
  EXPECT_EQ(rb.id, 1);
  EXPECT_EQ(rb.p_M_m, (std::array<float, 3>{1.0f, 2.0f, 0.5f}));
  EXPECT_EQ(rb.q_MB_wxyz, (std::array<float, 4>{1.0f, 0.0f, 0.0f, 0.0f}));  // wire x,y,z,w
  EXPECT_EQ(rb.mean_error_m, 0.001f);
  EXPECT_TRUE(rb.tracking_valid);
  EXPECT_TRUE(rb.usable());
}

TEST(NatNetHandWrittenFrame, Version31TwoBodiesMarkerSetAndLabeledMarker) {
  const auto b = testing::LoadHexFrame("natnet31_two_bodies.hex");
  const auto f = NewFrame();
  ASSERT_TRUE(Decode(b, V(3, 1), f.get()));
  EXPECT_EQ(f->frame_number, 7);
  EXPECT_EQ(f->counts.marker_sets, 1);
  EXPECT_EQ(f->counts.labeled_markers, 1);
  EXPECT_EQ(f->timestamp_s, 12.25);
  EXPECT_TRUE(f->recording());
  EXPECT_FALSE(f->model_list_changed());
  ASSERT_EQ(f->rigid_body_count, 2u);
  const RigidBody& a = f->rigid_bodies[0];
  EXPECT_EQ(a.id, 3);
  EXPECT_EQ(a.p_M_m, (std::array<float, 3>{-1.0f, 0.25f, 3.0f}));
  EXPECT_FLOAT_EQ(a.q_MB_wxyz[0], std::sqrt(0.5f));
  EXPECT_FLOAT_EQ(a.q_MB_wxyz[2], std::sqrt(0.5f));
  EXPECT_TRUE(a.usable());
  const RigidBody& c = f->rigid_bodies[1];
  EXPECT_EQ(c.id, 4);
  EXPECT_FALSE(c.tracking_valid);
  EXPECT_FALSE(c.usable());
  // USB cameras: mid-exposure 0, so no system latency, software latency only.
  const auto l = ComputeLatency(*f, 1000);
  ASSERT_TRUE(l);
  EXPECT_DOUBLE_EQ(l->software_s, 0.1);
  EXPECT_FALSE(l->has_system);
}

TEST(NatNetHandWrittenFrame, Version40SkeletonAndForcePlateAreSkipped) {
  const auto b = testing::LoadHexFrame("natnet40_skeleton_forceplate.hex");
  const auto f = NewFrame();
  ASSERT_TRUE(Decode(b, V(4, 0), f.get()));
  EXPECT_EQ(f->frame_number, 1000);
  EXPECT_EQ(f->counts.skeletons, 1);
  EXPECT_EQ(f->counts.force_plates, 1);
  EXPECT_EQ(f->timestamp_s, 100.125);
  ASSERT_EQ(f->rigid_body_count, 1u);  // the bone is not a rigid body
  EXPECT_EQ(f->rigid_bodies[0].id, 10);
  EXPECT_EQ(f->rigid_bodies[0].p_M_m, (std::array<float, 3>{1.25f, -0.5f, 2.0f}));
  const auto l = ComputeLatency(*f, 10000);
  ASSERT_TRUE(l);
  EXPECT_DOUBLE_EQ(l->software_s, 1.0);
  ASSERT_TRUE(l->has_system);
  EXPECT_DOUBLE_EQ(l->system_s, 2.0);
}

TEST(NatNetHandWrittenFrame, Version41AssetAndPrecisionTimestamp) {
  const auto b = testing::LoadHexFrame("natnet41_asset.hex");
  const auto f = NewFrame();
  ASSERT_TRUE(Decode(b, V(4, 1), f.get()));
  EXPECT_EQ(f->frame_number, 99);
  EXPECT_EQ(f->counts.assets, 1);
  EXPECT_EQ(f->timestamp_s, 2.75);
  EXPECT_TRUE(f->has_precision_timestamp);
  EXPECT_EQ(f->precision_timestamp_s, 0x12345678u);
  EXPECT_EQ(f->precision_timestamp_fraction, 0x80000000u);
  EXPECT_TRUE(f->bitstream_changed());
  EXPECT_FALSE(f->edit_mode());
  ASSERT_EQ(f->rigid_body_count, 1u);  // the asset's body is not a top-level body
  EXPECT_EQ(f->rigid_bodies[0].id, 7);
  EXPECT_EQ(f->rigid_bodies[0].p_M_m, (std::array<float, 3>{0.5f, 1.0f, 3.0f}));
  EXPECT_TRUE(f->rigid_bodies[0].usable());
}

TEST(NatNetHandWrittenFrame, SharedV3LayoutDecodesUnderEveryV3Version) {
  // docs/natnet.md sect. 4: 3.0, 3.1 and 4.0 share one layout.
  for (const char* name :
       {"natnet30_one_body.hex", "natnet31_two_bodies.hex", "natnet40_skeleton_forceplate.hex"}) {
    const auto b = testing::LoadHexFrame(name);
    for (Version v : {V(3, 0), V(3, 1), V(4, 0)}) {
      const auto f = NewFrame();
      EXPECT_TRUE(Decode(b, v, f.get())) << name << " as " << FormatVersion(v);
    }
  }
}

TEST(NatNetHandWrittenFrame, WrongVersionIsRefusedNotMisread) {
  // The reference Python client decodes 4.1 frames as 4.0 and fails silently
  // (docs/natnet.md sect. 7); here either direction is an error.
  const auto f = NewFrame();
  const auto v41 = testing::LoadHexFrame("natnet41_asset.hex");
  for (Version v : {V(3, 0), V(3, 1), V(4, 0)}) EXPECT_FALSE(Decode(v41, v, f.get()));
  for (const char* name :
       {"natnet30_one_body.hex", "natnet31_two_bodies.hex", "natnet40_skeleton_forceplate.hex"}) {
    const auto v3 = testing::LoadHexFrame(name);
    EXPECT_FALSE(Decode(v3, V(4, 1), f.get())) << name;
    EXPECT_EQ(f->rigid_body_count, 0u);
  }
}

TEST(NatNetHandWrittenFrame, WriterProducesTheSameBytes) {
  // Cross-checks the test-side writer against the hand-typed bytes, so the
  // writer-built tests below test the layout docs/natnet.md gives.
  WireFrame a;
  a.frame_number = 42;
  a.rigid_bodies = {{1, 1.0f, 2.0f, 0.5f, 0, 0, 0, 1, 0.001f, 1}};
  a.timestamp_s = 1.5;
  a.mid_exposure = 1000;
  a.data_received = 2000;
  a.transmit = 3000;
  EXPECT_EQ(testing::WriteFrame(a, false).bytes, testing::LoadHexFrame("natnet30_one_body.hex"));

  WireFrame d;
  d.frame_number = 99;
  const float h = std::sqrt(0.5f);
  d.rigid_bodies = {{7, 0.5f, 1.0f, 3.0f, 0, h, 0, h, 0.001f, 1}};
  d.assets = {{5, {{8, 0, 0, 0, 0, 0, 0, 1, 0, 1}}, {{9, 1, 1, 1, 0.01f, 0, 0}}}};
  d.timestamp_s = 2.75;
  d.mid_exposure = 1000;
  d.data_received = 2000;
  d.transmit = 3000;
  d.precision_s = 0x12345678;
  d.precision_fraction = 0x80000000;
  d.params = kFrameBitstreamChanged;
  EXPECT_EQ(testing::WriteFrame(d, true).bytes, testing::LoadHexFrame("natnet41_asset.hex"));
}

// ---------------------------------------------------------------------------
// Writer-built frames, for every supported version.

class NatNetEveryVersion : public ::testing::TestWithParam<Version> {
 protected:
  Version version() const { return GetParam(); }
  bool v41() const { return LayoutFor(GetParam()) == FrameLayout::kV41; }
  Written Write(const WireFrame& f) const { return testing::WriteFrame(f, v41()); }
};

INSTANTIATE_TEST_SUITE_P(Supported, NatNetEveryVersion,
                         ::testing::Values(V(3, 0), V(3, 1), V(4, 0), V(4, 1), V(4, 2), V(4, 3)),
                         VersionName);

TEST_P(NatNetEveryVersion, EmptyFrameHasTheDocumentedSizeAndNoBodies) {
  // docs/natnet.md sect. 4: empty payload 78 B (V3), 122 B (V41). Nothing
  // connected decodes to zero bodies, not an error.
  const Written w = Write(WireFrame());
  EXPECT_EQ(w.bytes.size() - 4, v41() ? 122u : 78u);
  const auto f = NewFrame();
  ASSERT_TRUE(Decode(w.bytes, version(), f.get()));
  EXPECT_EQ(f->rigid_body_count, 0u);
  EXPECT_EQ(f->has_precision_timestamp, v41());
}

TEST_P(NatNetEveryVersion, RichFrameKeepsRigidBodiesAndCountsTheRest) {
  const Written w = Write(RichFrame());
  const auto f = NewFrame();
  const DecodeStatus s = Decode(w.bytes, version(), f.get());
  ASSERT_TRUE(s) << Describe(s);
  EXPECT_EQ(f->frame_number, 123456);
  EXPECT_EQ(f->counts.marker_sets, 2);
  EXPECT_EQ(f->counts.unlabeled_markers, 3);
  EXPECT_EQ(f->counts.skeletons, 2);
  EXPECT_EQ(f->counts.assets, v41() ? 2 : 0);
  EXPECT_EQ(f->counts.labeled_markers, 2);
  EXPECT_EQ(f->counts.force_plates, 1);
  EXPECT_EQ(f->counts.devices, 2);
  EXPECT_EQ(f->timecode, 0x01020304u);
  EXPECT_EQ(f->timecode_subframe, 5u);
  EXPECT_EQ(f->timestamp_s, 3600.125);
  EXPECT_EQ(f->mid_exposure_ticks, 1'000'000u);
  EXPECT_EQ(f->data_received_ticks, 1'020'000u);
  EXPECT_EQ(f->transmit_ticks, 1'050'000u);
  EXPECT_EQ(f->precision_timestamp_s, v41() ? 1700000000u : 0u);
  EXPECT_TRUE(f->recording());
  EXPECT_TRUE(f->model_list_changed());
  EXPECT_FALSE(f->edit_mode());
  EXPECT_FALSE(f->bitstream_changed());
  ASSERT_EQ(f->rigid_body_count, 2u);
  const RigidBody& a = f->rigid_bodies[0];
  EXPECT_EQ(a.id, 1);
  EXPECT_EQ(a.p_M_m, (std::array<float, 3>{1.5f, -2.0f, 0.25f}));
  EXPECT_EQ(a.q_MB_wxyz, (std::array<float, 4>{0.8f, 0.0f, 0.6f, 0.0f}));
  EXPECT_EQ(a.mean_error_m, 0.0005f);
  EXPECT_EQ(a.params, 1u);
  EXPECT_TRUE(a.usable());
  EXPECT_EQ(f->rigid_bodies[1].id, 2);
  EXPECT_FALSE(f->rigid_bodies[1].tracking_valid);
}

TEST_P(NatNetEveryVersion, DatagramCutAtEveryLengthIsTruncated) {
  const Written w = Write(RichFrame());
  const auto f = NewFrame();
  for (std::size_t len = 0; len < w.bytes.size(); ++len) {
    const std::vector<std::uint8_t> cut(w.bytes.begin(),
                                        w.bytes.begin() + static_cast<std::ptrdiff_t>(len));
    const DecodeStatus s = Decode(cut, version(), f.get());
    EXPECT_EQ(s.error(), DecodeError::kTruncated) << "length " << len;
    EXPECT_EQ(f->rigid_body_count, 0u);
  }
}

TEST_P(NatNetEveryVersion, PayloadCutAtEveryByteOffsetIsRefused) {
  // The header is fixed up to the cut length, so the decoder has to find
  // the missing bytes inside the frame structure itself.
  for (const WireFrame& frame : {WireFrame(), RichFrame()}) {
    const Written w = Write(frame);
    const auto f = NewFrame();
    for (std::size_t len = 4; len < w.bytes.size(); ++len) {
      std::vector<std::uint8_t> cut(w.bytes.begin(),
                                    w.bytes.begin() + static_cast<std::ptrdiff_t>(len));
      FixHeaderCount(&cut);
      const DecodeStatus s = Decode(cut, version(), f.get());
      EXPECT_FALSE(s) << "payload cut to " << len - 4 << " bytes decoded";
      EXPECT_NE(s.error(), DecodeError::kNone);
      EXPECT_GE(s.offset(), 4u);
      EXPECT_LE(s.offset(), len);
      EXPECT_EQ(f->rigid_body_count, 0u);
    }
  }
}

TEST_P(NatNetEveryVersion, EveryByteSetToEveryExtremeNeverCrashes) {
  // Decoding must stay in bounds whatever a byte says (ASan/UBSan builds and
  // the fuzzer watch the reads; here we check that a result comes back and
  // that a success is self-consistent).
  const Written w = Write(RichFrame());
  const auto f = NewFrame();
  for (std::size_t i = 4; i < w.bytes.size(); ++i) {
    for (int value : {0x00, 0x7F, 0x80, 0xFF}) {
      std::vector<std::uint8_t> b = w.bytes;
      b[i] = static_cast<std::uint8_t>(value);
      if (Decode(b, version(), f.get())) {
        EXPECT_LE(f->rigid_body_count, kMaxRigidBodies);
      } else {
        EXPECT_EQ(f->rigid_body_count, 0u);
      }
    }
  }
}

TEST_P(NatNetEveryVersion, NegativeSectionCountIsNamed) {
  const Written w = Write(RichFrame());
  int checked = 0;
  for (const auto& [field, at] : w.at) {
    if (field.size() < 6 || field.compare(field.size() - 6, 6, ".count") != 0) continue;
    std::vector<std::uint8_t> b = w.bytes;
    PatchI32(&b, at, -1);
    const auto f = NewFrame();
    const DecodeStatus s = Decode(b, version(), f.get());
    EXPECT_EQ(s.error(), DecodeError::kNegativeCount) << field;
    EXPECT_EQ(s.field(), field);
    EXPECT_EQ(s.offset(), at) << field;
    EXPECT_EQ(s.value(), -1);
    ++checked;
  }
  EXPECT_EQ(checked, v41() ? 8 : 7);
}

TEST_P(NatNetEveryVersion, AbsurdSectionCountIsRefusedBeforeAnyLoop) {
  const Written w = Write(RichFrame());
  for (const auto& [field, at] : w.at) {
    if (field.size() < 6 || field.compare(field.size() - 6, 6, ".count") != 0) continue;
    for (std::int32_t absurd : {std::numeric_limits<std::int32_t>::max(), 1'000'000, 65504}) {
      std::vector<std::uint8_t> b = w.bytes;
      PatchI32(&b, at, absurd);
      const auto f = NewFrame();
      const DecodeStatus s = Decode(b, version(), f.get());
      EXPECT_EQ(s.error(), DecodeError::kCountExceedsData) << field << " = " << absurd;
      EXPECT_EQ(s.field(), field);
      EXPECT_EQ(s.offset(), at);
      EXPECT_EQ(s.value(), absurd);
    }
  }
}

TEST_P(NatNetEveryVersion, NestedAbsurdCountsAreRefused) {
  // Marker set markers, skeleton bones, asset bodies and markers, force
  // plate and device channels and samples: each count bounded by the bytes.
  struct Case {
    const char* field;
    WireFrame frame;
    std::size_t offset_in_section;  // from the start of the section's elements
  };
  std::vector<Case> cases;
  WireFrame ms;
  ms.marker_sets = {{"ab", {{1, 2, 3}}}};
  cases.push_back({"marker_sets.marker_count", ms, 3});
  WireFrame sk;
  sk.skeletons = {{1, {WireRigidBody()}}};
  cases.push_back({"skeletons.bone_count", sk, 4});
  WireFrame fp;
  fp.force_plates = {{1, {{1.0f, 2.0f}}}};
  cases.push_back({"force_plates.channel_count", fp, 4});
  cases.push_back({"force_plates.frame_count", fp, 8});
  WireFrame dv;
  dv.devices = {{1, {{1.0f}}}};
  cases.push_back({"devices.channel_count", dv, 4});
  cases.push_back({"devices.frame_count", dv, 8});
  if (v41()) {
    WireFrame as;
    as.assets = {{1, {WireRigidBody()}, {testing::WireMarker()}}};
    cases.push_back({"assets.rigid_body_count", as, 4});
    cases.push_back({"assets.marker_count", as, 8 + 38});
  }
  for (const Case& c : cases) {
    const Written w = Write(c.frame);
    const std::string field = c.field;
    const std::string section = field.substr(0, field.find('.'));
    const std::size_t elements_at = w.at.at(section + ".count") + (v41() ? 8 : 4);
    const std::size_t at = elements_at + c.offset_in_section;
    for (std::int32_t absurd : {std::numeric_limits<std::int32_t>::max(), -7}) {
      std::vector<std::uint8_t> b = w.bytes;
      PatchI32(&b, at, absurd);
      const auto f = NewFrame();
      const DecodeStatus s = Decode(b, version(), f.get());
      EXPECT_EQ(s.error(),
                absurd < 0 ? DecodeError::kNegativeCount : DecodeError::kCountExceedsData)
          << field << " = " << absurd;
      EXPECT_EQ(s.field(), field);
      EXPECT_EQ(s.offset(), at) << field;
    }
  }
}

TEST_P(NatNetEveryVersion, MoreRigidBodiesThanStorageIsRefusedNotCut) {
  WireFrame frame;
  for (std::int32_t i = 0; i < static_cast<std::int32_t>(kMaxRigidBodies); ++i)
    frame.rigid_bodies.push_back({i, 0, 0, 0, 0, 0, 0, 1, 0, 1});
  const auto f = NewFrame();
  ASSERT_TRUE(Decode(Write(frame).bytes, version(), f.get()));
  EXPECT_EQ(f->rigid_body_count, kMaxRigidBodies);
  for (std::size_t i = 0; i < kMaxRigidBodies; ++i) EXPECT_TRUE(f->rigid_bodies[i].usable());

  frame.rigid_bodies.push_back({999, 0, 0, 0, 0, 0, 0, 1, 0, 1});
  const Written w = Write(frame);
  const DecodeStatus s = Decode(w.bytes, version(), f.get());
  EXPECT_EQ(s.error(), DecodeError::kTooManyRigidBodies);
  EXPECT_EQ(s.offset(), w.at.at("rigid_bodies.count"));
  EXPECT_EQ(s.value(), static_cast<std::int64_t>(kMaxRigidBodies) + 1);
  EXPECT_EQ(f->rigid_body_count, 0u);
}

TEST_P(NatNetEveryVersion, NonZeroEndOfDataTagIsRefused) {
  WireFrame frame = RichFrame();
  frame.end_of_data = 0x12345678;
  const Written w = Write(frame);
  const auto f = NewFrame();
  const DecodeStatus s = Decode(w.bytes, version(), f.get());
  EXPECT_EQ(s.error(), DecodeError::kBadEndTag);
  EXPECT_EQ(s.offset(), w.at.at("end_of_data"));
  EXPECT_EQ(s.value(), 0x12345678);
}

TEST_P(NatNetEveryVersion, FrameParamsSitSixBytesBeforeThePayloadEnd) {
  // docs/natnet.md sect. 4 row 15: the end tag is in the byte count, so the
  // params are at count - 6 (what PC41 peeks at before decoding).
  const Written w = Write(RichFrame());
  EXPECT_EQ(w.at.at("params"), 4 + (w.bytes.size() - 4) - 6);
}

TEST_P(NatNetEveryVersion, BytesAfterTheEndTagInsideThePayloadAreRefused) {
  Written w = Write(RichFrame());
  w.bytes.push_back(0);
  FixHeaderCount(&w.bytes);
  const auto f = NewFrame();
  const DecodeStatus s = Decode(w.bytes, version(), f.get());
  EXPECT_EQ(s.error(), DecodeError::kTrailingBytes);
  EXPECT_EQ(s.value(), 1);
}

TEST_P(NatNetEveryVersion, NonFiniteOrNegativeTimestampIsRefused) {
  for (double t : {std::nan(""), std::numeric_limits<double>::infinity(),
                   -std::numeric_limits<double>::infinity(), -0.5}) {
    WireFrame frame = RichFrame();
    frame.timestamp_s = t;
    const Written w = Write(frame);
    const auto f = NewFrame();
    const DecodeStatus s = Decode(w.bytes, version(), f.get());
    EXPECT_EQ(s.error(), std::isfinite(t) ? DecodeError::kOutOfRange : DecodeError::kNonFinite)
        << t;
    EXPECT_STREQ(s.field(), "timestamp");
    EXPECT_EQ(s.offset(), w.at.at("timestamp"));
  }
}

TEST_P(NatNetEveryVersion, BadBodiesAreMarkedAndTheOthersStayUsable) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  WireFrame frame;
  frame.rigid_bodies = {
      {1, 0, 0, 0, 0, 0, 0, 1, 0, 1},          // fine
      {2, nan, 0, 0, 0, 0, 0, 1, 0, 1},        // NaN position
      {3, 0, 0, 0, 0, 0, inf, 1, 0, 1},        // infinite quaternion
      {4, 0, 0, 0, 0, 0, 0, 1, nan, 1},        // NaN mean error
      {5, 0, 0, 0, 0, 0, 0, 0.5f, 0, 1},       // |q| = 0.5
      {6, 0, 0, 0, 0, 0, 0, 0, 0, 0},          // untracked, zero quaternion
      {7, 0, 0, 0, 0, 0, 0, 1, 0, 1},          // duplicate id ...
      {7, 1, 1, 1, 0, 0, 0, 1, 0, 1},          // ... both marked
      {8, 0, 0, 0, 1e20f, 1e20f, 0, 0, 0, 1},  // |q|^2 overflows f32
  };
  const auto f = NewFrame();
  ASSERT_TRUE(Decode(Write(frame).bytes, version(), f.get()));
  ASSERT_EQ(f->rigid_body_count, 9u);
  const BodyIssue expected[] = {
      BodyIssue::kNone,        BodyIssue::kNonFinite,         BodyIssue::kNonFinite,
      BodyIssue::kNonFinite,   BodyIssue::kNotUnitQuaternion, BodyIssue::kNotUnitQuaternion,
      BodyIssue::kDuplicateId, BodyIssue::kDuplicateId,       BodyIssue::kNotUnitQuaternion};
  for (std::size_t i = 0; i < 9; ++i) {
    EXPECT_EQ(f->rigid_bodies[i].issue, expected[i]) << "body " << i;
    EXPECT_EQ(f->rigid_bodies[i].usable(), i == 0) << "body " << i;
  }
}

TEST_P(NatNetEveryVersion, OtherParamsBitsDoNotMakeABodyValid) {
  WireFrame frame;
  frame.rigid_bodies = {{1, 0, 0, 0, 0, 0, 0, 1, 0, static_cast<std::int16_t>(0xFFFE)},
                        {2, 0, 0, 0, 0, 0, 0, 1, 0, static_cast<std::int16_t>(0x8001)}};
  const auto f = NewFrame();
  ASSERT_TRUE(Decode(Write(frame).bytes, version(), f.get()));
  EXPECT_FALSE(f->rigid_bodies[0].tracking_valid);
  EXPECT_EQ(f->rigid_bodies[0].params, 0xFFFEu);
  EXPECT_TRUE(f->rigid_bodies[1].tracking_valid);
}

TEST_P(NatNetEveryVersion, MarkerSetNameWithoutNulOrTooLongIsRefused) {
  WireFrame frame;
  frame.marker_sets = {{std::string(255, 'a'), {}}};  // 255 chars + NUL: the SDK's limit
  const auto f = NewFrame();
  EXPECT_TRUE(Decode(Write(frame).bytes, version(), f.get()));
  frame.marker_sets = {{std::string(256, 'a'), {}}};
  const Written w = Write(frame);
  const DecodeStatus s = Decode(w.bytes, version(), f.get());
  EXPECT_EQ(s.error(), DecodeError::kBadString);
  EXPECT_STREQ(s.field(), "marker_sets.name");
  EXPECT_EQ(s.offset(), w.at.at("marker_sets.count") + (v41() ? 8 : 4));
}

TEST_P(NatNetEveryVersion, WrongMessageIdIsRefused) {
  Written w = Write(RichFrame());
  w.bytes[0] = 5;  // NAT_MODELDEF
  const auto f = NewFrame();
  const DecodeStatus s = Decode(w.bytes, version(), f.get());
  EXPECT_EQ(s.error(), DecodeError::kWrongMessage);
  EXPECT_EQ(s.value(), 5);
}

TEST_P(NatNetEveryVersion, OtherLayoutIsRefused) {
  // A rich frame written in the other layout never decodes: the version
  // must match what NAT_SERVERINFO announced.
  const Written other = testing::WriteFrame(RichFrame(), !v41());
  const auto f = NewFrame();
  EXPECT_FALSE(Decode(other.bytes, version(), f.get()));
  const Written empty = testing::WriteFrame(WireFrame(), !v41());
  EXPECT_FALSE(Decode(empty.bytes, version(), f.get()));
}

// ---------------------------------------------------------------------------
// 4.1+ byte counts (docs/natnet.md sect. 4 "+size").

class NatNetByteCounts : public ::testing::TestWithParam<Version> {};
INSTANTIATE_TEST_SUITE_P(Supported, NatNetByteCounts, ::testing::Values(V(4, 1), V(4, 2), V(4, 3)),
                         VersionName);

TEST_P(NatNetByteCounts, EachSectionByteCountMustMatchItsElements) {
  const Written w = testing::WriteFrame(RichFrame(), true);
  int checked = 0;
  for (const auto& [field, at] : w.at) {
    if (field.size() < 6 || field.compare(field.size() - 6, 6, ".bytes") != 0) continue;
    const std::int32_t actual = static_cast<std::int32_t>(
        w.bytes[at] | (w.bytes[at + 1] << 8) | (w.bytes[at + 2] << 16) | (w.bytes[at + 3] << 24));
    const auto f = NewFrame();
    for (std::int32_t wrong : {actual - 1, actual + 1}) {
      if (wrong < 0) continue;
      std::vector<std::uint8_t> b = w.bytes;
      PatchI32(&b, at, wrong);
      const DecodeStatus s = Decode(b, GetParam(), f.get());
      EXPECT_FALSE(s) << field << " = " << wrong << " (actual " << actual << ")";
      EXPECT_EQ(f->rigid_body_count, 0u);
    }
    // A byte count larger than what it holds, or than the payload left:
    std::vector<std::uint8_t> b = w.bytes;
    PatchI32(&b, at, std::numeric_limits<std::int32_t>::max());
    DecodeStatus s = Decode(b, GetParam(), f.get());
    EXPECT_EQ(s.error(), DecodeError::kTruncated) << field;
    EXPECT_EQ(s.field(), field);
    EXPECT_EQ(s.offset(), at);
    PatchI32(&b, at, -1);
    s = Decode(b, GetParam(), f.get());
    EXPECT_EQ(s.error(), DecodeError::kNegativeCount) << field;
    EXPECT_EQ(s.field(), field);
    ++checked;
  }
  EXPECT_EQ(checked, 8);
}

TEST_P(NatNetByteCounts, FixedSizeSectionWithOneSpareByteIsAMismatch) {
  // Move one byte from the end of the payload into the rigid-body section:
  // same total length, so only the byte count itself can tell.
  WireFrame frame;
  frame.rigid_bodies = {{1, 0, 0, 0, 0, 0, 0, 1, 0, 1}};
  Written w = testing::WriteFrame(frame, true);
  const std::size_t bytes_at = w.at.at("rigid_bodies.bytes");
  PatchI32(&w.bytes, bytes_at, 39);
  w.bytes.insert(w.bytes.begin() + static_cast<std::ptrdiff_t>(bytes_at + 4 + 38), 0);
  FixHeaderCount(&w.bytes);
  const auto f = NewFrame();
  const DecodeStatus s = Decode(w.bytes, GetParam(), f.get());
  EXPECT_EQ(s.error(), DecodeError::kSectionSizeMismatch);
  EXPECT_STREQ(s.field(), "rigid_bodies.bytes");
  EXPECT_EQ(s.offset(), bytes_at);
  EXPECT_EQ(s.value(), 39);
}

TEST_P(NatNetByteCounts, ReadPastTheByteCountIsAMismatchNotATruncation) {
  // The byte count leaves room for a marker set's name but not its marker
  // count: the packet is long enough, the section's own size is wrong.
  WireFrame frame;
  frame.marker_sets = {{"abcdefgh", {}}};
  Written w = testing::WriteFrame(frame, true);
  const std::size_t bytes_at = w.at.at("marker_sets.bytes");
  PatchI32(&w.bytes, bytes_at, 9);  // "abcdefgh\0", then the section ends
  const auto f = NewFrame();
  const DecodeStatus s = Decode(w.bytes, GetParam(), f.get());
  EXPECT_EQ(s.error(), DecodeError::kSectionSizeMismatch);
  EXPECT_STREQ(s.field(), "marker_sets.marker_count");
  EXPECT_EQ(s.offset(), bytes_at + 4 + 9);
}

TEST_P(NatNetByteCounts, ElementsRunningPastTheByteCountAreAMismatch) {
  WireFrame frame;
  frame.skeletons = {{1, {WireRigidBody(), WireRigidBody()}}};
  Written w = testing::WriteFrame(frame, true);
  const std::size_t bytes_at = w.at.at("skeletons.bytes");
  PatchI32(&w.bytes, bytes_at, 8 + 38);  // room for one bone; the count says two
  const auto f = NewFrame();
  const DecodeStatus s = Decode(w.bytes, GetParam(), f.get());
  EXPECT_EQ(s.error(), DecodeError::kCountExceedsData);
  EXPECT_STREQ(s.field(), "skeletons.bone_count");
}

// ---------------------------------------------------------------------------
// Versions outside docs/natnet.md.

TEST(NatNetUnsupportedVersion, IsRefusedBeforeReadingTheFrame) {
  const Written w = testing::WriteFrame(RichFrame(), false);
  const auto f = NewFrame();
  for (Version v : {V(2, 9), V(2, 11), V(0, 0), V(1, 0), V(5, 0), V(255, 255)}) {
    const DecodeStatus s = Decode(w.bytes, v, f.get());
    EXPECT_EQ(s.error(), DecodeError::kUnsupportedVersion) << FormatVersion(v);
    EXPECT_EQ(s.value(), v.major * 1000 + v.minor);
  }
}

// ---------------------------------------------------------------------------
// Latency (SampleClient's definitions; docs/natnet.md sect. 4 row 12).

TEST(NatNetLatency, SoftwareAndSystemFromTicks) {
  Frame f;
  f.mid_exposure_ticks = 1'000'000;
  f.data_received_ticks = 1'020'000;
  f.transmit_ticks = 1'050'000;
  const auto l = ComputeLatency(f, 10'000'000);
  ASSERT_TRUE(l);
  EXPECT_DOUBLE_EQ(l->software_s, 0.003);
  ASSERT_TRUE(l->has_system);
  EXPECT_DOUBLE_EQ(l->system_s, 0.005);
}

TEST(NatNetLatency, NothingWithoutAClockOrWithTicksOutOfOrder) {
  Frame f;
  f.data_received_ticks = 20;
  f.transmit_ticks = 30;
  EXPECT_FALSE(ComputeLatency(f, 0));
  f.transmit_ticks = 10;
  EXPECT_FALSE(ComputeLatency(f, 1000));
}

TEST(NatNetLatency, NoSystemLatencyWhenMidExposureIsZeroOrLate) {
  Frame f;
  f.data_received_ticks = 20;
  f.transmit_ticks = 30;
  auto l = ComputeLatency(f, 1000);
  ASSERT_TRUE(l);
  EXPECT_FALSE(l->has_system);
  f.mid_exposure_ticks = 25;  // after data received: not a real exposure time
  l = ComputeLatency(f, 1000);
  ASSERT_TRUE(l);
  EXPECT_FALSE(l->has_system);
}

// ---------------------------------------------------------------------------
// Error text.

TEST(NatNetDescribe, NamesFieldOffsetReasonAndValue) {
  const Written w = testing::WriteFrame(RichFrame(), false);
  std::vector<std::uint8_t> b = w.bytes;
  PatchI32(&b, w.at.at("rigid_bodies.count"), 1'000'000);
  const auto f = NewFrame();
  const std::string text = Describe(Decode(b, V(3, 0), f.get()));
  EXPECT_EQ(text, "rigid_bodies.count at byte " + std::to_string(w.at.at("rigid_bodies.count")) +
                      ": count exceeds the bytes left (value 1000000)");
  EXPECT_EQ(Describe(DecodeStatus::Ok()), "ok");
  EXPECT_EQ(Describe(DecodeStatus::Fail(DecodeError::kTruncated, "timestamp", 70)),
            "timestamp at byte 70: truncated");
}

}  // namespace
}  // namespace sblimp::natnet
