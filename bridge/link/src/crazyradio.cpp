#include "sblimp/link/crazyradio.h"

#include <cstdio>
#include <utility>

namespace sblimp::link {
namespace {

// cflib send_packet: 1000 ms for both the OUT and the IN transfer.
constexpr int kBulkTimeout_ms = 1000;

std::string Hex16(std::uint16_t v) {
  char text[8];
  std::snprintf(text, sizeof text, "0x%04x", v);
  return text;
}

const char* RateName(DataRate rate) {
  switch (rate) {
    case DataRate::k250K: return "250K";
    case DataRate::k1M: return "1M";
    case DataRate::k2M: return "2M";
  }
  return "?";
}

}  // namespace

const char* ToString(RadioModel model) {
  return model == RadioModel::kCrazyradio2 ? "Crazyradio 2.0" : "Crazyradio PA";
}

RadioModel ModelFromBcdDevice(std::uint16_t bcd_device) {
  const unsigned major = bcd_device >> 8;
  return (major == 0x00 || major == 0x99) ? RadioModel::kCrazyradioPA : RadioModel::kCrazyradio2;
}

RadioTarget TargetOf(const RadioUri& uri) { return RadioTarget{uri.channel, uri.rate, uri.address}; }

Crazyradio::Crazyradio(std::unique_ptr<UsbDevice> device) : device_(std::move(device)) {
  if (!device_) {
    open_error_ = "Crazyradio: no USB device";
    return;
  }
  bcd_device_ = device_->bcd_device();
  model_ = ModelFromBcdDevice(bcd_device_);
  std::lock_guard<std::mutex> lock(mutex_);
  // cflib Crazyradio.__init__ order: "reset the dongle to power up settings".
  // The cache starts empty, so every request of the sequence goes out.
  const bool ok = SetDataRateLocked(DataRate::k2M) && SetChannelLocked(2) &&
                  SendVendor(RadioRequest::kSetContCarrier, 0, nullptr, 0) &&
                  SetAddressLocked({0xE7, 0xE7, 0xE7, 0xE7, 0xE7}) &&
                  SendVendor(RadioRequest::kSetPower, 3, nullptr, 0) &&
                  SendVendor(RadioRequest::kSetArc, 3, nullptr, 0) &&
                  SendVendor(RadioRequest::kSetArd, 0x80 | 32, nullptr, 0) &&
                  SetAckEnableLocked(true);
  if (!ok) open_error_ = std::string(ToString(model_)) + " open sequence failed: " + last_error_;
}

std::string Crazyradio::last_error() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return last_error_;
}

std::string Crazyradio::serial() const { return device_ ? device_->serial() : std::string(); }

std::uint64_t Crazyradio::vendor_requests() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return vendor_requests_;
}

std::string Crazyradio::CheckUri(const RadioUri& uri) const {
  const std::string who = std::string(ToString(model_)) + " (bcdDevice " + Hex16(bcd_device_) + ")";
  if (model_ == RadioModel::kCrazyradio2) {
    if (uri.rate == DataRate::k250K) {
      return who + " does not do 250K; use 1M or 2M (radio://" + std::to_string(uri.dongle) +
             "/" + std::to_string(uri.channel) + "/" + RateName(uri.rate) + ")";
    }
    if (uri.channel > kMaxChannel2) {
      return who + " does not do channel " + std::to_string(uri.channel) + "; channels 0.." +
             std::to_string(kMaxChannel2) + " only";
    }
  }
  if (uri.channel < 0 || uri.channel > kMaxChannelPA) {
    return who + ": channel " + std::to_string(uri.channel) + " outside 0.." +
           std::to_string(kMaxChannelPA);
  }
  return {};
}

bool Crazyradio::SendVendor(RadioRequest request, std::uint16_t value, const std::uint8_t* data,
                            std::size_t n) {
  if (!device_) {
    last_error_ = "no USB device";
    return false;
  }
  const UsbStatus status =
      device_->ControlOut(static_cast<std::uint8_t>(request), value, 0, data, n);
  ++vendor_requests_;
  if (!status.ok()) {
    last_error_ = "vendor request " + Hex16(static_cast<std::uint16_t>(request)) + ": " +
                  status.error;
    return false;
  }
  return true;
}

