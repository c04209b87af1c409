#pragma once
/// @file
/// Link URIs as cflib writes them, parsed strictly:
///   radio://DONGLE/CHANNEL/RATE/ADDRESS   e.g. radio://0/80/2M/E7E7E7E701
///     DONGLE index 0..15, CHANNEL 0..125, RATE 250K | 1M | 2M, ADDRESS 10
///     hex digits (5 bytes, kept in URI order: the order the Crazyradio's
///     SET_RADIO_ADDRESS request sends them, docs/crtp.md). ADDRESS is optional
///     (default E7E7E7E7E7).
///   udp://HOST:PORT                       e.g. udp://127.0.0.1:19850
///     a simulated Crazyflie (CrazySim): raw CRTP packets in datagrams.
/// A bad URI is an error naming the part that is wrong.

#include <array>
#include <cstdint>
#include <string>
#include <variant>

namespace sblimp::link {

enum class DataRate : std::uint8_t { k250K = 0, k1M = 1, k2M = 2 };  ///< SET_DATA_RATE values

struct RadioUri {
  int dongle = 0;
  int channel = 80;
  DataRate rate = DataRate::k2M;
  std::array<std::uint8_t, 5> address{0xE7, 0xE7, 0xE7, 0xE7, 0xE7};
};

struct UdpUri {
  std::string host = "127.0.0.1";
  std::uint16_t port = 19850;
};

using LinkUri = std::variant<RadioUri, UdpUri>;

struct UriResult {
  bool ok = false;
  LinkUri uri;
  std::string error;  ///< when !ok: which part is wrong and why
};

UriResult ParseUri(const std::string& text);
/// The canonical text of a URI (ParseUri(ToString(u)) gives u back).
std::string ToString(const LinkUri& uri);

}  // namespace sblimp::link
