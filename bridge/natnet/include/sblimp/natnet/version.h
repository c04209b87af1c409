#pragma once
/// @file
/// NatNet protocol versions and the frame layout each one implies.
///
/// Input: a version as announced by NAT_SERVERINFO (u8 x4: major, minor,
/// build, revision) or typed by a person ("4.1", "3.0.0.0").
/// Output: the FrameLayout the decoder uses. docs/natnet.md sect. 4 defines two:
///   - kV3:  NatNet 3.0, 3.1 and 4.0 (one layout, no minor-version branch);
///   - kV41: NatNet 4.1 and later 4.x (every section count is followed by an
///           i32 byte count; assets section; precision timestamp).
/// Anything else (2.x and older, 0.0 = "most current" in requests, 5.x and
/// later) is kUnsupported: decoding a frame with the wrong layout is exactly
/// how the reference Python client fails silently on 4.1 (docs/natnet.md sect. 7),
/// so an unknown version is refused instead of guessed.
/// No state, no allocation except FormatVersion's string.

#include <cstdint>
#include <string>
#include <string_view>

namespace sblimp::natnet {

/// A NatNet version, as the four bytes of NAT_SERVERINFO [260..263].
struct Version {
  std::uint8_t major = 0;
  std::uint8_t minor = 0;
  std::uint8_t build = 0;
  std::uint8_t revision = 0;
};

constexpr bool operator==(const Version& a, const Version& b) {
  return a.major == b.major && a.minor == b.minor && a.build == b.build && a.revision == b.revision;
}
constexpr bool operator!=(const Version& a, const Version& b) { return !(a == b); }

/// The byte layout of NAT_FRAMEOFDATA.
enum class FrameLayout : std::uint8_t {
  kUnsupported,  ///< not described by docs/natnet.md: refuse to decode
  kV3,           ///< NatNet 3.0, 3.1 (3.x) and 4.0
  kV41,          ///< NatNet 4.1 and later 4.x
};

/// The layout a frame stream of version `v` uses (see the file comment).
FrameLayout LayoutFor(Version v);

/// Parses "MAJOR.MINOR[.BUILD[.REVISION]]", each part a decimal 0..255 with no
/// sign, space or leading '+'. Returns false (and leaves *out alone) on
/// anything else.
bool ParseVersion(std::string_view text, Version* out);

/// "major.minor.build.revision", e.g. "4.1.0.0".
std::string FormatVersion(Version v);

}  // namespace sblimp::natnet
