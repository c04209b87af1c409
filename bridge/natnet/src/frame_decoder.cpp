// NAT_FRAMEOFDATA, section by section as docs/natnet.md sect. 4 lays it out.
#include <cmath>
#include <cstdint>
#include <limits>

#include "detail/byte_reader.h"
#include "sblimp/natnet/decoder.h"

namespace sblimp::natnet {

namespace {

using detail::ByteReader;

// Element sizes on the wire (docs/natnet.md sect. 4). The "min" sizes are the
// smallest a variable-size element can be, used to bound counts.
constexpr std::size_t kRigidBodyBytes = 38;      // id, xyz, qxyzw, mean error, params
constexpr std::size_t kMarkerBytes = 12;         // x, y, z f32
constexpr std::size_t kLabeledMarkerBytes = 26;  // id, xyz, size, params i16, residual
constexpr std::size_t kMinMarkerSetBytes = 5;    // "" + marker count
constexpr std::size_t kMinSkeletonBytes = 8;     // id + bone count
constexpr std::size_t kMinAssetBytes = 12;       // id + body count + marker count
constexpr std::size_t kMinAnalogBytes = 8;       // id + channel count (force plates, devices)
constexpr std::size_t kChannelCountBytes = 4;    // a channel is at least its frame count
// MAX_NAMELENGTH in the SDK: longer names cannot come from Motive, so such a
// "name" means we are not where we think we are in the packet.
constexpr std::size_t kMaxNameBytes = 256;

struct AnalogFields {  // force plates and devices share one layout
  const char* count;
  const char* bytes;
  const char* id;
  const char* channel_count;
  const char* frame_count;
  const char* frames;
};
constexpr AnalogFields kForcePlateFields{"force_plates.count",       "force_plates.bytes",
                                         "force_plates.id",          "force_plates.channel_count",
                                         "force_plates.frame_count", "force_plates.frames"};
constexpr AnalogFields kDeviceFields{"devices.count",       "devices.bytes",
                                     "devices.id",          "devices.channel_count",
                                     "devices.frame_count", "devices.frames"};

class FrameParser {
 public:
  FrameParser(bool v41, Frame* out) : v41_(v41), out_(out) {}

  DecodeStatus status() const { return status_; }

  // One pass over the payload in wire order; false with status() set on the
  // first problem.
  bool Run(ByteReader& r) {
    Frame& f = *out_;
    f.rigid_body_count = 0;
    if (!I32(r, "frame_number", &f.frame_number)) return false;
    if (!Section(r, "marker_sets.count", "marker_sets.bytes", kMinMarkerSetBytes,
                 &f.counts.marker_sets, kNoLimit, [this](ByteReader& s) { return MarkerSet(s); }))
      return false;
    if (!Section(r, "unlabeled_markers.count", "unlabeled_markers.bytes", kMarkerBytes,
                 &f.counts.unlabeled_markers, kNoLimit, [this](ByteReader& s) {
                   return SkipN(s, "unlabeled_markers.marker", kMarkerBytes);
                 }))
      return false;
    std::int32_t rigid_bodies = 0;
    if (!Section(r, "rigid_bodies.count", "rigid_bodies.bytes", kRigidBodyBytes, &rigid_bodies,
                 kMaxRigidBodies, [this](ByteReader& s) { return RigidBodyElement(s); }))
      return false;
    if (!Section(r, "skeletons.count", "skeletons.bytes", kMinSkeletonBytes, &f.counts.skeletons,
                 kNoLimit, [this](ByteReader& s) { return Skeleton(s); }))
      return false;
    if (v41_ && !Section(r, "assets.count", "assets.bytes", kMinAssetBytes, &f.counts.assets,
                         kNoLimit, [this](ByteReader& s) { return Asset(s); }))
      return false;
    if (!v41_) f.counts.assets = 0;
    if (!Section(r, "labeled_markers.count", "labeled_markers.bytes", kLabeledMarkerBytes,
                 &f.counts.labeled_markers, kNoLimit, [this](ByteReader& s) {
                   return SkipN(s, "labeled_markers.marker", kLabeledMarkerBytes);
                 }))
      return false;
    if (!Section(r, kForcePlateFields.count, kForcePlateFields.bytes, kMinAnalogBytes,
                 &f.counts.force_plates, kNoLimit,
                 [this](ByteReader& s) { return Analog(s, kForcePlateFields); }))
      return false;
    if (!Section(r, kDeviceFields.count, kDeviceFields.bytes, kMinAnalogBytes, &f.counts.devices,
                 kNoLimit, [this](ByteReader& s) { return Analog(s, kDeviceFields); }))
      return false;
    return Suffix(r);
  }

