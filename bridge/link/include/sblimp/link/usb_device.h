#pragma once
/// @file
/// UsbDevice: the few USB transfers a Crazyradio needs, behind an interface
/// so the radio logic above it is tested against a recorded fake.
///
/// Contract
/// - ControlOut(): one vendor OUT control request (bmRequestType 0x40) with
///   an optional data stage; 1000 ms timeout as cflib's _send_vendor_setup.
/// - BulkOut()/BulkIn(): one bulk transfer on an endpoint, waiting up to
///   timeout_ms. BulkIn returns how many bytes landed in the buffer.
/// - A failed transfer is a UsbStatus with kTimeout or kError and a reason;
///   nothing throws.
/// - bcd_device(): the device descriptor's bcdDevice (the Crazyradio's
///   firmware version, docs/crtp.md "Crazyradio USB"); serial(): its serial number
///   string ("" when it has none).
///
/// LibusbDevice is the real thing on libusb-1.0: it owns its libusb context
/// and handle (RAII), claims interface 0 on open and releases it on close.
/// OpenCrazyradio() finds the dongle_index-th device with VID:PID 1915:7777.
///
/// Reference: cflib drivers/crazyradio.py (_find_devices, send_packet,
/// _send_vendor_setup); crazyflie-link-cpp src/USBDevice.cpp.

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <utility>

// libusb stays a private dependency of sblimp_link: only its opaque types are
// named here.
struct libusb_context;
struct libusb_device_handle;

namespace sblimp::link {

/// Crazyradio USB identity (docs/crtp.md "Crazyradio USB").
inline constexpr std::uint16_t kCrazyradioVid = 0x1915;
inline constexpr std::uint16_t kCrazyradioPid = 0x7777;
/// Bulk endpoints, each with 64-byte packets.
inline constexpr std::uint8_t kCrazyradioEpOut = 0x01;
inline constexpr std::uint8_t kCrazyradioEpIn = 0x81;
inline constexpr std::size_t kCrazyradioEpSize_bytes = 64;

struct UsbStatus {
  enum class Code : std::uint8_t { kOk, kTimeout, kError };
  Code code = Code::kOk;
  std::size_t bytes = 0;  ///< bytes transferred (BulkIn: bytes in the buffer)
  std::string error;      ///< why, when not kOk

  bool ok() const { return code == Code::kOk; }
  static UsbStatus Ok(std::size_t n) { return UsbStatus{Code::kOk, n, {}}; }
  static UsbStatus Timeout(std::string why) { return UsbStatus{Code::kTimeout, 0, std::move(why)}; }
  static UsbStatus Error(std::string why) { return UsbStatus{Code::kError, 0, std::move(why)}; }
};

class UsbDevice {
 public:
  virtual ~UsbDevice() = default;
  /// Vendor OUT request (bmRequestType 0x40), data stage of n bytes (n may be 0).
  virtual UsbStatus ControlOut(std::uint8_t request, std::uint16_t value, std::uint16_t index,
                               const std::uint8_t* data, std::size_t n) = 0;
  virtual UsbStatus BulkOut(std::uint8_t endpoint, const std::uint8_t* data, std::size_t n,
                            int timeout_ms) = 0;
  virtual UsbStatus BulkIn(std::uint8_t endpoint, std::uint8_t* buffer, std::size_t capacity,
                           int timeout_ms) = 0;
  virtual std::uint16_t bcd_device() const = 0;
  virtual std::string serial() const = 0;
};

/// A Crazyradio opened with libusb-1.0. Move-only through unique_ptr; the
/// destructor releases interface 0, closes the handle and exits the context.
class LibusbDevice final : public UsbDevice {
 public:
  /// Takes ownership of an open handle (interface 0 claimed) and its context.
  LibusbDevice(libusb_context* context, libusb_device_handle* handle, std::uint16_t bcd_device,
               std::string serial);
  ~LibusbDevice() override;
  LibusbDevice(const LibusbDevice&) = delete;
  LibusbDevice& operator=(const LibusbDevice&) = delete;

  UsbStatus ControlOut(std::uint8_t request, std::uint16_t value, std::uint16_t index,
                       const std::uint8_t* data, std::size_t n) override;
  UsbStatus BulkOut(std::uint8_t endpoint, const std::uint8_t* data, std::size_t n,
                    int timeout_ms) override;
  UsbStatus BulkIn(std::uint8_t endpoint, std::uint8_t* buffer, std::size_t capacity,
                   int timeout_ms) override;
  std::uint16_t bcd_device() const override { return bcd_device_; }
  std::string serial() const override { return serial_; }

 private:
  libusb_context* context_ = nullptr;
  libusb_device_handle* handle_ = nullptr;
  std::uint16_t bcd_device_ = 0;
  std::string serial_;
};

struct OpenedUsbDevice {
  std::unique_ptr<UsbDevice> device;  ///< null on failure
  std::string error;                  ///< why, when device is null
};

/// Opens the dongle_index-th Crazyradio (0-based, in libusb's enumeration
/// order, as cflib's radio://N). Errors name "USB 1915:7777": none present
/// ("no Crazyradio (USB 1915:7777) found; N USB devices seen"), fewer than
/// dongle_index + 1 present, or present but not openable (permission: the
/// message gives the udev rule to install).
OpenedUsbDevice OpenCrazyradio(int dongle_index);

}  // namespace sblimp::link
