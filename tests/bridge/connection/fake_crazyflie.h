#pragma once
// FakeCrazyflie: just enough firmware to connect to, in memory. It answers
// the version probe, serves a log TOC and a param TOC (ids are TOC indices,
// as in the firmware), acknowledges log control commands, records every
// uplink packet with the test time it arrived, and emits LogData for
// started blocks when the test advances time. FakeLink is the CrtpLink a
// Connection owns; several links over time (reconnects) talk to one
// FakeCrazyflie, as radios talk to one vehicle.

#include <cstdint>
#include <cstring>
#include <deque>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "sblimp/crtp/codec.h"
#include "sblimp/crtp/messages.h"
#include "sblimp/crtp/packet.h"
#include "sblimp/link/crtp_link.h"

namespace sblimp::connection::testing {

struct FakeVar {
  std::string group, name;
  std::uint8_t type = 7;  // log: LogType nibble; param: metadata byte
  float value = 0;        // log variables: what LogData carries (as float, or integer-cast)
};

inline std::vector<FakeVar> DefaultLogToc() {
  // Unrelated variables first and in between, so our ids are not 0..N.
  return {
      {"radio", "rssi", 1, 40},        {"stabilizer", "roll", 7, 1.5f},
      {"stabilizer", "pitch", 7, -2},  {"gyro", "x", 7, 10.5f},
      {"gyro", "y", 7, -20.25f},       {"pm", "state", 4, 0},
      {"gyro", "z", 7, 30},            {"acc", "z", 7, 1.0f},
      {"acc", "y", 7, -0.02f},         {"acc", "x", 7, 0.01f},
      {"stateEstimate", "qw", 7, 1.0f}, {"stateEstimate", "x", 7, 1.25f},
      {"stateEstimate", "y", 7, -0.5f}, {"stateEstimate", "z", 7, 0.75f},
      {"stateEstimate", "vx", 7, 0.1f}, {"stateEstimate", "vy", 7, 0.2f},
      {"stateEstimate", "vz", 7, -0.3f}, {"stateEstimate", "qx", 7, 0.0f},
      {"stateEstimate", "qy", 7, 0.0f}, {"stateEstimate", "qz", 7, 0.70710677f},
      {"pm", "vbat", 7, 3.95f},
      {"motor", "m1", 3, 0},
  };
}

inline std::vector<FakeVar> DefaultParamToc() {
  return {
      {"system", "selftestPassed", 0x08 | 0x40, 0},
      {"commander", "enHighLevel", 0x08, 0},
      {"pid_rate", "roll_kp", 0x06, 0},
      {"stabilizer", "estimator", 0x08, 0},
      {"stabilizer", "controller", 0x08, 0},  // uint8, id 4
      {"stabilizer", "stop", 0x08, 0},
      {"motorPowerSet", "enable", 0x08, 0},
  };
}

struct Received {
  std::int64_t t_ms = 0;
  crtp::Packet packet;
  crtp::Message message;  // decoded uplink (NullPacket when it did not decode)
  bool decoded = false;
};

struct FakeBlock {
  std::vector<crtp::LogBlockEntry> entries;
  bool started = false;
  int period_ms = 0;
  std::int64_t next_ms = 0;
};

class FakeCrazyflie {
 public:
  // Configuration.
  std::uint8_t protocol_version = 12;
  std::vector<FakeVar> log_toc = DefaultLogToc();
  std::vector<FakeVar> param_toc = DefaultParamToc();
  std::uint32_t log_crc = 0xC0FFEE01;
  std::uint32_t param_crc = 0xBADC0DE2;
  std::uint32_t ts_offset_ms = 1000;  // firmware tick = (now + offset) mod 2^24
  std::map<std::uint8_t, std::uint8_t> create_errno;  // block id -> errno for create
  bool mute = false;            // no replies, no log data
  int truncate_log_item = -1;   // index whose next reply is sent cut short (once)
  int reply_delay_ms = 0;       // replies to requests become readable this much later

  // What it saw.
  std::vector<Received> rx;
  int log_item_requests = 0;
  int param_item_requests = 0;
  int nulls = 0;
  std::map<std::uint8_t, FakeBlock> blocks;

  std::int64_t now_ms = 0;
  struct Out {
    std::int64_t ready_ms;
    crtp::Packet packet;
  };
  std::deque<Out> out;

  // Queues a reply (readable after reply_delay_ms); log data uses delay 0.
  void PushPacket(const crtp::Packet& p, int delay_ms) { out.push_back({now_ms + delay_ms, p}); }
  void Push(const crtp::Message& m) { Push(m, reply_delay_ms); }
  void Push(const crtp::Message& m, int delay_ms) {
    auto p = crtp::Encode(m, protocol_version);
    if (p.ok()) PushPacket(p.value(), delay_ms);
  }
  // The first packet that is readable now, in queue order.
  bool Pop(crtp::Packet* p) {
    for (auto it = out.begin(); it != out.end(); ++it) {
      if (it->ready_ms <= now_ms) {
        *p = it->packet;
        out.erase(it);
        return true;
      }
    }
    return false;
  }

  static crtp::Name N(const std::string& s) {
    crtp::Name n;
    crtp::Name::Make(s, &n);
    return n;
  }

