// Kind names, directions and wire sizes of the message types.

#include "sblimp/crtp/messages.h"

#include <type_traits>
#include <variant>

#include "sblimp/crtp/codec.h"

namespace sblimp::crtp {

namespace {

template <typename T>
struct KindTraits;

#define SBLIMP_CRTP_KIND(T, name, dir)                      \
  template <>                                               \
  struct KindTraits<T> {                                    \
    static constexpr const char* kName = name;              \
    static constexpr Direction kDirection = Direction::dir; \
  }

SBLIMP_CRTP_KIND(Stop, "stop", kToCrazyflie);
SBLIMP_CRTP_KIND(VelocityWorld, "velocity_world", kToCrazyflie);
SBLIMP_CRTP_KIND(ZDistance, "zdistance", kToCrazyflie);
SBLIMP_CRTP_KIND(Hover, "hover", kToCrazyflie);
SBLIMP_CRTP_KIND(FullState, "full_state", kToCrazyflie);
SBLIMP_CRTP_KIND(Position, "position", kToCrazyflie);
SBLIMP_CRTP_KIND(Manual, "manual", kToCrazyflie);
SBLIMP_CRTP_KIND(NotifySetpointStop, "notify_stop", kToCrazyflie);
SBLIMP_CRTP_KIND(Rpyt, "rpyt", kToCrazyflie);
SBLIMP_CRTP_KIND(ExtPos, "extpos", kToCrazyflie);
SBLIMP_CRTP_KIND(ExtPose, "extpose", kToCrazyflie);
SBLIMP_CRTP_KIND(PackedExtPos, "packed_extpos", kToCrazyflie);
SBLIMP_CRTP_KIND(PackedExtPose, "packed_extpose", kToCrazyflie);
SBLIMP_CRTP_KIND(EmergencyStop, "emergency_stop", kToCrazyflie);
SBLIMP_CRTP_KIND(EmergencyStopWatchdog, "emergency_stop_watchdog", kToCrazyflie);
SBLIMP_CRTP_KIND(ArmingRequest, "arming_request", kToCrazyflie);
SBLIMP_CRTP_KIND(CrashRecoveryRequest, "crash_recovery_request", kToCrazyflie);
SBLIMP_CRTP_KIND(SupervisorStateRequest, "read_bitfield", kToCrazyflie);
SBLIMP_CRTP_KIND(SupervisorState, "supervisor_state", kFromCrazyflie);
SBLIMP_CRTP_KIND(ArmingReply, "arming_reply", kFromCrazyflie);
SBLIMP_CRTP_KIND(CrashRecoveryReply, "crash_recovery_reply", kFromCrazyflie);
SBLIMP_CRTP_KIND(Takeoff, "takeoff", kToCrazyflie);
SBLIMP_CRTP_KIND(Land, "land", kToCrazyflie);
SBLIMP_CRTP_KIND(HlStop, "hl_stop", kToCrazyflie);
SBLIMP_CRTP_KIND(GoTo, "go_to", kToCrazyflie);
SBLIMP_CRTP_KIND(StartTrajectory, "start_trajectory", kToCrazyflie);
SBLIMP_CRTP_KIND(DefineTrajectory, "define_trajectory", kToCrazyflie);
SBLIMP_CRTP_KIND(LogTocInfoRequest, "log_toc_info", kToCrazyflie);
SBLIMP_CRTP_KIND(LogTocItemRequest, "log_toc_item", kToCrazyflie);
SBLIMP_CRTP_KIND(LogReset, "log_reset", kToCrazyflie);
SBLIMP_CRTP_KIND(LogCreateBlock, "log_create_block", kToCrazyflie);
SBLIMP_CRTP_KIND(LogAppendBlock, "log_append_block", kToCrazyflie);
SBLIMP_CRTP_KIND(LogStartBlock, "log_start_block", kToCrazyflie);
SBLIMP_CRTP_KIND(LogStopBlock, "log_stop_block", kToCrazyflie);
SBLIMP_CRTP_KIND(LogDeleteBlock, "log_delete_block", kToCrazyflie);
SBLIMP_CRTP_KIND(LogTocInfo, "log_toc_info_reply", kFromCrazyflie);
SBLIMP_CRTP_KIND(LogTocItem, "log_toc_item_reply", kFromCrazyflie);
SBLIMP_CRTP_KIND(LogControlReply, "log_control_reply", kFromCrazyflie);
SBLIMP_CRTP_KIND(LogData, "log_data", kFromCrazyflie);
SBLIMP_CRTP_KIND(ParamTocInfoRequest, "param_toc_info", kToCrazyflie);
SBLIMP_CRTP_KIND(ParamTocItemRequest, "param_toc_item", kToCrazyflie);
SBLIMP_CRTP_KIND(ParamReadRequest, "param_read", kToCrazyflie);
SBLIMP_CRTP_KIND(ParamWriteRequest, "param_write", kToCrazyflie);
SBLIMP_CRTP_KIND(ParamSetByName, "param_set_by_name", kToCrazyflie);
SBLIMP_CRTP_KIND(ParamTocInfo, "param_toc_info_reply", kFromCrazyflie);
SBLIMP_CRTP_KIND(ParamTocItem, "param_toc_item_reply", kFromCrazyflie);
SBLIMP_CRTP_KIND(ParamReadReply, "param_read_reply", kFromCrazyflie);
SBLIMP_CRTP_KIND(ParamWriteReply, "param_write_reply", kFromCrazyflie);
SBLIMP_CRTP_KIND(ParamSetByNameReply, "param_set_by_name_reply", kFromCrazyflie);
SBLIMP_CRTP_KIND(ProtocolVersionRequest, "protocol_version", kToCrazyflie);
SBLIMP_CRTP_KIND(ProtocolVersionReply, "protocol_version_reply", kFromCrazyflie);
SBLIMP_CRTP_KIND(ConsoleText, "console", kFromCrazyflie);
SBLIMP_CRTP_KIND(NullPacket, "null", kToCrazyflie);
SBLIMP_CRTP_KIND(SafelinkEnable, "safelink", kToCrazyflie);

#undef SBLIMP_CRTP_KIND

}  // namespace

const char* KindName(const Message& message) {
  return std::visit([](const auto& m) { return KindTraits<std::decay_t<decltype(m)>>::kName; },
                    message);
}

Direction DirectionOf(const Message& message) {
  return std::visit([](const auto& m) { return KindTraits<std::decay_t<decltype(m)>>::kDirection; },
                    message);
}

bool IgnoresTrailingBytes(const Message& message) {
  return std::holds_alternative<ProtocolVersionReply>(message) ||
         std::holds_alternative<LogTocInfo>(message) ||
         std::holds_alternative<LogTocItem>(message) ||
         std::holds_alternative<LogControlReply>(message) ||
         std::holds_alternative<ParamTocInfo>(message) ||
         std::holds_alternative<ParamTocItem>(message) ||
         std::holds_alternative<ParamSetByNameReply>(message) ||
         std::holds_alternative<SupervisorState>(message) ||
         std::holds_alternative<ArmingReply>(message) ||
         std::holds_alternative<CrashRecoveryReply>(message);
}

std::size_t LogTypeSize(std::uint8_t type_nibble) {
  switch (type_nibble) {
    case 1:  // uint8
    case 4:  // int8
      return 1;
    case 2:  // uint16
    case 5:  // int16
    case 8:  // fp16
      return 2;
    case 3:  // uint32
    case 6:  // int32
    case 7:  // float
      return 4;
    default:
      return 0;
  }
}

std::size_t ParamTypeSize(std::uint8_t type_nibble) {
  switch (type_nibble) {
    case 0x00:
    case 0x08:
      return 1;
    case 0x01:
    case 0x09:
    case 0x05:  // fp16
      return 2;
    case 0x02:
    case 0x0A:
    case 0x06:  // float
      return 4;
    case 0x03:
    case 0x0B:
    case 0x07:  // double
      return 8;
    default:
      return 0;
  }
}

}  // namespace sblimp::crtp
