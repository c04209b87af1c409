#pragma once
// Private to sblimp_report: queries of its own on a RecordDb's handle (exact
// int64 stamps), and the pieces ScoreRecording and WritePlots share.

#include <sqlite3.h>

#include <array>
#include <cstdint>
#include <limits>
#include <string>
#include <unordered_map>

#include "sblimp/record/record_db.h"
#include "sblimp/record/recorder.h"

namespace sblimp::report::detail {

class Query {
 public:
  Query(const record::RecordDb& db, const std::string& sql) : db_(db.handle()) {
    if (sqlite3_prepare_v2(db_, sql.c_str(), -1, &stmt_, nullptr) != SQLITE_OK) Fail("prepare " + sql);
  }
  ~Query() { sqlite3_finalize(stmt_); }
  Query(const Query&) = delete;
  Query& operator=(const Query&) = delete;

  void Bind(int i, std::int64_t value) {
    if (sqlite3_bind_int64(stmt_, i, value) != SQLITE_OK) Fail("bind");
  }
  void Bind(int i, const std::string& value) {
    if (sqlite3_bind_text(stmt_, i, value.c_str(), -1, SQLITE_TRANSIENT) != SQLITE_OK) Fail("bind");
  }
  /// True while there is a row.
  bool Step() {
    const int rc = sqlite3_step(stmt_);
    if (rc == SQLITE_ROW) return true;
    if (rc == SQLITE_DONE) return false;
    Fail("step");
  }
  sqlite3_stmt* stmt() const noexcept { return stmt_; }
  bool IsNull(int i) const { return sqlite3_column_type(stmt_, i) == SQLITE_NULL; }
  std::int64_t Int64(int i) const { return sqlite3_column_int64(stmt_, i); }
  double Double(int i) const {
    return IsNull(i) ? std::numeric_limits<double>::quiet_NaN() : sqlite3_column_double(stmt_, i);
  }

 private:
  [[noreturn]] void Fail(const std::string& what) const {
    throw record::RecordError("sblimp-report: sqlite " + what + ": " + sqlite3_errmsg(db_));
  }
  sqlite3* db_;
  sqlite3_stmt* stmt_ = nullptr;
};

inline bool HasTable(const record::RecordDb& db, const std::string& table) {
  Query q(db, "SELECT 1 FROM sqlite_master WHERE type = 'table' AND name = ?");
  q.Bind(1, table);
  return q.Step();
}

inline bool HasColumn(const record::RecordDb& db, const std::string& table,
                      const std::string& column) {
  Query q(db, "SELECT 1 FROM pragma_table_info(?) WHERE name = ?");
  q.Bind(1, table);
  q.Bind(2, column);
  return q.Step();
}

struct Reference {
  std::array<double, 3> p_WB{};
  std::array<double, 3> v_WB_W{};
};

/// The earliest GroundTruth stamp, 0 without any.
std::int64_t TimeOrigin(const record::RecordDb& db);
/// The vehicle's FullStateSetpoints by stamp (the last row of a stamp wins).
std::unordered_map<std::int64_t, Reference> LoadReferences(const record::RecordDb& db,
                                                           std::uint16_t vehicle);

}  // namespace sblimp::report::detail