  void OnUplink(const crtp::Packet& p) {
    Received r;
    r.t_ms = now_ms;
    r.packet = p;
    auto dec = crtp::Decode(p, crtp::Direction::kToCrazyflie);
    if (dec.ok()) {
      r.message = dec.value();
      r.decoded = true;
    }
    rx.push_back(r);
    if (!dec.ok()) return;
    const crtp::Message& m = dec.value();
    if (std::holds_alternative<crtp::NullPacket>(m)) ++nulls;
    if (mute) return;
    if (std::holds_alternative<crtp::ProtocolVersionRequest>(m)) {
      Push(crtp::ProtocolVersionReply{protocol_version});
    } else if (std::holds_alternative<crtp::LogTocInfoRequest>(m)) {
      Push(crtp::LogTocInfo{static_cast<std::uint16_t>(log_toc.size()), log_crc, 16, 128});
    } else if (const auto* li = std::get_if<crtp::LogTocItemRequest>(&m)) {
      ++log_item_requests;
      if (li->index >= log_toc.size()) return;
      const FakeVar& v = log_toc[li->index];
      auto pk = crtp::Encode(crtp::LogTocItem{li->index, v.type, N(v.group), N(v.name)});
      if (truncate_log_item == li->index && pk.ok()) {
        truncate_log_item = -1;
        // The header, the id and half a name: a reply cut short.
        auto cut = crtp::Packet::FromParts(pk.value().header(), pk.value().data(), 6);
        PushPacket(cut.value(), reply_delay_ms);
        return;
      }
      PushPacket(pk.value(), reply_delay_ms);
    } else if (std::holds_alternative<crtp::ParamTocInfoRequest>(m)) {
      Push(crtp::ParamTocInfo{static_cast<std::uint16_t>(param_toc.size()), param_crc});
    } else if (const auto* pi = std::get_if<crtp::ParamTocItemRequest>(&m)) {
      ++param_item_requests;
      if (pi->index >= param_toc.size()) return;
      const FakeVar& v = param_toc[pi->index];
      Push(crtp::ParamTocItem{pi->index, v.type, N(v.group), N(v.name)});
    } else if (const auto* pw = std::get_if<crtp::ParamWriteRequest>(&m)) {
      Push(crtp::ParamWriteReply{pw->id, pw->value});
    } else if (std::holds_alternative<crtp::LogReset>(m)) {
      blocks.clear();
      Push(crtp::LogControlReply{5, 0, 0});
    } else if (const auto* cb = std::get_if<crtp::LogCreateBlock>(&m)) {
      const auto e = create_errno.find(cb->block_id);
      const std::uint8_t err = e == create_errno.end() ? 0 : e->second;
      if (err == 0) {
        FakeBlock b;
        for (const auto& entry : cb->entries) b.entries.push_back(entry);
        blocks[cb->block_id] = b;
      }
      Push(crtp::LogControlReply{6, cb->block_id, err});
    } else if (const auto* sb = std::get_if<crtp::LogStartBlock>(&m)) {
      auto it = blocks.find(sb->block_id);
      if (it == blocks.end()) {
        Push(crtp::LogControlReply{3, sb->block_id, 2});  // ENOENT
        return;
      }
      it->second.started = true;
      it->second.period_ms = sb->period_10ms * 10;
      it->second.next_ms = now_ms + it->second.period_ms;
      Push(crtp::LogControlReply{3, sb->block_id, 0});
    }
  }

  // Emits LogData for every started block that is due at now_ms.
  void Advance(std::int64_t t_ms) {
    now_ms = t_ms;
    if (mute) return;
    for (auto& [id, b] : blocks) {
      if (!b.started) continue;
      while (b.next_ms <= now_ms) {
        crtp::LogData d;
        d.block_id = id;
        d.timestamp_ms = static_cast<std::uint32_t>((b.next_ms + ts_offset_ms) & 0xFFFFFF);
        for (const auto& e : b.entries) AppendValue(e, &d.values);
        Push(d, 0);
        b.next_ms += b.period_ms;
      }
    }
  }

  void AppendValue(const crtp::LogBlockEntry& e, crtp::Bytes<crtp::kMaxLogBlockBytes>* values) {
    const FakeVar& v = log_toc.at(e.var_id);
    const std::uint8_t t = e.type & 0x0F;
    std::uint8_t b[4] = {};
    std::size_t n = crtp::LogTypeSize(t);
    if (t == 7) {
      std::memcpy(b, &v.value, 4);
    } else {
      const auto i = static_cast<std::int32_t>(v.value);
      std::memcpy(b, &i, 4);
    }
    for (std::size_t k = 0; k < n; ++k) values->push_back(b[k]);
  }

  // Uplink packets of one message type, in arrival order.
  template <typename T>
  std::vector<Received> Seen() const {
    std::vector<Received> v;
    for (const auto& r : rx) {
      if (r.decoded && std::holds_alternative<T>(r.message)) v.push_back(r);
    }
    return v;
  }
};

class FakeLink final : public link::CrtpLink {
 public:
  /// `has_acks` false plays a UDP link: nothing is ever acked.
  explicit FakeLink(FakeCrazyflie* cf, bool has_acks = true) : cf_(cf) { c_.has_acks = has_acks; }
  link::LinkOutcome Send(const crtp::Packet& packet) override {
    ++c_.packets_sent;
    ++c_.attempts;
    if (!cf_->mute && c_.has_acks) ++c_.acked;
    cf_->OnUplink(packet);
    return link::LinkOutcome::kOk;
  }
  link::LinkOutcome Receive(crtp::Packet* packet, int /*timeout_ms*/) override {
    if (!cf_->Pop(packet)) return link::LinkOutcome::kTimeout;
    ++c_.packets_received;
    return link::LinkOutcome::kOk;
  }
  bool lost() const override { return lost_; }
  link::LinkCounters counters() const override { return c_; }
  std::string uri() const override { return "fake://0"; }
  bool lost_ = false;

 private:
  FakeCrazyflie* cf_;
  link::LinkCounters c_;
};

}  // namespace sblimp::connection::testing
