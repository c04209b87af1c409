#pragma once
// Helpers for the virtual Crazyflie tests: build uplink packets with the
// codec (as cflib would send them) and read answers back with it.

#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <variant>

#include "sblimp/crtp/codec.h"
#include "sblimp/crtp/quantize.h"
#include "sblimp/virtual_cf/virtual_crazyflie.h"

namespace sblimp::virtual_cf::test {

constexpr std::int64_t kMs = 1'000'000;  // [ns]
constexpr std::int64_t kS = 1'000'000'000;  // [ns]

inline crtp::Packet Up(const crtp::Message& m, std::uint8_t version = 12) {
  const auto r = crtp::Encode(m, version);
  EXPECT_TRUE(r.ok()) << crtp::KindName(m) << ": " << r.error().reason;
  return r.value();
}

/// Decodes a downlink packet as T; a failed test when it is not one.
template <typename T>
T Down(const crtp::Packet& p) {
  const auto r = crtp::Decode(p, crtp::Direction::kFromCrazyflie);
  if (!r.ok()) {
    ADD_FAILURE() << "downlink does not decode: " << r.error().reason;
    return T{};
  }
  const T* t = std::get_if<T>(&r.value());
  if (t == nullptr) {
    ADD_FAILURE() << "downlink is a " << crtp::KindName(r.value());
    return T{};
  }
  return *t;
}

/// Sends one packet and returns its single answer (a failed test otherwise).
inline crtp::Packet Ask(VirtualCrazyflie* cf, const crtp::Message& m, std::int64_t now_ns = 0) {
  Replies out;
  cf->HandlePacket(Up(m), now_ns, &out);
  EXPECT_EQ(out.size(), 1u) << crtp::KindName(m);
  return out.empty() ? crtp::Packet{} : out[0];
}

inline crtp::LogBlockEntry Entry(const char* group, const char* name, std::uint8_t type = 0x77) {
  const int id = FindLogVar(group, name);
  EXPECT_GE(id, 0) << group << "." << name;
  return crtp::LogBlockEntry{type, static_cast<std::uint16_t>(id)};
}

inline crtp::Name N(const char* s) {
  crtp::Name n;
  EXPECT_TRUE(crtp::Name::Make(s, &n)) << s;
  return n;
}

inline float F32(const std::uint8_t* b) {
  float f;
  std::memcpy(&f, b, 4);
  return f;
}

}  // namespace sblimp::virtual_cf::test
