#include "sblimp/natnet/version.h"

#include <array>
#include <cstdio>

namespace sblimp::natnet {

FrameLayout LayoutFor(Version v) {
  // docs/natnet.md sect. 4: 3.0, 3.1 and 4.0 share one layout; 4.1+ adds byte
  // counts, assets and the precision timestamp. PC41 and PC31 have no
  // minor-version branch inside 3.x, so 3.x maps to kV3 as a whole.
  if (v.major == 3) return FrameLayout::kV3;
  if (v.major == 4) return v.minor == 0 ? FrameLayout::kV3 : FrameLayout::kV41;
  return FrameLayout::kUnsupported;
}

bool ParseVersion(std::string_view text, Version* out) {
  std::array<unsigned, 4> parts{0, 0, 0, 0};
  std::size_t n = 0;
  std::size_t i = 0;
  while (true) {
    if (n == parts.size()) return false;
    std::size_t digits = 0;
    unsigned value = 0;
    while (i < text.size() && text[i] >= '0' && text[i] <= '9') {
      value = value * 10 + static_cast<unsigned>(text[i] - '0');
      if (value > 255 || ++digits > 3) return false;
      ++i;
    }
    if (digits == 0) return false;
    parts[n++] = value;
    if (i == text.size()) break;
    if (text[i] != '.') return false;
    ++i;
  }
  if (n < 2) return false;
  out->major = static_cast<std::uint8_t>(parts[0]);
  out->minor = static_cast<std::uint8_t>(parts[1]);
  out->build = static_cast<std::uint8_t>(parts[2]);
  out->revision = static_cast<std::uint8_t>(parts[3]);
  return true;
}

std::string FormatVersion(Version v) {
  char buf[20];
  std::snprintf(buf, sizeof buf, "%u.%u.%u.%u", unsigned{v.major}, unsigned{v.minor},
                unsigned{v.build}, unsigned{v.revision});
  return buf;
}

}  // namespace sblimp::natnet
