#include <memory>
#include <type_traits>
#include <variant>

#include "sblimp/link/crtp_link.h"
#include "sblimp/link/udp_transport.h"

namespace sblimp::link {

OpenedLink OpenLink(const LinkUri& uri) {
  OpenedLink out;
  if (const auto* udp = std::get_if<UdpUri>(&uri)) {
    auto transport = std::make_unique<UdpTransport>(*udp);
    if (!transport->ok()) {
      out.error = transport->error();
      return out;
    }
    out.link = std::move(transport);
    return out;
  }
  // TODO(crazyradio): the Crazyradio transport lands next.
  out.error = ToString(uri) + ": radio links are not built yet";
  return out;
}

}  // namespace sblimp::link
