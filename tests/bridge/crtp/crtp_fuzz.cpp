// libFuzzer target for the CRTP decoder.
//
// Input: byte 0 picks the direction (bit 0: 1 = from the Crazyflie), the rest
// is a raw packet, header first. Properties checked beyond "no crash, no
// out-of-bounds read" (ASan/UBSan catch those):
//   - a refusal always carries a code and a reason;
//   - whatever decodes re-encodes to the same bytes (link bits aside) at one
//     of the protocol versions that selects its type, and decoding that
//     packet again gives the same message;
//   - except a downlink reply of a kind that IgnoresTrailingBytes() (read as
//     cflib reads it: fields first, the rest ignored): it re-encodes to its
//     canonical packet on the same port and channel, which decodes to the
//     same message, and the packet was no shorter than that canonical one
//     unless its kind is the version reply (canonical: the firmware's 5
//     bytes; cflib needs 2).
// Built with libFuzzer by tests/bridge/crtp/fuzz (CI runs it for a bounded
// time) and, with a replay main, as the bridge_crtp_fuzz_replay unit test.

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <variant>

#include "sblimp/crtp/codec.h"

namespace {

[[noreturn]] void Fail() { std::abort(); }

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace sblimp::crtp;
  if (size == 0) return 0;
  const Direction dir = (data[0] & 1u) ? Direction::kFromCrazyflie : Direction::kToCrazyflie;
  const auto packet = Packet::FromBytes(data + 1, size - 1);
  if (!packet.ok()) {
    if (packet.error().code == ErrorCode::kNone || packet.error().reason[0] == '\0') Fail();
    return 0;
  }
  const auto message = Decode(*packet, dir);
  if (!message.ok()) {
    if (message.error().code == ErrorCode::kNone || message.error().reason[0] == '\0') Fail();
    return 0;
  }
  bool same = false;
  for (std::uint8_t proto :
       {std::uint8_t{7}, std::uint8_t{8}, std::uint8_t{11}, std::uint8_t{12}}) {
    const auto back = Encode(*message, proto);
    if (!back.ok()) continue;
    if ((back->header() & kHeaderMask) == (packet->header() & kHeaderMask) &&
        back->size() == packet->size() &&
        std::memcmp(back->data(), packet->data(), packet->size()) == 0) {
      same = true;
      const auto again = Decode(*back, dir);
      if (!again.ok() || !(*again == *message)) Fail();
    }
  }
  if (!same) {
    if (dir != Direction::kFromCrazyflie || !IgnoresTrailingBytes(*message)) Fail();
    const auto back = Encode(*message);
    if (!back.ok() || (back->header() & kHeaderMask) != (packet->header() & kHeaderMask)) Fail();
    if (back->size() > packet->size() && !std::holds_alternative<ProtocolVersionReply>(*message))
      Fail();
    const auto again = Decode(*back, dir);
    if (!again.ok() || !(*again == *message)) Fail();
  }
  return 0;
}
