#include "sblimp/address/address.h"

#include <cctype>
#include <cstdio>
#include <vector>

namespace sblimp::address {
namespace {

// A whole-string decimal integer in [min, max].
bool ParseInt(const std::string& s, long min, long max, long* out) {
  if (s.empty() || s.size() > 9) return false;
  long v = 0;
  for (char c : s) {
    if (!std::isdigit(static_cast<unsigned char>(c))) return false;
    v = v * 10 + (c - '0');
  }
  if (v < min || v > max) return false;
  *out = v;
  return true;
}

std::vector<std::string> Split(const std::string& s, char sep) {
  std::vector<std::string> parts(1);
  for (char c : s) {
    if (c == sep) parts.emplace_back();
    else parts.back() += c;
  }
  return parts;
}

UriResult Fail(const std::string& text, const std::string& why) {
  UriResult r;
  r.error = "'" + text + "': " + why;
  return r;
}

int HexDigit(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

}  // namespace

UriResult ParseUri(const std::string& text) {
  const std::string radio = "radio://", udp = "udp://";
  if (text.rfind(radio, 0) == 0) {
    const auto parts = Split(text.substr(radio.size()), '/');
    if (parts.size() < 3 || parts.size() > 4)
      return Fail(text, "expected radio://DONGLE/CHANNEL/RATE[/ADDRESS]");
    RadioUri u;
    long v;
    if (!ParseInt(parts[0], 0, 15, &v)) return Fail(text, "dongle index must be 0..15");
    u.dongle = static_cast<int>(v);
    if (!ParseInt(parts[1], 0, 125, &v)) return Fail(text, "channel must be 0..125");
    u.channel = static_cast<int>(v);
    if (parts[2] == "250K") u.rate = DataRate::k250K;
    else if (parts[2] == "1M") u.rate = DataRate::k1M;
    else if (parts[2] == "2M") u.rate = DataRate::k2M;
    else return Fail(text, "data rate must be 250K, 1M or 2M");
    if (parts.size() == 4) {
      const std::string& a = parts[3];
      if (a.size() != 10) return Fail(text, "address must be 10 hex digits (5 bytes)");
      for (std::size_t i = 0; i < 5; ++i) {
        const int hi = HexDigit(a[2 * i]), lo = HexDigit(a[2 * i + 1]);
        if (hi < 0 || lo < 0) return Fail(text, "address must be 10 hex digits (5 bytes)");
        u.address[i] = static_cast<std::uint8_t>(hi * 16 + lo);
      }
    }
    UriResult r;
    r.ok = true;
    r.uri = u;
    return r;
  }
  if (text.rfind(udp, 0) == 0) {
    const std::string rest = text.substr(udp.size());
    const auto colon = rest.rfind(':');
    if (colon == std::string::npos || colon == 0) return Fail(text, "expected udp://HOST:PORT");
    UdpUri u;
    u.host = rest.substr(0, colon);
    long v;
    if (!ParseInt(rest.substr(colon + 1), 1, 65535, &v)) return Fail(text, "port must be 1..65535");
    u.port = static_cast<std::uint16_t>(v);
    UriResult r;
    r.ok = true;
    r.uri = u;
    return r;
  }
  return Fail(text, "must start with radio:// or udp://");
}

std::string ToString(const LinkUri& uri) {
  if (const auto* r = std::get_if<RadioUri>(&uri)) {
    static const char* const kRates[] = {"250K", "1M", "2M"};
    char address[11];
    std::snprintf(address, sizeof address, "%02X%02X%02X%02X%02X", r->address[0], r->address[1],
                  r->address[2], r->address[3], r->address[4]);
    return "radio://" + std::to_string(r->dongle) + "/" + std::to_string(r->channel) + "/" +
           kRates[static_cast<int>(r->rate)] + "/" + address;
  }
  const auto& u = std::get<UdpUri>(uri);
  return "udp://" + u.host + ":" + std::to_string(u.port);
}

}  // namespace sblimp::address
