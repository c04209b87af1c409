#pragma once
/// @file
/// The one place a udp:// URI becomes an IPv4 socket address, for the
/// client transport and the virtual Crazyflie's server alike.

#include <netinet/in.h>

#include <string>

#include "sblimp/link/uri.h"

namespace sblimp::link {

/// Resolves uri's host (a numeric IPv4 address or a name) and port.
/// `passive`: an address to bind to (AI_PASSIVE). False, with *error set to
/// "udp://HOST:PORT: why", when the host does not resolve.
bool ResolveUdp(const UdpUri& uri, bool passive, sockaddr_in* out, std::string* error);

}  // namespace sblimp::link