 private:
  static constexpr std::size_t kNoLimit = std::numeric_limits<std::size_t>::max();

  bool Fail(DecodeError e, const char* field, std::size_t offset, std::int64_t value = 0) {
    status_ = DecodeStatus::Fail(e, field, offset, value);
    return false;
  }
  // A read ran out of bytes. Inside a 4.1+ section that means the section's
  // byte count was too small for its elements.
  bool Short(const char* field, std::size_t offset) {
    return Fail(in_section_ ? DecodeError::kSectionSizeMismatch : DecodeError::kTruncated, field,
                offset);
  }
  bool I32(ByteReader& r, const char* field, std::int32_t* v) {
    const std::size_t off = r.offset();
    return r.ReadI32(v) || Short(field, off);
  }
  bool U32(ByteReader& r, const char* field, std::uint32_t* v) {
    const std::size_t off = r.offset();
    return r.ReadU32(v) || Short(field, off);
  }
  bool U64(ByteReader& r, const char* field, std::uint64_t* v) {
    const std::size_t off = r.offset();
    return r.ReadU64(v) || Short(field, off);
  }
  bool SkipN(ByteReader& r, const char* field, std::size_t n) {
    const std::size_t off = r.offset();
    return r.Skip(n) || Short(field, off);
  }
  // An i32 count of elements of at least min_bytes each that must fit in r.
  bool Count(ByteReader& r, const char* field, std::size_t min_bytes, std::int32_t* n) {
    const std::size_t off = r.offset();
    if (!I32(r, field, n)) return false;
    if (*n < 0) return Fail(DecodeError::kNegativeCount, field, off, *n);
    if (static_cast<std::uint64_t>(*n) * min_bytes > r.remaining())
      return Fail(DecodeError::kCountExceedsData, field, off, *n);
    return true;
  }

  // A section: i32 count, in 4.1+ an i32 byte count, then the elements. In
  // 4.1+ the elements are read from a reader limited to the byte count,
  // which they must fill exactly.
  template <typename Element>
  bool Section(ByteReader& r, const char* count_field, const char* bytes_field,
               std::size_t min_element_bytes, std::int32_t* count, std::size_t max_count,
               Element&& element) {
    const std::size_t count_off = r.offset();
    std::int32_t n = 0;
    if (!I32(r, count_field, &n)) return false;
    if (n < 0) return Fail(DecodeError::kNegativeCount, count_field, count_off, n);
    std::size_t bytes_off = 0;
    std::int32_t bytes = 0;
    ByteReader body(nullptr, 0, 0);
    if (v41_) {
      bytes_off = r.offset();
      if (!I32(r, bytes_field, &bytes)) return false;
      if (bytes < 0) return Fail(DecodeError::kNegativeCount, bytes_field, bytes_off, bytes);
      if (static_cast<std::size_t>(bytes) > r.remaining())
        return Fail(DecodeError::kTruncated, bytes_field, bytes_off, bytes);
      body = r.Take(static_cast<std::size_t>(bytes));
    }
    ByteReader& src = v41_ ? body : r;
    if (static_cast<std::uint64_t>(n) * min_element_bytes > src.remaining())
      return Fail(DecodeError::kCountExceedsData, count_field, count_off, n);
    if (static_cast<std::size_t>(n) > max_count)
      return Fail(DecodeError::kTooManyRigidBodies, count_field, count_off, n);
    *count = n;
    in_section_ = v41_;
    for (std::int32_t i = 0; i < n; ++i)
      if (!element(src)) return false;
    in_section_ = false;
    if (v41_ && body.remaining() != 0)
      return Fail(DecodeError::kSectionSizeMismatch, bytes_field, bytes_off, bytes);
    return true;
  }

