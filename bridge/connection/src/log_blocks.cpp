#include "log_blocks.h"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace sblimp::connection::detail {

namespace {

// The log blocks, by variable name; ids come from the TOC.
enum BlockIndex : std::size_t { kImu = 0, kPosition, kQuaternion, kBattery, kBlockCount };
struct BlockSpec {
  const char* name;
  std::uint8_t block_id;  // 1-based like cflib's LogConfig ids
  std::vector<const char*> vars;
};
const std::array<BlockSpec, kBlockCount>& BlockSpecs() {
  static const std::array<BlockSpec, kBlockCount> specs{{
      {"imu", 1, {"acc.x", "acc.y", "acc.z", "gyro.x", "gyro.y", "gyro.z"}},
      {"position",
       2,
       {"stateEstimate.x", "stateEstimate.y", "stateEstimate.z", "stateEstimate.vx",
        "stateEstimate.vy", "stateEstimate.vz"}},
      {"quaternion",
       3,
       {"stateEstimate.qx", "stateEstimate.qy", "stateEstimate.qz", "stateEstimate.qw"}},
      {"battery", 4, {"pm.vbat"}},
  }};
  return specs;
}

float HalfToFloat(std::uint16_t h) {
  const int sign = (h >> 15) & 1;
  const int exp = (h >> 10) & 0x1F;
  const int mant = h & 0x3FF;
  float v;
  if (exp == 0) {
    v = std::ldexp(static_cast<float>(mant), -24);
  } else if (exp == 31) {
    v = mant == 0 ? INFINITY : NAN;
  } else {
    v = std::ldexp(static_cast<float>(mant | 0x400), exp - 25);
  }
  return sign != 0 ? -v : v;
}

// Reads one little-endian log value of type nibble t at bytes[0..].
float ReadLogValue(std::uint8_t t, const std::uint8_t* b) {
  auto u16 = [b] { return static_cast<std::uint16_t>(b[0] | (b[1] << 8)); };
  auto u32 = [b] {
    return static_cast<std::uint32_t>(b[0]) | (static_cast<std::uint32_t>(b[1]) << 8) |
           (static_cast<std::uint32_t>(b[2]) << 16) | (static_cast<std::uint32_t>(b[3]) << 24);
  };
  switch (static_cast<crtp::LogType>(t)) {
    case crtp::LogType::kUint8: return static_cast<float>(b[0]);
    case crtp::LogType::kUint16: return static_cast<float>(u16());
    case crtp::LogType::kUint32: return static_cast<float>(u32());
    case crtp::LogType::kInt8: return static_cast<float>(static_cast<std::int8_t>(b[0]));
    case crtp::LogType::kInt16: return static_cast<float>(static_cast<std::int16_t>(u16()));
    case crtp::LogType::kInt32: return static_cast<float>(static_cast<std::int32_t>(u32()));
    case crtp::LogType::kFloat: {
      const std::uint32_t bits = u32();
      float f;
      std::memcpy(&f, &bits, sizeof f);
      return f;
    }
    case crtp::LogType::kFp16: return HalfToFloat(u16());
  }
  return 0;
}

const char* InitialReason(bool wanted) { return wanted ? "not created yet" : "disabled by options"; }

}  // namespace

LogBlocks::LogBlocks(const ConnectionOptions& opt) {
  const int periods[kBlockCount] = {opt.imu_period_ms, opt.estimate_period_ms,
                                    opt.estimate_period_ms, opt.battery_period_ms};
  const bool wanted[kBlockCount] = {opt.log_imu, opt.log_estimate, opt.log_estimate,
                                    opt.log_battery};
  for (std::size_t i = 0; i < kBlockCount; ++i) {
    BlockStatus b;
    b.name = BlockSpecs()[i].name;
    b.block_id = BlockSpecs()[i].block_id;
    b.period_ms = periods[i] / 10 * 10;
    b.reason = InitialReason(wanted[i]);
    blocks_[i].wanted = wanted[i];
    status_.push_back(b);
  }
}

void LogBlocks::Reset() {
  active_count_ = 0;
  cursor_ = 0;
  for (std::size_t i = 0; i < kBlockCount; ++i) {
    blocks_[i].active = false;
    blocks_[i].entries.clear();
    blocks_[i].types.clear();
    blocks_[i].bytes = 0;
    status_[i].active = false;
    status_[i].reason = InitialReason(blocks_[i].wanted);
  }
  ts_have_ = false;
  latest_ = EstimateSample{};
}

void LogBlocks::OnLinkLost() {
  for (std::size_t i = 0; i < kBlockCount; ++i) {
    if (blocks_[i].active) status_[i].reason = "link lost";
    blocks_[i].active = false;
    status_[i].active = false;
  }
  active_count_ = 0;
}

