#pragma once
/// @file
/// Reading a recording made by Recorder (schema in recorder.h), for tests
/// and sblimp-report. Opens the file read-only; throws RecordError.

#include <array>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

struct sqlite3;

namespace sblimp::record {

/// [ms] How long a connection to a recording waits for another's lock (the
/// recorder's start and end, a reader opening the file) before it fails.
inline constexpr int kBusyTimeout_ms = 5000;

struct GapRow {
  std::string topic;                     ///< table name, e.g. "MocapPose"
  std::optional<std::uint16_t> vehicle;  ///< none for unkeyed topics
  std::string writer;
  std::uint64_t expected_seq = 0;
  std::uint64_t got_seq = 0;
};

/// One GroundTruth sample as recorded.
struct GroundTruthRow {
  std::int64_t recv_ns = 0;
  std::int64_t stamp_ns = 0;
  std::uint64_t seq = 0;
  std::uint16_t vehicle_id = 0;
  std::array<double, 3> p_WB{};
  std::array<double, 4> q_WB{};  ///< w, x, y, z
  std::array<double, 3> v_WB_W{};
  std::array<double, 3> w_WB_B{};
  std::array<double, 3> a_WB_W{};
  std::array<double, 4> thrust_N{};
  double buoyancy_N = 0.0;
  std::array<double, 3> wind_W{};
};

class RecordDb {
 public:
  explicit RecordDb(const std::string& path);
  ~RecordDb();
  RecordDb(const RecordDb&) = delete;
  RecordDb& operator=(const RecordDb&) = delete;

  /// The topic tables present ("GroundTruth", ...), sorted.
  std::vector<std::string> Topics() const;
  /// Rows of `topic` (table name, or the topic name "sblimp_GroundTruth"),
  /// optionally of one vehicle; 0 for a topic not in the file.
  std::int64_t CountRows(const std::string& topic,
                         std::optional<std::uint16_t> vehicle = std::nullopt) const;
  /// CountRows of every topic table.
  std::map<std::string, std::int64_t> CountRowsPerTopic() const;
  /// Distinct vehicle ids of `topic`, ascending.
  std::vector<std::uint16_t> Vehicles(const std::string& topic) const;
  std::map<std::string, std::string> Meta() const;
  std::vector<GapRow> Gaps() const;
  /// The columns of `topic`'s table, in order.
  std::vector<std::string> Columns(const std::string& topic) const;

  /// GroundTruth rows of `vehicle` in (stamp_ns, seq) order; `fn` returns
  /// false to stop early.
  void ForEachGroundTruth(std::uint16_t vehicle,
                          const std::function<bool(const GroundTruthRow&)>& fn) const;
  /// Any topic: the named numeric columns (NULL reads as NaN) of each row,
  /// optionally of one vehicle, in (stamp_ns, seq) order. Throws RecordError
  /// for a column the table lacks.
  void ForEachRow(const std::string& topic, std::optional<std::uint16_t> vehicle,
                  const std::vector<std::string>& columns,
                  const std::function<bool(const std::vector<double>&)>& fn) const;

  /// For queries of your own (sqlite3 C API).
  sqlite3* handle() const noexcept { return db_; }

 private:
  std::string Table(const std::string& topic) const;  // "" when absent
  sqlite3* db_ = nullptr;
};

}  // namespace sblimp::record
