#pragma once
/// @file
/// Packet: one CRTP packet as it crosses the radio, with no heap.
///
/// Contract
/// - A packet is a header byte plus 0..30 payload bytes (a 31-byte CRTP
///   packet in a 32-byte radio frame). The payload lives in a fixed array;
///   size() never exceeds kMaxPayload and bytes past size() are zero.
/// - Header: bits 7-4 port, bits 3-2 link bits, bits 1-0 channel. cflib
///   builds `(port << 4) | 0x0C | channel` (port 7 ch 0 -> 0x7C); receivers
///   compare `header & 0xF3`, so the link bits (safelink sequence bits once
///   safelink is on) never change a packet's meaning. Encoders of uplink
///   packets set 0x0C as cflib does; encoders of downlink packets (what the
///   firmware sends) leave them 0, like the firmware's CRTP_HEADER().
/// - The null packet is `(header & 0xF3) == 0xF3` (port 15, channel 3).
/// - Bytes on the wire are little-endian throughout.
///
/// Reference: docs/crtp.md ("Framing"); cflib
/// crtp/crtpstack.py.

#include <array>
#include <cstddef>
#include <cstdint>

#include "sblimp/crtp/error.h"

namespace sblimp::crtp {

/// Largest CRTP payload, bytes.
inline constexpr std::size_t kMaxPayload = 30;
/// Link bits cflib sets in every header it sends (bits 3-2).
inline constexpr std::uint8_t kCflibLinkBits = 0x0C;
/// Mask receivers apply before comparing headers (drops the link bits).
inline constexpr std::uint8_t kHeaderMask = 0xF3;

/// CRTP ports (docs/crtp.md "Framing"). Ports 1, 10, 11, 12 and 14 are unassigned.
enum class Port : std::uint8_t {
  kConsole = 0,
  kParam = 2,
  kCommander = 3,  ///< legacy roll/pitch/yaw-rate/thrust
  kMem = 4,
  kLog = 5,
  kLocalization = 6,
  kGenericCommander = 7,
  kHighLevelCommander = 8,
  kSupervisor = 9,
  kPlatform = 13,
  kLink = 15,
};

/// Builds a header byte.
constexpr std::uint8_t MakeHeader(Port port, std::uint8_t channel,
                                  std::uint8_t link_bits = kCflibLinkBits) {
  return static_cast<std::uint8_t>((static_cast<unsigned>(port) << 4) | (link_bits & 0x0Cu) |
                                   (channel & 0x03u));
}

class Packet {
 public:
  constexpr Packet() = default;
  /// An empty packet with the given header byte.
  constexpr explicit Packet(std::uint8_t header) : header_(header) {}

  /// Copies a raw packet, header byte first (the form CrazySim's UDP datagrams
  /// and the Crazyradio ack payload use). Errors: kEmpty when n == 0,
  /// kTooLong when more than 30 payload bytes follow the header.
  static Result<Packet> FromBytes(const std::uint8_t* bytes, std::size_t n);
  /// A packet from a header and a separate payload; kTooLong past 30 bytes.
  static Result<Packet> FromParts(std::uint8_t header, const std::uint8_t* payload, std::size_t n);

  constexpr std::uint8_t header() const { return header_; }
  /// Port number 0..15 (not every number is a Port).
  constexpr std::uint8_t port_number() const { return static_cast<std::uint8_t>(header_ >> 4); }
  constexpr std::uint8_t channel() const { return static_cast<std::uint8_t>(header_ & 0x03u); }
  constexpr std::uint8_t link_bits() const { return static_cast<std::uint8_t>(header_ & 0x0Cu); }
  constexpr bool is_null() const { return (header_ & kHeaderMask) == kHeaderMask; }

  constexpr std::size_t size() const { return size_; }
  constexpr bool empty() const { return size_ == 0; }
  constexpr const std::uint8_t* data() const { return data_.data(); }
  /// Payload byte i; i must be < kMaxPayload (bytes past size() read as 0).
  constexpr std::uint8_t operator[](std::size_t i) const { return data_[i]; }

  constexpr void set_header(std::uint8_t header) { header_ = header; }
  /// Replaces the link bits (safelink's sequence bits), keeping port and channel.
  constexpr void set_link_bits(std::uint8_t bits) {
    header_ = static_cast<std::uint8_t>((header_ & kHeaderMask) | (bits & 0x0Cu));
  }
  /// Appends one byte; false (and no change) when the payload is full.
  constexpr bool push_back(std::uint8_t b) {
    if (size_ >= kMaxPayload) return false;
    data_[size_++] = b;
    return true;
  }
  /// Empties the payload, keeping the header.
  constexpr void clear() {
    data_ = {};
    size_ = 0;
  }
  /// Writes header then payload into out[0..cap); returns the bytes written
  /// (1 + size()), or 0 when cap is too small.
  std::size_t ToBytes(std::uint8_t* out, std::size_t cap) const;

 private:
  std::uint8_t header_ = 0;
  std::uint8_t size_ = 0;
  std::array<std::uint8_t, kMaxPayload> data_{};
};

/// Same header byte (link bits included) and same payload.
bool operator==(const Packet& a, const Packet& b);
inline bool operator!=(const Packet& a, const Packet& b) { return !(a == b); }

}  // namespace sblimp::crtp
