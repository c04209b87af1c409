#pragma once
/// @file
/// Crazyradio: one Crazyradio dongle (PA or 2.0) driven over a UsbDevice.
///
/// Contract
/// - The constructor runs cflib's open sequence (crazyradio.py
///   Crazyradio.__init__; docs/crtp.md "Crazyradio USB"): data rate 2M, channel 2,
///   continuous carrier off, address E7E7E7E7E7, power 0 dBm, ARC 3,
///   ARD 0xA0 (32-byte ack payload), ack on. ok() is false (error() says why)
///   when a vendor request of that sequence fails.
/// - Setters remember what the dongle was last told and skip the vendor
///   request when the value is already set, as cflib's set_channel /
///   set_address / set_data_rate do: several Crazyflies share one radio and
///   switching between them must only send what changes (each request costs
///   about 1 ms of USB setup time). A failed request forgets the value, so the
///   next setter call sends it again.
/// - SendPacket(): one bulk OUT of the frame, one bulk IN of the status byte
///   and ack payload (cflib send_packet, 1000 ms timeouts). Status byte bit 0
///   ack received, bit 1 power detector, bits 7-4 retry count; a status of 0
///   is "no ack" (cflib then reports retries = ARC).
/// - SendBroadcast(): address FFE7E7E7E7 with ack disabled, no IN transfer,
///   no safelink; ack and address are restored afterwards, so the radio is
///   left as the caller found it. A frame of 33..64 bytes is sent by the
///   dongle as two no-ack packets of half the length each.
/// - Model: Crazyradio 2.0 vs PA from bcdDevice (see ModelFromBcdDevice).
///   Crazyradio 2.0 does not do 250K nor channels above 100: CheckUri()
///   refuses such links and SetChannel/SetDataRate refuse such values.
/// - Thread-safe: several RadioLinks, possibly on different threads, share
///   one Crazyradio. Exchange() configures and sends under one lock so a
///   packet always leaves on its own link's channel, rate and address.

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <string>

#include "sblimp/link/uri.h"
#include "sblimp/link/usb_device.h"

namespace sblimp::link {

/// Vendor requests (bmRequestType 0x40, wIndex 0; docs/crtp.md "Crazyradio USB").
enum class RadioRequest : std::uint8_t {
  kSetChannel = 0x01,
  kSetAddress = 0x02,
  kSetDataRate = 0x03,
  kSetPower = 0x04,
  kSetArd = 0x05,
  kSetArc = 0x06,
  kAckEnable = 0x10,
  kSetContCarrier = 0x20,
};

enum class RadioModel : std::uint8_t { kCrazyradioPA, kCrazyradio2 };
/// "Crazyradio PA" / "Crazyradio 2.0".
const char* ToString(RadioModel model);

/// bcdDevice major byte 0x00 (firmware 0.x) or 0x99 (the last official PA
/// firmware, 99.55) is a Crazyradio PA; any other major (1.x .. 5.x) is a
/// Crazyradio 2.0 in its PA-compatible mode (crazyflie-link-cpp
/// CrazyradioThread.cpp tells them apart the same way).
RadioModel ModelFromBcdDevice(std::uint16_t bcd_device);

/// Radio address used by broadcasts (docs/crtp.md "Crazyradio USB").
inline constexpr std::array<std::uint8_t, 5> kBroadcastAddress{0xFF, 0xE7, 0xE7, 0xE7, 0xE7};
/// Highest channel per model.
inline constexpr int kMaxChannelPA = 125;
inline constexpr int kMaxChannel2 = 100;
/// Largest radio frame, bytes (a 31-byte CRTP packet plus one spare).
inline constexpr std::size_t kMaxFrame_bytes = 32;

/// What EP 0x81 said after one transmission.
struct RadioAck {
  bool transfer_ok = false;     ///< both USB transfers worked; false: see Crazyradio::last_error()
  bool acked = false;           ///< status bit 0: the Crazyflie acked
  int retries = 0;              ///< status bits 7-4 (ARC when not acked, as cflib)
  bool power_detector = false;  ///< status bit 1
  std::array<std::uint8_t, kCrazyradioEpSize_bytes> payload{};  ///< ack payload (downlink frame)
  std::size_t payload_size = 0;
};

/// Settings of one link: what Exchange() applies before sending.
struct RadioTarget {
  int channel = 80;
  DataRate rate = DataRate::k2M;
  std::array<std::uint8_t, 5> address{0xE7, 0xE7, 0xE7, 0xE7, 0xE7};
};
RadioTarget TargetOf(const RadioUri& uri);

class Crazyradio {
 public:
  /// Takes the device and runs the open sequence.
  explicit Crazyradio(std::unique_ptr<UsbDevice> device);
  Crazyradio(const Crazyradio&) = delete;
  Crazyradio& operator=(const Crazyradio&) = delete;

