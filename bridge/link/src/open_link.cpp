#include <map>
#include <memory>
#include <mutex>
#include <type_traits>
#include <variant>

#include "sblimp/link/crazyradio.h"
#include "sblimp/link/crtp_link.h"
#include "sblimp/link/radio_link.h"
#include "sblimp/link/udp_transport.h"
#include "sblimp/link/usb_device.h"

namespace sblimp::link {
namespace {

// One Crazyradio per dongle index for the whole process: every radio:// link
// on that dongle shares it (and its lock). Weak: the dongle is closed when its
// last link goes.
class RadioRegistry {
 public:
  struct Found {
    std::shared_ptr<Crazyradio> radio;
    std::string error;
  };

  Found Get(int dongle) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (auto radio = radios_[dongle].lock()) return {radio, {}};
    OpenedUsbDevice usb = OpenCrazyradio(dongle);
    if (!usb.device) return {nullptr, usb.error};
    auto radio = std::make_shared<Crazyradio>(std::move(usb.device));
    if (!radio->ok()) return {nullptr, radio->error()};
    radios_[dongle] = radio;
    return {radio, {}};
  }

 private:
  std::mutex mutex_;
  std::map<int, std::weak_ptr<Crazyradio>> radios_;
};

RadioRegistry& Registry() {
  static RadioRegistry registry;  // process-wide on purpose: a dongle is a process-wide resource
  return registry;
}

}  // namespace

SharedRadio SharedCrazyradio(int dongle) {
  RadioRegistry::Found found = Registry().Get(dongle);
  return SharedRadio{std::move(found.radio), std::move(found.error)};
}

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
  const auto& radio_uri = std::get<RadioUri>(uri);
  RadioRegistry::Found found = Registry().Get(radio_uri.dongle);
  if (!found.radio) {
    out.error = ToString(uri) + ": " + found.error;
    return out;
  }
  auto link = std::make_unique<RadioLink>(found.radio, radio_uri);
  if (!link->ok()) {
    out.error = link->error();
    return out;
  }
  out.link = std::move(link);
  return out;
}

}  // namespace sblimp::link