  bool MarkerSet(ByteReader& s) {
    const std::size_t name_off = s.offset();
    std::size_t chars = 0;
    if (!s.SkipString(kMaxNameBytes, &chars))
      return Fail(DecodeError::kBadString, "marker_sets.name", name_off);
    std::int32_t markers = 0;
    if (!Count(s, "marker_sets.marker_count", kMarkerBytes, &markers)) return false;
    return SkipN(s, "marker_sets.markers", static_cast<std::size_t>(markers) * kMarkerBytes);
  }

  bool RigidBodyElement(ByteReader& s) {
    const std::size_t off = s.offset();
    if (s.remaining() < kRigidBodyBytes) return Short("rigid_bodies.body", off);
    RigidBody& b = out_->rigid_bodies[out_->rigid_body_count];
    float qx = 0, qy = 0, qz = 0, qw = 0;
    // Cannot fail: 38 bytes are there.
    (void)(s.ReadI32(&b.id) && s.ReadF32(&b.p_M_m[0]) && s.ReadF32(&b.p_M_m[1]) &&
           s.ReadF32(&b.p_M_m[2]) && s.ReadF32(&qx) && s.ReadF32(&qy) && s.ReadF32(&qz) &&
           s.ReadF32(&qw) && s.ReadF32(&b.mean_error_m) && s.ReadU16(&b.params));
    b.q_MB_wxyz = {qw, qx, qy, qz};
    b.tracking_valid = (b.params & 0x01u) != 0;
    b.issue = BodyIssue::kNone;
    ++out_->rigid_body_count;
    return true;
  }

  bool Skeleton(ByteReader& s) {
    std::int32_t id = 0, bones = 0;
    if (!I32(s, "skeletons.id", &id)) return false;
    if (!Count(s, "skeletons.bone_count", kRigidBodyBytes, &bones)) return false;
    return SkipN(s, "skeletons.bones", static_cast<std::size_t>(bones) * kRigidBodyBytes);
  }

  bool Asset(ByteReader& s) {
    std::int32_t id = 0, bodies = 0, markers = 0;
    if (!I32(s, "assets.id", &id)) return false;
    // The body count must leave room for the marker count that follows.
    if (!Count(s, "assets.rigid_body_count", kRigidBodyBytes, &bodies)) return false;
    if (!SkipN(s, "assets.rigid_bodies", static_cast<std::size_t>(bodies) * kRigidBodyBytes))
      return false;
    if (!Count(s, "assets.marker_count", kLabeledMarkerBytes, &markers)) return false;
    return SkipN(s, "assets.markers", static_cast<std::size_t>(markers) * kLabeledMarkerBytes);
  }

  bool Analog(ByteReader& s, const AnalogFields& fields) {
    std::int32_t id = 0, channels = 0;
    if (!I32(s, fields.id, &id)) return false;
    if (!Count(s, fields.channel_count, kChannelCountBytes, &channels)) return false;
    for (std::int32_t c = 0; c < channels; ++c) {
      std::int32_t frames = 0;
      if (!Count(s, fields.frame_count, 4, &frames)) return false;
      if (!SkipN(s, fields.frames, static_cast<std::size_t>(frames) * 4)) return false;
    }
    return true;
  }

