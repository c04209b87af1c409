#pragma once
/// @file
/// LogBlocks: the four telemetry log blocks (imu, position, quaternion,
/// battery), as cflib's log.py LogConfig does it: each block is built from
/// variable NAMES looked up in the log TOC, created, started, and its
/// LogData records decoded into ImuSample / EstimateSample / BatterySample
/// callbacks.
///
/// Input: the log TOC, the firmware's create/start replies (through the
/// Connection, which times the requests), LogData records with now_ns.
/// Output: the callbacks, BlockStatus per block, and the stall-detection
/// inputs (blocks active, the time of the last record). State: per block
/// its entries and layout; the block being created or started (the
/// cursor); the firmware tick unwrapping; the latest position record.

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "sblimp/connection/connection.h"
#include "sblimp/connection/toc.h"
#include "sblimp/crtp/messages.h"

namespace sblimp::connection::detail {

class LogBlocks {
 public:
  explicit LogBlocks(const ConnectionOptions& options);

  void set_imu_callback(Connection::ImuCallback cb) { on_imu_ = std::move(cb); }
  void set_estimate_callback(Connection::EstimateCallback cb) { on_estimate_ = std::move(cb); }
  void set_battery_callback(Connection::BatteryCallback cb) { on_battery_ = std::move(cb); }

  /// A new connection: no block exists on the firmware side yet.
  void Reset();
  /// The link went: active blocks say "link lost".
  void OnLinkLost();

  // --- the create/start sequence, one block at a time -----------------------

  /// Back to the first block (after the log reset is answered).
  void Rewind() { cursor_ = 0; }
  /// The create request for the next wanted block whose variables are all
  /// in the TOC (a block that is not is skipped with a warning); nullopt
  /// when no block is left.
  std::optional<crtp::LogCreateBlock> NextCreate(const Toc& log_toc,
                                                 std::vector<std::string>* warnings);
  /// block_id is that of the block being created or started.
  bool IsCurrent(std::uint8_t block_id) const;
  /// The start request for the current block (its period, in 10 ms).
  crtp::LogStartBlock StartRequest() const;
  /// The firmware refused the current block: skipped, with why.
  void CurrentFailed(const std::string& why, std::vector<std::string>* warnings);
  /// The firmware started the current block.
  void CurrentStarted();

  // --- telemetry --------------------------------------------------------------

  enum class RecordOutcome : std::uint8_t {
    kDecoded,    ///< a sample went to its callback
    kNotOurs,    ///< no active block has that id (an earlier session's, or not ours)
    kBadLength,  ///< the record does not fit the block's layout
  };
  RecordOutcome OnLogData(const crtp::LogData& record, std::int64_t now_ns);

  /// Starts the stall window (on reaching kConnected): no record yet, but
  /// the clock for "no log record for log_stall_ms" runs from here.
  void StartStallWindow(std::int64_t now_ns) { last_record_ns_ = now_ns; }
  std::int64_t last_record_ns() const { return last_record_ns_; }

  int active_count() const { return active_count_; }
  const std::vector<BlockStatus>& status() const { return status_; }
  std::uint64_t records_decoded() const { return records_decoded_; }  ///< all connections

 private:
  struct Block {
    bool wanted = false;
    bool active = false;
    std::vector<crtp::LogBlockEntry> entries;
    std::vector<std::uint8_t> types;  // low nibbles, for decoding
    std::size_t bytes = 0;
  };
  static constexpr std::size_t kCount = 4;  // imu, position, quaternion, battery

  bool Plan(std::size_t i, const Toc& log_toc, std::vector<std::string>* warnings);
  std::int64_t Unwrap(std::uint32_t raw);
  void Deliver(std::size_t i, const float* v, std::int64_t fw_ms, std::int64_t now_ns);

  std::array<Block, kCount> blocks_;
  std::vector<BlockStatus> status_;
  int active_count_ = 0;
  std::size_t cursor_ = 0;  // block being created/started
  std::uint64_t records_decoded_ = 0;
  std::int64_t last_record_ns_ = 0;

  bool ts_have_ = false;
  std::uint32_t ts_last_raw_ = 0;
  std::int64_t ts_last_ = 0;
  EstimateSample latest_;

  Connection::ImuCallback on_imu_;
  Connection::EstimateCallback on_estimate_;
  Connection::BatteryCallback on_battery_;
};

}  // namespace sblimp::connection::detail
