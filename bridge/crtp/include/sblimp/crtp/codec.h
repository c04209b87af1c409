#pragma once
/// @file
/// Codec: Message <-> Packet, byte for byte as cflib sends and the Crazyflie
/// firmware answers.
///
/// Contract
/// - Encode(message, protocol_version) produces the packet cflib would send
///   for an uplink message at that CRTP protocol version (platform port 13
///   ch 1 reports it), or the packet the firmware would send for a downlink
///   message (useful for fake vehicles in tests). Version-dependent choices:
///     generic commander velocity_world/zdistance/hover: types 8/9/10 at
///       >= 9, legacy 1/2/5 at <= 8 (1 and 5 with the yaw rate negated);
///     go_to: GO_TO_2 (12) at >= 8, GO_TO (4) below, where linear must be
///       false;
///     emergency stop and its watchdog: supervisor port 9 at >= 12,
///       localization port 6 below; arming and crash recovery need >= 12;
///     log and param: V2 commands, which need >= 4.
///   Float fields must be finite (kNotFinite): a NaN setpoint never leaves.
/// - Decode(packet, direction) reads a packet that travels in `direction`
///   (the same port/channel carries different layouts each way: a log start
///   request `03 id period` and its reply `03 id errno` are both 3 bytes).
///   Decoding does not depend on the protocol version: legacy and current
///   type numbers are disjoint, and legacy packets decode to the same struct
///   (signs undone). Link bits are ignored. Every malformed packet decodes
///   to an Error with its reason: short, long, bad item multiple, unknown
///   port/channel/type, bool bytes other than 0/1, non-finite floats, TOC
///   replies without NUL-terminated printable names or with bad types, and
///   the firmware's "index out of range" TOC answer (kTocIndexOutOfRange).
///   Uplink decoding is strict enough that re-encoding a decoded packet (at
///   a protocol version that has its type) gives back the same bytes.
///   Downlink replies are read as cflib reads them: every field must be
///   there (shorter is kTooShort), and for the kinds IgnoresTrailingBytes()
///   names, bytes after the fields are ignored, as cflib ignores them; the
///   firmware sends such bytes (its protocol version reply is `00` then a
///   4-byte int). Re-encoding those gives the canonical packet, which
///   decodes to the same message. The version reply is encoded as the
///   firmware writes it (5 bytes).
/// - Neither function allocates or reads past packet.size().
///
/// Reference: docs/crtp.md and the sources it cites.

#include <cstdint>

#include "sblimp/crtp/error.h"
#include "sblimp/crtp/messages.h"
#include "sblimp/crtp/packet.h"

namespace sblimp::crtp {

/// Newest CRTP protocol version whose packets this codec knows.
inline constexpr std::uint8_t kLatestProtocolVersion = 12;

/// Which way a packet travels.
enum class Direction : std::uint8_t {
  kToCrazyflie,    ///< uplink: host -> vehicle (what cflib sends)
  kFromCrazyflie,  ///< downlink: vehicle -> host (what the firmware sends)
};

/// Encodes a message (see the file contract for version rules).
Result<Packet> Encode(const Message& message,
                      std::uint8_t protocol_version = kLatestProtocolVersion);

/// Decodes a packet travelling in `direction`.
Result<Message> Decode(const Packet& packet, Direction direction);

/// The direction a message travels (NullPacket and SafelinkEnable: uplink).
Direction DirectionOf(const Message& message);

/// True for the downlink replies whose decoder reads its fields and ignores
/// any bytes after them, as cflib does: protocol_version_reply,
/// log_toc_info_reply, log_toc_item_reply (after the name's NUL),
/// log_control_reply, param_toc_info_reply, param_toc_item_reply,
/// param_set_by_name_reply, supervisor_state, arming_reply,
/// crash_recovery_reply. (Param values and log records carry their own
/// length; every uplink layout is exact.)
bool IgnoresTrailingBytes(const Message& message);

/// The message's kind, named after cflib's call where there is one:
/// "velocity_world", "extpose", "takeoff", "log_create_block", ...
const char* KindName(const Message& message);

}  // namespace sblimp::crtp
