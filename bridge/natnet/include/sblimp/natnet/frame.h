#pragma once
/// @file
/// Frame and RigidBody: one frame of mocap data as the decoder (decoder.h) and
/// the CSV replay source (replay.h) produce it.
///
/// Everything is in the mocap frame M, exactly as Motive streams it: metres,
/// right-handed, up axis as set in Motive's streaming pane (Y by default; no
/// packet field says which, docs/natnet.md sect. 6). frame_convert.h maps M to
/// sblimp's world frame W. Only rigid bodies are kept; the other sections
/// are counted (so the debugging tool can say "Motive streams 900 labeled
/// markers") and skipped.
///
/// Storage is fixed: a Frame holds at most kMaxRigidBodies bodies and never
/// allocates, so the caller owns one Frame (about 10 KiB) and reuses it.

#include <array>
#include <cstddef>
#include <cstdint>

namespace sblimp::natnet {

/// Rigid bodies one Frame can hold; a frame with more is refused
/// (DecodeError::kTooManyRigidBodies), never silently cut.
inline constexpr std::size_t kMaxRigidBodies = 256;

/// Largest |q|^2 - 1 accepted as a unit quaternion. Motive sends f32 unit
/// quaternions (error ~1e-7); anything off by more is not a rotation.
inline constexpr float kUnitQuaternionTolerance = 1e-3f;

/// Why a body that decoded fine must still not be flown on.
enum class BodyIssue : std::uint8_t {
  kNone = 0,
  kNonFinite,          ///< NaN or infinity in position, quaternion or mean error
  kNotUnitQuaternion,  ///< | |q|^2 - 1 | > kUnitQuaternionTolerance
  kDuplicateId,        ///< another body in the same frame has this id
};

/// "none", "non-finite", "quaternion not unit", "duplicate id".
const char* ToString(BodyIssue issue);

/// One rigid body of one frame, in the mocap frame M.
struct RigidBody {
  std::int32_t id = 0;  ///< Motive's streaming id (the MODELDEF id)
  /// Position of the body origin in M [m].
  std::array<float, 3> p_M_m{};
  /// Orientation of body B in M as (w, x, y, z); the wire order is x, y, z, w.
  std::array<float, 4> q_MB_wxyz{1.0f, 0.0f, 0.0f, 0.0f};
  float mean_error_m = 0.0f;  ///< mean marker error [m]
  std::uint16_t params = 0;   ///< raw i16 params bits; bit 0 = tracking valid
  bool tracking_valid = false;
  BodyIssue issue = BodyIssue::kNone;

  /// Tracked by Motive and numerically sound: the only poses to fly on.
  constexpr bool usable() const { return tracking_valid && issue == BodyIssue::kNone; }
};

/// Element counts of the sections the decoder skips.
struct SectionCounts {
  std::int32_t marker_sets = 0;
  std::int32_t unlabeled_markers = 0;
  std::int32_t skeletons = 0;
  std::int32_t assets = 0;  ///< 4.1+ only; 0 in 3.x/4.0
  std::int32_t labeled_markers = 0;
  std::int32_t force_plates = 0;
  std::int32_t devices = 0;
};

/// Frame params bits (docs/natnet.md sect. 4 row 14, NatNetTypes.h 4.3 numbering).
inline constexpr std::uint16_t kFrameRecording = 1u << 0;
inline constexpr std::uint16_t kFrameModelListChanged = 1u << 1;
inline constexpr std::uint16_t kFrameEditMode = 1u << 2;
inline constexpr std::uint16_t kFrameBitstreamChanged = 1u << 3;

struct Frame {
  std::int32_t frame_number = 0;  ///< Motive's frame counter (opaque; compare by difference)
  std::uint32_t timecode = 0;     ///< SMPTE timecode, packed as Motive sends it
  std::uint32_t timecode_subframe = 0;
  /// Seconds since Motive's software start (f64 on the wire; finite, >= 0).
  double timestamp_s = 0.0;
  /// Host high-resolution clock ticks (frequency from NAT_SERVERINFO); see
  /// ComputeLatency(). mid_exposure_ticks is 0 when the cameras cannot
  /// measure it (USB cameras, playback).
  std::uint64_t mid_exposure_ticks = 0;
  std::uint64_t data_received_ticks = 0;
  std::uint64_t transmit_ticks = 0;
  /// 4.1+ only: precision (e.g. PTP) timestamp, seconds and fractional part,
  /// raw as sent. false and 0 in 3.x/4.0.
  bool has_precision_timestamp = false;
  std::uint32_t precision_timestamp_s = 0;
  std::uint32_t precision_timestamp_fraction = 0;
  std::uint16_t params = 0;  ///< kFrame* bits
  SectionCounts counts;

  std::size_t rigid_body_count = 0;
  std::array<RigidBody, kMaxRigidBodies> rigid_bodies{};

  constexpr bool recording() const { return (params & kFrameRecording) != 0; }
  constexpr bool model_list_changed() const { return (params & kFrameModelListChanged) != 0; }
  constexpr bool edit_mode() const { return (params & kFrameEditMode) != 0; }
  constexpr bool bitstream_changed() const { return (params & kFrameBitstreamChanged) != 0; }
};

/// Sets `issue` on every body of frame: kNonFinite, kNotUnitQuaternion, then
/// kDuplicateId for all bodies sharing an id. The decoder and the replay
/// source both call it; ids are compared pairwise (n <= kMaxRigidBodies).
void MarkBodyIssues(Frame* frame);

}  // namespace sblimp::natnet
