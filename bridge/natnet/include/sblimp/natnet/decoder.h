#pragma once
/// @file
/// NatNet datagram decoder: NAT_FRAMEOFDATA (rigid bodies and timing) and
/// NAT_SERVERINFO (the server's NatNet version and clock), NatNet 3.0 to 4.1+
/// as laid out in docs/natnet.md.
///
/// Inputs: one UDP datagram (bytes and length, the 4-byte header included),
/// and for frames the NatNet version the server announced in NAT_SERVERINFO
/// (multicast clients cannot change it; docs/natnet.md sect. 3).
/// Outputs: a Frame or ServerInfo in caller-provided storage, and a
/// DecodeStatus. No state, no allocation, no clock, no sockets.
///
/// Contract:
///   - Every read is bounds-checked against the payload (header count) and
///     the datagram; nothing reads out of bounds, whatever the bytes.
///   - Every count is an i32 checked >= 0 and against the bytes left (count x
///     smallest element size), so no loop runs longer than the packet allows.
///   - 4.1+: each section's byte count must equal the bytes its elements
///     take, and the skipped sections are parsed, not jumped over: a frame
///     decoded with the wrong version is refused, not misread.
///   - The frame must end exactly at the payload's end with the end-of-data
///     tag 0 (the reference PacketClient prints a warning when the processed
///     byte count differs; we refuse). Bytes after the payload, inside the
///     datagram, are ignored (docs/natnet.md sect. 2 only rejects len < 4 + count).
///   - Non-finite or negative frame timestamps are refused. A rigid body
///     with a NaN or non-unit quaternion does not fail the frame: it is
///     marked (RigidBody::issue) so the other bodies still fly.
///   - On failure, *out holds no rigid bodies (rigid_body_count == 0); its
///     other fields are unspecified.

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>

#include "sblimp/natnet/frame.h"
#include "sblimp/natnet/status.h"
#include "sblimp/natnet/version.h"

namespace sblimp::natnet {

/// NatNet ports and multicast group (docs/natnet.md sect. 1).
inline constexpr std::uint16_t kCommandPort = 1510;
inline constexpr std::uint16_t kDataPort = 1511;
inline constexpr const char* kMulticastGroup = "239.255.42.99";

/// Largest payload byte count a header may announce (NatNetTypes.h 4.3).
inline constexpr std::size_t kMaxPayloadBytes = 65503;
inline constexpr std::size_t kHeaderBytes = 4;
/// Longest datagram any NatNet message can be.
inline constexpr std::size_t kMaxDatagramBytes = kHeaderBytes + kMaxPayloadBytes;

/// Message ids (docs/natnet.md sect. 2).
enum class MessageId : std::uint16_t {
  kConnect = 0,
  kServerInfo = 1,
  kRequest = 2,
  kResponse = 3,
  kRequestModelDef = 4,
  kModelDef = 5,
  kRequestFrameOfData = 6,
  kFrameOfData = 7,
  kMessageString = 8,
  kDisconnect = 9,
  kKeepAlive = 10,
  kDisconnectByTimeout = 11,
  kEchoRequest = 12,
  kEchoResponse = 13,
  kDiscovery = 14,
  kUnrecognizedRequest = 100,
};

/// The 4-byte datagram header: u16 message id, u16 payload byte count.
struct MessageHeader {
  std::uint16_t message_id = 0;
  std::uint16_t payload_bytes = 0;  ///< excludes the 4 header bytes
};

/// Reads the header and checks len >= 4 + payload_bytes and
/// payload_bytes <= kMaxPayloadBytes. Any message id is accepted.
DecodeStatus DecodeHeader(const std::uint8_t* data, std::size_t len, MessageHeader* out);

/// Decodes a NAT_FRAMEOFDATA datagram sent by a server speaking `version`.
/// See the file comment for what is checked.
DecodeStatus DecodeFrame(const std::uint8_t* data, std::size_t len, Version version, Frame* out);

/// NAT_SERVERINFO payload (NatNetTypes.h sServerDescription, packed).
struct ServerInfo {
  /// Application name, NUL-terminated (the wire field is 256 bytes, NUL-padded).
  std::array<char, 256> application_name{};
  Version application_version;
  Version natnet_version;  ///< the version frames are sent in (multicast)
  /// NatNet 3.0+ servers add the fields below; false and zero before 3.0.
  bool has_connection_info = false;
  /// Ticks per second of the host clock that stamps Frame::*_ticks; 0 if the
  /// server sent 0 (ComputeLatency then returns nothing).
  std::uint64_t clock_frequency_hz = 0;
  std::uint16_t data_port = 0;
  bool multicast = false;
  std::array<std::uint8_t, 4> multicast_group{};  ///< IPv4, network order
};

/// Payload bytes of NAT_SERVERINFO: 264 before NatNet 3.0, 279 from 3.0 on.
inline constexpr std::size_t kServerInfoLegacyBytes = 264;
inline constexpr std::size_t kServerInfoBytes = 279;

/// Decodes a NAT_SERVERINFO datagram. Refuses a name without NUL in its 256
/// bytes, a 3.0+ server that sends fewer than 279 payload bytes, and a
/// multicast flag other than 0 or 1. Longer payloads are accepted (later
/// servers may append fields; the known ones keep their offsets). It does
/// not overlay a struct (the sample's `sPacket` moves the payload to offset
/// 8 on LP64 Linux, docs/natnet.md sect. 3).
DecodeStatus DecodeServerInfo(const std::uint8_t* data, std::size_t len, ServerInfo* out);

/// Latencies from a frame's host-clock ticks, as the NatNet SDK's
/// SampleClient defines them (NatNet 3.0 removed the f32 software-latency
/// field, docs/natnet.md sect. 4).
struct Latency {
  /// Motive's processing: transmit - camera data received [s].
  double software_s = 0.0;
  /// Photons to network: transmit - camera mid-exposure [s]. Only Ethernet
  /// cameras report mid-exposure; false when it is 0 or out of order.
  bool has_system = false;
  double system_s = 0.0;
};

/// Nothing when clock_frequency_hz is 0 or transmit precedes data received.
std::optional<Latency> ComputeLatency(const Frame& frame, std::uint64_t clock_frequency_hz);

}  // namespace sblimp::natnet