bool Crazyradio::SetChannelLocked(int channel) {
  const int max_channel = model_ == RadioModel::kCrazyradio2 ? kMaxChannel2 : kMaxChannelPA;
  if (channel < 0 || channel > max_channel) {
    last_error_ = std::string(ToString(model_)) + ": channel " + std::to_string(channel) +
                  " outside 0.." + std::to_string(max_channel);
    return false;
  }
  if (channel_ == channel) return true;
  channel_.reset();
  if (!SendVendor(RadioRequest::kSetChannel, static_cast<std::uint16_t>(channel), nullptr, 0)) {
    return false;
  }
  channel_ = channel;
  return true;
}

bool Crazyradio::SetDataRateLocked(DataRate rate) {
  if (model_ == RadioModel::kCrazyradio2 && rate == DataRate::k250K) {
    last_error_ = "Crazyradio 2.0 does not do 250K";
    return false;
  }
  if (rate_ == rate) return true;
  rate_.reset();
  if (!SendVendor(RadioRequest::kSetDataRate, static_cast<std::uint16_t>(rate), nullptr, 0)) {
    return false;
  }
  rate_ = rate;
  return true;
}

bool Crazyradio::SetAddressLocked(const std::array<std::uint8_t, 5>& address) {
  if (address_ == address) return true;
  address_.reset();
  // Five data bytes in URI order, wValue 0 (cflib set_address).
  if (!SendVendor(RadioRequest::kSetAddress, 0, address.data(), address.size())) return false;
  address_ = address;
  return true;
}

bool Crazyradio::SetAckEnableLocked(bool enable) {
  if (ack_enabled_ == enable) return true;
  ack_enabled_.reset();
  if (!SendVendor(RadioRequest::kAckEnable, enable ? 1 : 0, nullptr, 0)) return false;
  ack_enabled_ = enable;
  return true;
}

bool Crazyradio::SetChannel(int channel) {
  std::lock_guard<std::mutex> lock(mutex_);
  return SetChannelLocked(channel);
}

bool Crazyradio::SetDataRate(DataRate rate) {
  std::lock_guard<std::mutex> lock(mutex_);
  return SetDataRateLocked(rate);
}

bool Crazyradio::SetAddress(const std::array<std::uint8_t, 5>& address) {
  std::lock_guard<std::mutex> lock(mutex_);
  return SetAddressLocked(address);
}

bool Crazyradio::SetAckEnable(bool enable) {
  std::lock_guard<std::mutex> lock(mutex_);
  return SetAckEnableLocked(enable);
}

bool Crazyradio::SetPower(int level) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (level < 0 || level > 3) {
    last_error_ = "radio power level " + std::to_string(level) + " outside 0..3";
    return false;
  }
  return SendVendor(RadioRequest::kSetPower, static_cast<std::uint16_t>(level), nullptr, 0);
}

bool Crazyradio::SetArc(int count) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (count < 0 || count > 15) {
    last_error_ = "ARC " + std::to_string(count) + " outside 0..15";
    return false;
  }
  if (!SendVendor(RadioRequest::kSetArc, static_cast<std::uint16_t>(count), nullptr, 0)) {
    return false;
  }
  arc_ = count;
  return true;
}

bool Crazyradio::SetArdBytes(int bytes) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (bytes < 0 || bytes > 32) {
    last_error_ = "ARD payload length " + std::to_string(bytes) + " bytes outside 0..32";
    return false;
  }
  return SendVendor(RadioRequest::kSetArd, static_cast<std::uint16_t>(0x80 | bytes), nullptr, 0);
}

bool Crazyradio::SetContCarrier(bool active) {
  std::lock_guard<std::mutex> lock(mutex_);
  return SendVendor(RadioRequest::kSetContCarrier, active ? 1 : 0, nullptr, 0);
}

