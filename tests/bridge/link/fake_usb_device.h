#pragma once
// FakeUsbDevice: a UsbDevice that records every request as one text line and
// answers bulk IN from a script, then from a responder (e.g. FakeCrazyflie).
//   ctrl 0x40 req=0x01 value=80 index=0 data=
//   ctrl 0x40 req=0x02 value=0 index=0 data=e7e7e7e7e7
//   bulk_out ep=0x01 7000
//   bulk_in ep=0x81 -> 01f3
// Shared state lives in a Log held by shared_ptr, so a test keeps reading it
// after the device itself moved into a Crazyradio.

#include <cstdint>
#include <cstdio>
#include <deque>
#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "sblimp/link/usb_device.h"

namespace sblimp::link::testing {

using Bytes = std::vector<std::uint8_t>;

inline std::string Hex(const std::uint8_t* data, std::size_t n) {
  std::string out;
  char b[3];
  for (std::size_t i = 0; i < n; ++i) {
    std::snprintf(b, sizeof b, "%02x", data[i]);
    out += b;
  }
  return out;
}
inline std::string Hex(const Bytes& bytes) { return Hex(bytes.data(), bytes.size()); }

struct FakeUsbLog {
  std::vector<std::string> lines;
  // Bulk IN answers, in order; each is the status byte then the ack payload.
  std::deque<Bytes> script;
  // Used when the script is empty: frame that went out -> what comes back in.
  std::function<Bytes(const Bytes& out)> responder;
  Bytes last_out;
  bool fail_control = false;
  std::size_t controls = 0;

  std::vector<std::string> Take() { return std::exchange(lines, {}); }
  std::size_t CountPrefix(const std::string& prefix) const {
    std::size_t n = 0;
    for (const auto& l : lines) n += l.compare(0, prefix.size(), prefix) == 0 ? 1 : 0;
    return n;
  }
};

class FakeUsbDevice final : public UsbDevice {
 public:
  explicit FakeUsbDevice(std::shared_ptr<FakeUsbLog> log, std::uint16_t bcd = 0x9955)
      : log_(std::move(log)), bcd_(bcd) {}

  UsbStatus ControlOut(std::uint8_t request, std::uint16_t value, std::uint16_t index,
                       const std::uint8_t* data, std::size_t n) override {
    char head[64];
    std::snprintf(head, sizeof head, "ctrl 0x40 req=0x%02x value=%u index=%u data=", request,
                  static_cast<unsigned>(value), static_cast<unsigned>(index));
    log_->lines.push_back(head + Hex(data, n));
    ++log_->controls;
    if (log_->fail_control) return UsbStatus::Error("fake: control failed");
    return UsbStatus::Ok(n);
  }

  UsbStatus BulkOut(std::uint8_t endpoint, const std::uint8_t* data, std::size_t n,
                    int /*timeout_ms*/) override {
    char head[32];
    std::snprintf(head, sizeof head, "bulk_out ep=0x%02x ", endpoint);
    log_->lines.push_back(head + Hex(data, n));
    log_->last_out.assign(data, data + n);
    return UsbStatus::Ok(n);
  }

  UsbStatus BulkIn(std::uint8_t endpoint, std::uint8_t* buffer, std::size_t capacity,
                   int /*timeout_ms*/) override {
    Bytes in;
    if (!log_->script.empty()) {
      in = log_->script.front();
      log_->script.pop_front();
    } else if (log_->responder) {
      in = log_->responder(log_->last_out);
    } else {
      log_->lines.push_back("bulk_in timeout");
      return UsbStatus::Timeout("fake: nothing scripted");
    }
    char head[32];
    std::snprintf(head, sizeof head, "bulk_in ep=0x%02x -> ", endpoint);
    log_->lines.push_back(head + Hex(in));
    const std::size_t n = in.size() < capacity ? in.size() : capacity;
    for (std::size_t i = 0; i < n; ++i) buffer[i] = in[i];
    return UsbStatus::Ok(n);
  }

  std::uint16_t bcd_device() const override { return bcd_; }
  std::string serial() const override { return "FAKE0001"; }

 private:
  std::shared_ptr<FakeUsbLog> log_;
  std::uint16_t bcd_;
};

// The Crazyflie's side of the radio protocol as crazyflie2-nrf-firmware
// esb.c implements it: safelink request echo and counter reset, uplink
// de-duplication on bit 3, new ack data only when bit 2 moved on, empty acks
// 0xF3|curr_down<<2. Downlink packets to send are queued in `tx`. drop_acks
// makes the next N transmissions come back unacked (status 0) without the
// Crazyflie seeing them; lose_ack_after_rx makes it take the packet but the
// ack go missing (the radio-level retry case).
struct FakeCrazyflie {
  bool has_safelink = false;
  unsigned curr_up = 1, curr_down = 1;
  std::deque<Bytes> tx;       // downlink packets, header first
  std::vector<Bytes> rx;      // uplink packets taken (null packets excluded)
  Bytes last_sent;            // what the last ack carried (resent on a retry)
  bool last_sent_from_tx = false;
  int drop_acks = 0;
  int lose_ack_after_rx = 0;

  Bytes Answer(const Bytes& p) {
    if (drop_acks > 0) {
      --drop_acks;
      return {0x00};
    }
    Bytes ack = Process(p);
    if (lose_ack_after_rx > 0) {
      --lose_ack_after_rx;
      return {0x00};
    }
    Bytes in{0x01};
    in.insert(in.end(), ack.begin(), ack.end());
    return in;
  }

 private:
  Bytes Process(const Bytes& p) {
    if (p.size() == 3 && (p[0] & 0xF3) == 0xF3 && p[1] == 0x05) {
      has_safelink = p[2] != 0;
      if (last_sent_from_tx && !tx.empty()) tx.pop_front();  // esb.c setupTx: it went out
      curr_up = 1;
      curr_down = 1;
      last_sent = p;
      last_sent_from_tx = false;
      return p;
    }
    const bool is_null = (p[0] & 0xF3) == 0xF3;
    if (!has_safelink || ((p[0] & 0x08u) >> 3) != curr_up) {
      if (!is_null) rx.push_back(p);
      curr_up = 1 - curr_up;
    }
    if (!has_safelink || ((p[0] & 0x04u) >> 2) != curr_down) {
      curr_down = 1 - curr_down;
      if (last_sent_from_tx && !tx.empty()) tx.pop_front();  // the last one got through
      if (!tx.empty()) {
        last_sent = tx.front();
        if (has_safelink) last_sent[0] = static_cast<std::uint8_t>((last_sent[0] & 0xF3) | curr_down << 2);
        last_sent_from_tx = true;
      } else {
        last_sent = {static_cast<std::uint8_t>(0xF3 | curr_down << 2)};
        last_sent_from_tx = false;
      }
    }
    return last_sent;  // a retry (bit 2 unchanged) resends the previous ack
  }
};

}  // namespace sblimp::link::testing