// Looks the block's variables up by name and builds its entries.
bool LogBlocks::Plan(std::size_t i, const Toc& log_toc, std::vector<std::string>* warnings) {
  Block& b = blocks_[i];
  BlockStatus& bs = status_[i];
  std::string missing;
  for (const char* var : BlockSpecs()[i].vars) {
    const TocItem* item = log_toc.Find(var);
    if (item == nullptr) {
      missing += missing.empty() ? var : std::string(", ") + var;
      continue;
    }
    const std::uint8_t t = item->type & 0x0F;
    const std::size_t size = crtp::LogTypeSize(t);
    if (size == 0) {
      missing += std::string(missing.empty() ? "" : ", ") + var + " (unknown type)";
      continue;
    }
    b.entries.push_back(crtp::LogBlockEntry{static_cast<std::uint8_t>(t | (t << 4)), item->id});
    b.types.push_back(t);
    b.bytes += size;
  }
  if (!missing.empty()) {
    bs.reason = "not in the log TOC: " + missing;
  } else if (b.bytes > crtp::kMaxLogBlockBytes) {
    bs.reason = "more than 26 data bytes";
  } else {
    return true;
  }
  warnings->push_back(bs.name + " block skipped: " + bs.reason);
  b.entries.clear();
  b.types.clear();
  b.bytes = 0;
  return false;
}

std::optional<crtp::LogCreateBlock> LogBlocks::NextCreate(const Toc& log_toc,
                                                          std::vector<std::string>* warnings) {
  for (; cursor_ < kBlockCount; ++cursor_) {
    if (!blocks_[cursor_].wanted || !Plan(cursor_, log_toc, warnings)) continue;
    crtp::LogCreateBlock m;
    m.block_id = status_[cursor_].block_id;
    for (const auto& e : blocks_[cursor_].entries) m.entries.push_back(e);
    return m;
  }
  return std::nullopt;
}

bool LogBlocks::IsCurrent(std::uint8_t block_id) const {
  return cursor_ < kBlockCount && block_id == status_[cursor_].block_id;
}

crtp::LogStartBlock LogBlocks::StartRequest() const {
  const int period_10ms = std::clamp(status_[cursor_].period_ms / 10, 1, 255);
  return crtp::LogStartBlock{status_[cursor_].block_id, static_cast<std::uint8_t>(period_10ms)};
}

void LogBlocks::CurrentFailed(const std::string& why, std::vector<std::string>* warnings) {
  status_[cursor_].reason = why;
  warnings->push_back(status_[cursor_].name + " block skipped: " + why);
  ++cursor_;
}

void LogBlocks::CurrentStarted() {
  blocks_[cursor_].active = true;
  status_[cursor_].active = true;
  status_[cursor_].reason.clear();
  ++active_count_;
  ++cursor_;
}

std::int64_t LogBlocks::Unwrap(std::uint32_t raw) {
  raw &= 0xFFFFFFu;
  if (!ts_have_) {
    ts_have_ = true;
    ts_last_raw_ = raw;
    ts_last_ = raw;
    return ts_last_;
  }
  // Signed 24-bit difference: tolerates small reordering across blocks.
  std::int32_t d = static_cast<std::int32_t>((raw - ts_last_raw_) & 0xFFFFFFu);
  if (d >= (1 << 23)) d -= (1 << 24);
  ts_last_ += d;
  ts_last_raw_ = raw;
  return ts_last_;
}

LogBlocks::RecordOutcome LogBlocks::OnLogData(const crtp::LogData& d, std::int64_t now_ns) {
  std::size_t i = 0;
  while (i < kBlockCount && status_[i].block_id != d.block_id) ++i;
  if (i == kBlockCount || !blocks_[i].active) return RecordOutcome::kNotOurs;
  const Block& b = blocks_[i];
  if (d.values.size() != b.bytes) return RecordOutcome::kBadLength;
  float v[6] = {};
  std::size_t off = 0;
  for (std::size_t k = 0; k < b.types.size() && k < 6; ++k) {
    v[k] = ReadLogValue(b.types[k], d.values.data() + off);
    off += crtp::LogTypeSize(b.types[k]);
  }
  const std::int64_t fw_ms = Unwrap(d.timestamp_ms);
  last_record_ns_ = now_ns;
  ++records_decoded_;
  ++status_[i].packets;
  Deliver(i, v, fw_ms, now_ns);
  return RecordOutcome::kDecoded;
}

void LogBlocks::Deliver(std::size_t i, const float* v, std::int64_t fw_ms, std::int64_t now_ns) {
  switch (i) {
    case kImu: {
      ImuSample s{fw_ms, {v[0], v[1], v[2]}, {v[3], v[4], v[5]}, now_ns};
      if (on_imu_) on_imu_(s);
      break;
    }
    case kPosition: {
      latest_.p_m = {v[0], v[1], v[2]};
      latest_.v_mps = {v[3], v[4], v[5]};
      latest_.position_firmware_ms = fw_ms;
      latest_.has_position = true;
      if (!blocks_[kQuaternion].active) {
        EstimateSample s = latest_;
        s.firmware_ms = fw_ms;
        s.has_quaternion = false;
        s.q_xyzw = {0, 0, 0, 1};
        s.host_ns = now_ns;
        if (on_estimate_) on_estimate_(s);
      }
      break;
    }
    case kQuaternion: {
      EstimateSample s = latest_;
      s.q_xyzw = {v[0], v[1], v[2], v[3]};
      s.has_quaternion = true;
      s.firmware_ms = fw_ms;
      s.host_ns = now_ns;
      if (on_estimate_) on_estimate_(s);
      break;
    }
    case kBattery: {
      BatterySample s{fw_ms, v[0], now_ns};
      if (on_battery_) on_battery_(s);
      break;
    }
    default: break;
  }
}

}  // namespace sblimp::connection::detail
