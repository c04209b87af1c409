#include "sblimp/link/usb_device.h"

#include <libusb.h>

#include <climits>
#include <string>
#include <utility>

namespace sblimp::link {
namespace {

// cflib's _send_vendor_setup timeout.
constexpr unsigned kControlTimeout_ms = 1000;

constexpr const char* kUdevHint =
    "install a udev rule such as SUBSYSTEM==\"usb\", ATTRS{idVendor}==\"1915\", "
    "ATTRS{idProduct}==\"7777\", MODE=\"0664\", GROUP=\"plugdev\" in "
    "/etc/udev/rules.d/99-bitcraze.rules, add yourself to plugdev and replug the dongle";

std::string LibusbError(int rc) { return libusb_error_name(rc); }

UsbStatus FromLibusb(int rc, int transferred, const char* what) {
  if (rc == LIBUSB_SUCCESS) return UsbStatus::Ok(static_cast<std::size_t>(transferred));
  const std::string why = std::string(what) + ": " + LibusbError(rc);
  if (rc == LIBUSB_ERROR_TIMEOUT) return UsbStatus::Timeout(why);
  return UsbStatus::Error(why);
}

// A context that exits itself unless handed on.
struct ContextGuard {
  libusb_context* context = nullptr;
  ~ContextGuard() {
    if (context != nullptr) libusb_exit(context);
  }
  libusb_context* release() { return std::exchange(context, nullptr); }
};

struct DeviceListGuard {
  libusb_device** list = nullptr;
  ~DeviceListGuard() {
    if (list != nullptr) libusb_free_device_list(list, 1);
  }
};

}  // namespace

LibusbDevice::LibusbDevice(libusb_context* context, libusb_device_handle* handle,
                           std::uint16_t bcd_device, std::string serial)
    : context_(context), handle_(handle), bcd_device_(bcd_device), serial_(std::move(serial)) {}

LibusbDevice::~LibusbDevice() {
  if (handle_ != nullptr) {
    libusb_release_interface(handle_, 0);  // nothing useful to do on failure in a destructor
    libusb_close(handle_);
  }
  if (context_ != nullptr) libusb_exit(context_);
}

UsbStatus LibusbDevice::ControlOut(std::uint8_t request, std::uint16_t value, std::uint16_t index,
                                   const std::uint8_t* data, std::size_t n) {
  if (n > UINT16_MAX) return UsbStatus::Error("control transfer: data stage too long");
  // libusb takes a non-const buffer for both directions; an OUT transfer only reads it.
  const int rc = libusb_control_transfer(
      handle_, LIBUSB_REQUEST_TYPE_VENDOR | LIBUSB_RECIPIENT_DEVICE | LIBUSB_ENDPOINT_OUT, request,
      value, index, const_cast<unsigned char*>(data), static_cast<std::uint16_t>(n),
      kControlTimeout_ms);
  if (rc < 0) return FromLibusb(rc, 0, "control transfer");
  return UsbStatus::Ok(static_cast<std::size_t>(rc));
}

UsbStatus LibusbDevice::BulkOut(std::uint8_t endpoint, const std::uint8_t* data, std::size_t n,
                                int timeout_ms) {
  if (n > INT_MAX) return UsbStatus::Error("bulk out: too long");
  int transferred = 0;
  const int rc = libusb_bulk_transfer(handle_, endpoint, const_cast<unsigned char*>(data),
                                      static_cast<int>(n), &transferred,
                                      static_cast<unsigned>(timeout_ms < 0 ? 0 : timeout_ms));
  UsbStatus status = FromLibusb(rc, transferred, "bulk out");
  if (status.ok() && status.bytes != n) {
    return UsbStatus::Error("bulk out: sent " + std::to_string(status.bytes) + " of " +
                            std::to_string(n) + " bytes");
  }
  return status;
}

UsbStatus LibusbDevice::BulkIn(std::uint8_t endpoint, std::uint8_t* buffer, std::size_t capacity,
                               int timeout_ms) {
  if (capacity > INT_MAX) capacity = INT_MAX;
  int transferred = 0;
  const int rc = libusb_bulk_transfer(handle_, endpoint, buffer, static_cast<int>(capacity),
                                      &transferred,
                                      static_cast<unsigned>(timeout_ms < 0 ? 0 : timeout_ms));
  return FromLibusb(rc, transferred, "bulk in");
}

OpenedUsbDevice OpenCrazyradio(int dongle_index) {
  OpenedUsbDevice out;
  const std::string who = "Crazyradio #" + std::to_string(dongle_index) + " (USB 1915:7777)";
  if (dongle_index < 0) {
    out.error = who + ": dongle index must be >= 0";
    return out;
  }
  ContextGuard ctx;
  if (const int rc = libusb_init(&ctx.context); rc != LIBUSB_SUCCESS) {
    ctx.context = nullptr;
    // No USB at all (a container without /dev/bus/usb) is still "no dongle".
    out.error = "no Crazyradio (USB 1915:7777) found; libusb could not start: " + LibusbError(rc);
    return out;
  }
  DeviceListGuard devices;
  const ssize_t count = libusb_get_device_list(ctx.context, &devices.list);
  if (count < 0) {
    out.error = "no Crazyradio (USB 1915:7777) found; listing USB devices failed: " +
                LibusbError(static_cast<int>(count));
    return out;
  }
  int radios_seen = 0;
  for (ssize_t i = 0; i < count; ++i) {
    libusb_device* dev = devices.list[i];
    libusb_device_descriptor desc{};
    if (libusb_get_device_descriptor(dev, &desc) != LIBUSB_SUCCESS) continue;
    if (desc.idVendor != kCrazyradioVid || desc.idProduct != kCrazyradioPid) continue;
    if (radios_seen++ != dongle_index) continue;

    libusb_device_handle* handle = nullptr;
    if (const int rc = libusb_open(dev, &handle); rc != LIBUSB_SUCCESS) {
      out.error = who + " found but cannot be opened: " + LibusbError(rc);
      if (rc == LIBUSB_ERROR_ACCESS) out.error += " (permission denied: " + std::string(kUdevHint) + ")";
      return out;
    }
    if (const int rc = libusb_claim_interface(handle, 0); rc != LIBUSB_SUCCESS) {
      libusb_close(handle);
      out.error = who + ": cannot claim interface 0: " + LibusbError(rc);
      if (rc == LIBUSB_ERROR_BUSY) out.error += " (another program, e.g. cfclient, holds the dongle)";
      if (rc == LIBUSB_ERROR_ACCESS) out.error += " (permission denied: " + std::string(kUdevHint) + ")";
      return out;
    }
    std::string serial;
    if (desc.iSerialNumber != 0) {
      unsigned char text[64] = {};
      const int n = libusb_get_string_descriptor_ascii(handle, desc.iSerialNumber, text, sizeof text);
      if (n > 0) serial.assign(reinterpret_cast<const char*>(text), static_cast<std::size_t>(n));
    }
    out.device = std::make_unique<LibusbDevice>(ctx.release(), handle, desc.bcdDevice,
                                                std::move(serial));
    return out;
  }
  if (radios_seen == 0) {
    out.error = "no Crazyradio (USB 1915:7777) found; " + std::to_string(count) +
                " USB devices seen";
    // Seeing no device at all usually means USB is not visible here, not that
    // the dongle is unplugged.
    if (count == 0) out.error += " (is /dev/bus/usb visible, e.g. passed into the container?)";
  } else {
    out.error = who + " not found: only " + std::to_string(radios_seen) +
                " Crazyradio(s) among " + std::to_string(count) + " USB devices";
  }
  return out;
}

}  // namespace sblimp::link
