#include "sblimp/virtual_cf/tocs.h"

#include <array>
#include <cstdio>
#include <cstring>

#include "sblimp/crtp/messages.h"

namespace sblimp::virtual_cf {
namespace {

constexpr std::uint8_t kF = static_cast<std::uint8_t>(crtp::LogType::kFloat);
constexpr std::uint8_t kU8 = static_cast<std::uint8_t>(crtp::LogType::kUint8);
constexpr std::uint8_t kI8 = static_cast<std::uint8_t>(crtp::LogType::kInt8);
constexpr std::uint8_t kU16 = static_cast<std::uint8_t>(crtp::LogType::kUint16);

constexpr LogTocEntry kLog[] = {
    {"sys", "canfly", kU8, LogVar::kCanFly},
    {"sys", "isFlying", kU8, LogVar::kIsFlying},
    {"sys", "isTumbled", kU8, LogVar::kIsTumbled},
    {"acc", "x", kF, LogVar::kAccX},
    {"acc", "y", kF, LogVar::kAccY},
    {"acc", "z", kF, LogVar::kAccZ},
    {"gyro", "x", kF, LogVar::kGyroX},
    {"gyro", "y", kF, LogVar::kGyroY},
    {"gyro", "z", kF, LogVar::kGyroZ},
    {"pm", "vbat", kF, LogVar::kVbat},
    {"pm", "state", kI8, LogVar::kPmState},
    {"stabilizer", "roll", kF, LogVar::kRoll},
    {"stabilizer", "pitch", kF, LogVar::kPitch},
    {"stabilizer", "yaw", kF, LogVar::kYaw},
    {"stabilizer", "thrust", kF, LogVar::kThrust},
    {"stateEstimate", "x", kF, LogVar::kX},
    {"stateEstimate", "y", kF, LogVar::kY},
    {"stateEstimate", "z", kF, LogVar::kZ},
    {"stateEstimate", "vx", kF, LogVar::kVx},
    {"stateEstimate", "vy", kF, LogVar::kVy},
    {"stateEstimate", "vz", kF, LogVar::kVz},
    {"stateEstimate", "qx", kF, LogVar::kQx},
    {"stateEstimate", "qy", kF, LogVar::kQy},
    {"stateEstimate", "qz", kF, LogVar::kQz},
    {"stateEstimate", "qw", kF, LogVar::kQw},
    {"motor", "m1", kU16, LogVar::kM1},
    {"motor", "m2", kU16, LogVar::kM2},
    {"motor", "m3", kU16, LogVar::kM3},
    {"motor", "m4", kU16, LogVar::kM4},
    {"supervisor", "info", kU16, LogVar::kSupervisorInfo},
    {"sblimp", "buoyancy", kF, LogVar::kBuoyancy},
    {"sblimp", "stage", kU8, LogVar::kStage},
};

constexpr std::uint8_t kPU8 = static_cast<std::uint8_t>(crtp::ParamType::kUint8);
constexpr std::uint8_t kPU32 = static_cast<std::uint8_t>(crtp::ParamType::kUint32);
constexpr std::uint8_t kPF = static_cast<std::uint8_t>(crtp::ParamType::kFloat);
constexpr std::uint8_t kRo = crtp::kParamReadOnly;

constexpr ParamTocEntry kParam[] = {
    {"firmware", "revision0", kPU32 | kRo, ParamVar::kRevision0},
    {"firmware", "modified", kPU8 | kRo, ParamVar::kModified},
    {"stabilizer", "estimator", kPU8, ParamVar::kEstimator},
    {"stabilizer", "controller", kPU8, ParamVar::kController},
    {"stabilizer", "stop", kPU8, ParamVar::kStop},
    {"commander", "enHighLevel", kPU8, ParamVar::kEnHighLevel},
    {"locSrv", "extPosStdDev", kPF, ParamVar::kExtPosStdDev},
    {"sblimp", "kv", kPF, ParamVar::kKv},
    {"sblimp", "kvz", kPF, ParamVar::kKvz},
    {"sblimp", "kp", kPF, ParamVar::kKp},
};

// Group markers as the firmware's LOG_GROUP_START/STOP macros emit them.
constexpr std::uint8_t kGroupBit = 0x80;
constexpr std::uint8_t kGroupStart = 0x01;

// One chained step of logInit()'s hash: crc32(prev:u32le, type, name).
std::uint32_t ChainStep(std::uint32_t prev, std::uint8_t type, const char* name) {
  std::array<std::uint8_t, 64> buf{};
  std::size_t len = 5;
  for (int i = 0; i < 4; ++i) buf[static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(prev >> (8 * i));
  buf[4] = type;
  const std::size_t n = std::strlen(name);
  std::memcpy(buf.data() + 5, name, n);
  len += n;
  return Crc32(buf.data(), len);
}

// Builds the CRC over a table with group start/stop markers between groups.
template <typename Entry, std::size_t N>
std::uint32_t TocCrc(const Entry (&table)[N], std::uint8_t (*type_of)(const Entry&)) {
  std::uint32_t crc = 0;
  const char* group = nullptr;
  char stop_name[40];
  for (std::size_t i = 0; i < N; ++i) {
    if (group == nullptr || std::strcmp(group, table[i].group) != 0) {
      if (group != nullptr) {
        std::snprintf(stop_name, sizeof stop_name, "stop_%s", group);
        crc = ChainStep(crc, kGroupBit, stop_name);
      }
      group = table[i].group;
      crc = ChainStep(crc, kGroupBit | kGroupStart, group);
    }
    crc = ChainStep(crc, type_of(table[i]), table[i].name);
  }
  if (group != nullptr) {
    std::snprintf(stop_name, sizeof stop_name, "stop_%s", group);
    crc = ChainStep(crc, kGroupBit, stop_name);
  }
  return crc;
}

}  // namespace

std::uint32_t Crc32(const std::uint8_t* data, std::size_t n) {
  std::uint32_t crc = 0xFFFFFFFFu;
  for (std::size_t i = 0; i < n; ++i) {
    crc ^= data[i];
    for (int b = 0; b < 8; ++b) crc = (crc >> 1) ^ (0xEDB88320u & (0u - (crc & 1u)));
  }
  return ~crc;
}

const LogTocEntry* LogToc(std::size_t* count) {
  *count = sizeof kLog / sizeof kLog[0];
  return kLog;
}

const ParamTocEntry* ParamToc(std::size_t* count) {
  *count = sizeof kParam / sizeof kParam[0];
  return kParam;
}

std::uint32_t LogTocCrc() {
  static const std::uint32_t crc =
      TocCrc(kLog, +[](const LogTocEntry& e) -> std::uint8_t { return e.type; });
  return crc;
}

std::uint32_t ParamTocCrc() {
  static const std::uint32_t crc =
      TocCrc(kParam, +[](const ParamTocEntry& e) -> std::uint8_t { return e.metadata; });
  return crc;
}

int FindLogVar(std::string_view group, std::string_view name) {
  for (std::size_t i = 0; i < sizeof kLog / sizeof kLog[0]; ++i)
    if (group == kLog[i].group && name == kLog[i].name) return static_cast<int>(i);
  return -1;
}

int FindParam(std::string_view group, std::string_view name) {
  for (std::size_t i = 0; i < sizeof kParam / sizeof kParam[0]; ++i)
    if (group == kParam[i].group && name == kParam[i].name) return static_cast<int>(i);
  return -1;
}

}  // namespace sblimp::virtual_cf
