#include "sblimp/link/udp_address.h"

#include <netdb.h>
#include <sys/socket.h>

namespace sblimp::link {

bool ResolveUdp(const UdpUri& uri, bool passive, sockaddr_in* out, std::string* error) {
  addrinfo hints{};
  hints.ai_family = AF_INET;
  hints.ai_socktype = SOCK_DGRAM;
  if (passive) hints.ai_flags = AI_PASSIVE;
  addrinfo* found = nullptr;
  const std::string port = std::to_string(uri.port);
  if (const int rc = ::getaddrinfo(uri.host.c_str(), port.c_str(), &hints, &found); rc != 0) {
    *error = "udp://" + uri.host + ":" + port + ": " + ::gai_strerror(rc);
    return false;
  }
  *out = *reinterpret_cast<const sockaddr_in*>(found->ai_addr);
  ::freeaddrinfo(found);
  return true;
}

}  // namespace sblimp::link
