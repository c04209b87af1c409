#pragma once
/// @file
/// The virtual Crazyflie's log and param tables of contents.
///
/// Contract
/// - Both tables are fixed for a build, in the order the firmware's linker
///   sections would list them (group by group). A variable's TOC id is its
///   index among the variables (groups do not count), as log.c and
///   param_logic.c number them. Look ids up by name (FindLogVar,
///   FindParam), never hard-code them.
/// - The CRC chains CRC-32 (IEEE, as the firmware's crc32CalculateBuffer)
///   over every entry, group markers included: crc = crc32(prev_crc:u32le,
///   type, name bytes), as logInit()/paramLogicInit() do. So it is stable for
///   one build and changes when a name or type changes.
///
/// Log variables (storage type, unit):
///   sys.canfly u8, sys.isFlying u8, sys.isTumbled u8,
///   acc.x/y/z float [g] (specific force, body), gyro.x/y/z float [deg/s],
///   pm.vbat float [V], pm.state i8 (0 battery, 3 low power),
///   stabilizer.roll/pitch/yaw float [deg] (pitch with the firmware's
///     legacy sign: stabilizer.pitch = -pitch), stabilizer.thrust float
///     [0..65535: the mean rotor command / u_max * 65535, the firmware's scale],
///   stateEstimate.x/y/z float [m], vx/vy/vz float [m/s], qx/qy/qz/qw float,
///   motor.m1..m4 u16 [command / u_max * 65535],
///   supervisor.info u16 (SupervisorState bits),
///   sblimp.buoyancy float [N] (the lift observer's estimate),
///   sblimp.stage u8 (Stage as a number).
/// Params (type, unit, default):
///   firmware.revision0 u32 read-only, firmware.modified u8 read-only,
///   stabilizer.estimator u8 (2 = kalman), stabilizer.controller u8
///     (0 auto .. 5 Lee; stored, the SBlimp controller flies whatever it is),
///   stabilizer.stop u8 (nonzero: motors off, as the firmware's),
///   commander.enHighLevel u8 (stored; no high-level commander here),
///   locSrv.extPosStdDev float [m] (stored),
///   sblimp.kv float [N s/m] (the on-board horizontal velocity gain,
///     VehicleGains::k_vxy_Nspm), sblimp.kvz float [N s/m] (k_vz_Nspm),
///   sblimp.kp float [1/s] (the full_state position gain, k_p_per_s).

#include <cstddef>
#include <cstdint>
#include <string_view>

namespace sblimp::virtual_cf {

/// What a log variable reads (the implementation switches on it).
enum class LogVar : std::uint8_t {
  kCanFly, kIsFlying, kIsTumbled,
  kAccX, kAccY, kAccZ, kGyroX, kGyroY, kGyroZ,
  kVbat, kPmState,
  kRoll, kPitch, kYaw, kThrust,
  kX, kY, kZ, kVx, kVy, kVz, kQx, kQy, kQz, kQw,
  kM1, kM2, kM3, kM4,
  kSupervisorInfo,
  kBuoyancy, kStage,
};

struct LogTocEntry {
  const char* group;
  const char* name;
  std::uint8_t type;  ///< crtp::LogType value
  LogVar var;
};

/// Param identities.
enum class ParamVar : std::uint8_t {
  kRevision0, kModified,
  kEstimator, kController, kStop,
  kEnHighLevel,
  kExtPosStdDev,
  kKv, kKvz, kKp,
};

struct ParamTocEntry {
  const char* group;
  const char* name;
  std::uint8_t metadata;  ///< crtp::ParamType value | crtp::kParamReadOnly when read-only
  ParamVar var;
};

/// The tables, in TOC id order.
const LogTocEntry* LogToc(std::size_t* count);
const ParamTocEntry* ParamToc(std::size_t* count);
/// The TOC CRCs (see the file contract).
std::uint32_t LogTocCrc();
std::uint32_t ParamTocCrc();

/// TOC id of group.name; -1 when unknown.
int FindLogVar(std::string_view group, std::string_view name);
int FindParam(std::string_view group, std::string_view name);

/// CRC-32 (IEEE 802.3, reflected, init and final xor 0xFFFFFFFF).
std::uint32_t Crc32(const std::uint8_t* data, std::size_t n);

}  // namespace sblimp::virtual_cf