  bool Suffix(ByteReader& r) {
    Frame& f = *out_;
    if (!U32(r, "timecode", &f.timecode)) return false;
    if (!U32(r, "timecode_subframe", &f.timecode_subframe)) return false;
    const std::size_t ts_off = r.offset();
    if (!r.ReadF64(&f.timestamp_s)) return Short("timestamp", ts_off);
    if (!std::isfinite(f.timestamp_s)) return Fail(DecodeError::kNonFinite, "timestamp", ts_off);
    if (f.timestamp_s < 0.0) return Fail(DecodeError::kOutOfRange, "timestamp", ts_off);
    if (!U64(r, "mid_exposure_ticks", &f.mid_exposure_ticks)) return false;
    if (!U64(r, "data_received_ticks", &f.data_received_ticks)) return false;
    if (!U64(r, "transmit_ticks", &f.transmit_ticks)) return false;
    f.has_precision_timestamp = v41_;
    f.precision_timestamp_s = 0;
    f.precision_timestamp_fraction = 0;
    if (v41_) {
      if (!U32(r, "precision_timestamp_s", &f.precision_timestamp_s)) return false;
      if (!U32(r, "precision_timestamp_fraction", &f.precision_timestamp_fraction)) return false;
    }
    const std::size_t params_off = r.offset();
    if (!r.ReadU16(&f.params)) return Short("params", params_off);
    const std::size_t eod_off = r.offset();
    std::int32_t eod = 0;
    if (!I32(r, "end_of_data", &eod)) return false;
    if (eod != 0) return Fail(DecodeError::kBadEndTag, "end_of_data", eod_off, eod);
    if (r.remaining() != 0)
      return Fail(DecodeError::kTrailingBytes, "end_of_data", r.offset(),
                  static_cast<std::int64_t>(r.remaining()));
    return true;
  }

  bool v41_;
  Frame* out_;
  bool in_section_ = false;
  DecodeStatus status_ = DecodeStatus::Ok();
};

}  // namespace

DecodeStatus DecodeHeader(const std::uint8_t* data, std::size_t len, MessageHeader* out) {
  if (data == nullptr || len < kHeaderBytes)
    return DecodeStatus::Fail(DecodeError::kTruncated, "header", 0, static_cast<std::int64_t>(len));
  ByteReader r(data, 0, kHeaderBytes);
  MessageHeader h;
  (void)(r.ReadU16(&h.message_id) && r.ReadU16(&h.payload_bytes));
  if (h.payload_bytes > kMaxPayloadBytes)
    return DecodeStatus::Fail(DecodeError::kPayloadTooLarge, "header.payload_bytes", 2,
                              h.payload_bytes);
  if (len - kHeaderBytes < h.payload_bytes)
    return DecodeStatus::Fail(DecodeError::kTruncated, "header.payload_bytes", 2, h.payload_bytes);
  *out = h;
  return DecodeStatus::Ok();
}

DecodeStatus DecodeFrame(const std::uint8_t* data, std::size_t len, Version version, Frame* out) {
  out->rigid_body_count = 0;
  MessageHeader h;
  if (const DecodeStatus s = DecodeHeader(data, len, &h); !s) return s;
  if (h.message_id != static_cast<std::uint16_t>(MessageId::kFrameOfData))
    return DecodeStatus::Fail(DecodeError::kWrongMessage, "header.message_id", 0, h.message_id);
  const FrameLayout layout = LayoutFor(version);
  if (layout == FrameLayout::kUnsupported)
    return DecodeStatus::Fail(DecodeError::kUnsupportedVersion, "version", 0,
                              std::int64_t{version.major} * 1000 + version.minor);
  ByteReader r(data, kHeaderBytes, kHeaderBytes + h.payload_bytes);
  FrameParser parser(layout == FrameLayout::kV41, out);
  if (!parser.Run(r)) {
    out->rigid_body_count = 0;
    return parser.status();
  }
  MarkBodyIssues(out);
  return DecodeStatus::Ok();
}

std::optional<Latency> ComputeLatency(const Frame& frame, std::uint64_t clock_frequency_hz) {
  if (clock_frequency_hz == 0 || frame.transmit_ticks < frame.data_received_ticks)
    return std::nullopt;
  const double hz = static_cast<double>(clock_frequency_hz);
  Latency l;
  l.software_s = static_cast<double>(frame.transmit_ticks - frame.data_received_ticks) / hz;
  // SampleClient: mid-exposure is 0 when unavailable (USB cameras, playback).
  if (frame.mid_exposure_ticks != 0 && frame.mid_exposure_ticks <= frame.data_received_ticks) {
    l.has_system = true;
    l.system_s = static_cast<double>(frame.transmit_ticks - frame.mid_exposure_ticks) / hz;
  }
  return l;
}

}  // namespace sblimp::natnet
