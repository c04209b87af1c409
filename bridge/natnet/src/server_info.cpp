// NAT_SERVERINFO, read field by field at its packed offsets (docs/natnet.md sect. 3).
#include <cstring>

#include "detail/byte_reader.h"
#include "sblimp/natnet/decoder.h"

namespace sblimp::natnet {

namespace {

constexpr std::size_t kNameBytes = 256;

bool ReadVersion(detail::ByteReader& r, Version* v) {
  return r.ReadU8(&v->major) && r.ReadU8(&v->minor) && r.ReadU8(&v->build) &&
         r.ReadU8(&v->revision);
}

}  // namespace

DecodeStatus DecodeServerInfo(const std::uint8_t* data, std::size_t len, ServerInfo* out) {
  MessageHeader h;
  if (const DecodeStatus s = DecodeHeader(data, len, &h); !s) return s;
  if (h.message_id != static_cast<std::uint16_t>(MessageId::kServerInfo))
    return DecodeStatus::Fail(DecodeError::kWrongMessage, "header.message_id", 0, h.message_id);
  if (h.payload_bytes < kServerInfoLegacyBytes)
    return DecodeStatus::Fail(DecodeError::kTruncated, "header.payload_bytes", 2, h.payload_bytes);

  const std::uint8_t* name = data + kHeaderBytes;
  const void* nul = std::memchr(name, 0, kNameBytes);
  if (nul == nullptr)
    return DecodeStatus::Fail(DecodeError::kBadString, "application_name", kHeaderBytes);
  ServerInfo info;
  const std::size_t chars = static_cast<std::size_t>(static_cast<const std::uint8_t*>(nul) - name);
  std::memcpy(info.application_name.data(), name, chars);  // the rest stays NUL

  detail::ByteReader r(data, kHeaderBytes + kNameBytes, kHeaderBytes + h.payload_bytes);
  (void)(ReadVersion(r, &info.application_version) && ReadVersion(r, &info.natnet_version));

  if (info.natnet_version.major >= 3) {
    if (h.payload_bytes < kServerInfoBytes)
      return DecodeStatus::Fail(DecodeError::kTruncated, "connection_info", r.offset(),
                                h.payload_bytes);
    std::uint8_t multicast = 0;
    (void)(r.ReadU64(&info.clock_frequency_hz) && r.ReadU16(&info.data_port) &&
           r.ReadU8(&multicast));
    if (multicast > 1)
      return DecodeStatus::Fail(DecodeError::kOutOfRange, "multicast", r.offset() - 1, multicast);
    info.multicast = multicast == 1;
    for (std::uint8_t& b : info.multicast_group) (void)r.ReadU8(&b);
    info.has_connection_info = true;
  }
  *out = info;
  return DecodeStatus::Ok();
}

}  // namespace sblimp::natnet
