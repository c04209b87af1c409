#pragma once
/// @file
/// The link layer's names for the address grammar (sblimp/address/address.h,
/// which owns it): radio:// and udp:// URIs, parsed strictly.

#include "sblimp/address/address.h"

namespace sblimp::link {

using address::DataRate;
using address::LinkUri;
using address::ParseUri;
using address::RadioUri;
using address::ToString;
using address::UdpUri;
using address::UriResult;

}  // namespace sblimp::link