RadioAck Crazyradio::SendPacketLocked(const std::uint8_t* frame, std::size_t n) {
  RadioAck ack;
  if (!device_) {
    last_error_ = "no USB device";
    return ack;
  }
  if (n == 0 || n > kMaxFrame_bytes) {
    last_error_ = "radio frame of " + std::to_string(n) + " bytes (1.." +
                  std::to_string(kMaxFrame_bytes) + ")";
    return ack;
  }
  const UsbStatus out = device_->BulkOut(kCrazyradioEpOut, frame, n, kBulkTimeout_ms);
  if (!out.ok()) {
    last_error_ = out.error;
    return ack;
  }
  std::array<std::uint8_t, kCrazyradioEpSize_bytes> in{};
  const UsbStatus status = device_->BulkIn(kCrazyradioEpIn, in.data(), in.size(), kBulkTimeout_ms);
  if (!status.ok() || status.bytes == 0) {
    last_error_ = status.ok() ? std::string("bulk in: empty status") : status.error;
    return ack;
  }
  ack.transfer_ok = true;
  const std::uint8_t s = in[0];
  if (s == 0) {
    // No ack at all: cflib reports the configured ARC as the retry count.
    ack.retries = arc_;
    return ack;
  }
  ack.acked = (s & 0x01u) != 0;
  ack.power_detector = (s & 0x02u) != 0;
  ack.retries = s >> 4;
  ack.payload_size = status.bytes - 1;
  for (std::size_t i = 0; i < ack.payload_size; ++i) ack.payload[i] = in[i + 1];
  return ack;
}

RadioAck Crazyradio::SendPacket(const std::uint8_t* frame, std::size_t n) {
  std::lock_guard<std::mutex> lock(mutex_);
  return SendPacketLocked(frame, n);
}

RadioAck Crazyradio::Exchange(const RadioTarget& target, const std::uint8_t* frame,
                              std::size_t n) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (!SetChannelLocked(target.channel) || !SetDataRateLocked(target.rate) ||
      !SetAddressLocked(target.address) || !SetAckEnableLocked(true)) {
    return RadioAck{};
  }
  return SendPacketLocked(frame, n);
}

bool Crazyradio::SendBroadcastLocked(const std::uint8_t* frame, std::size_t n) {
  if (!device_) {
    last_error_ = "no USB device";
    return false;
  }
  if (n == 0 || n > kCrazyradioEpSize_bytes) {
    last_error_ = "broadcast of " + std::to_string(n) + " bytes (1.." +
                  std::to_string(kCrazyradioEpSize_bytes) + ")";
    return false;
  }
  const std::optional<std::array<std::uint8_t, 5>> previous_address = address_;
  const bool previous_ack = ack_enabled_.value_or(true);
  if (!SetAddressLocked(kBroadcastAddress) || !SetAckEnableLocked(false)) return false;
  // Ack disabled: the dongle answers nothing on EP 0x81.
  const UsbStatus out = device_->BulkOut(kCrazyradioEpOut, frame, n, kBulkTimeout_ms);
  if (!out.ok()) last_error_ = out.error;
  // Restore even after a failed transfer: the next unicast packet needs its ack.
  bool restored = SetAckEnableLocked(previous_ack);
  if (previous_address) restored = SetAddressLocked(*previous_address) && restored;
  return out.ok() && restored;
}

bool Crazyradio::SendBroadcast(const std::uint8_t* frame, std::size_t n) {
  std::lock_guard<std::mutex> lock(mutex_);
  return SendBroadcastLocked(frame, n);
}

bool Crazyradio::SendBroadcast(const RadioTarget& target, const std::uint8_t* frame,
                               std::size_t n) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (!SetChannelLocked(target.channel) || !SetDataRateLocked(target.rate)) return false;
  return SendBroadcastLocked(frame, n);
}

}  // namespace sblimp::link