  bool ok() const { return open_error_.empty(); }
  /// Why the open sequence failed ("" when ok()).
  const std::string& error() const { return open_error_; }
  /// The last failure of any request or transfer (for logs).
  std::string last_error() const;

  RadioModel model() const { return model_; }
  std::uint16_t bcd_device() const { return bcd_device_; }
  std::string serial() const;

  /// "" when this radio can carry the URI's channel and rate; otherwise
  /// a message naming the model and the value it cannot do.
  std::string CheckUri(const RadioUri& uri) const;

  // Setters: true when the dongle holds the value (sent now or already set).
  bool SetChannel(int channel);
  bool SetDataRate(DataRate rate);
  bool SetAddress(const std::array<std::uint8_t, 5>& address);
  bool SetAckEnable(bool enable);
  /// 0..3 = -18/-12/-6/0 dBm.
  bool SetPower(int level);
  /// Auto retry count 0..15.
  bool SetArc(int count);
  /// Auto retry delay as ack payload length (0x80 | bytes), bytes 0..32.
  bool SetArdBytes(int bytes);
  bool SetContCarrier(bool active);

  /// One transmission with the current settings.
  RadioAck SendPacket(const std::uint8_t* frame, std::size_t n);
  /// Sets target's channel, rate and address (only what differs) and ack on,
  /// then sends, all under one lock.
  RadioAck Exchange(const RadioTarget& target, const std::uint8_t* frame, std::size_t n);
  /// Broadcast on the current channel and rate (1..64 bytes); false on a USB
  /// failure or a bad length.
  bool SendBroadcast(const std::uint8_t* frame, std::size_t n);
  /// Broadcast on target's channel and rate (its address is not used).
  bool SendBroadcast(const RadioTarget& target, const std::uint8_t* frame, std::size_t n);

  /// Vendor requests actually sent since construction (open sequence included).
  std::uint64_t vendor_requests() const;

 private:
  bool SendVendor(RadioRequest request, std::uint16_t value, const std::uint8_t* data,
                  std::size_t n);
  bool SetChannelLocked(int channel);
  bool SetDataRateLocked(DataRate rate);
  bool SetAddressLocked(const std::array<std::uint8_t, 5>& address);
  bool SetAckEnableLocked(bool enable);
  RadioAck SendPacketLocked(const std::uint8_t* frame, std::size_t n);
  bool SendBroadcastLocked(const std::uint8_t* frame, std::size_t n);

  mutable std::mutex mutex_;
  std::unique_ptr<UsbDevice> device_;
  std::uint16_t bcd_device_ = 0;
  RadioModel model_ = RadioModel::kCrazyradioPA;
  std::string open_error_;
  std::string last_error_;
  std::uint64_t vendor_requests_ = 0;
  int arc_ = 3;  // reported as the retry count of an unacked packet (cflib)
  // What the dongle was last told; empty = unknown (never set, or a request failed).
  std::optional<int> channel_;
  std::optional<DataRate> rate_;
  std::optional<std::array<std::uint8_t, 5>> address_;
  std::optional<bool> ack_enabled_;
};

}  // namespace sblimp::link
