#include "sblimp/record/record_db.h"

#include <sqlite3.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "sblimp/record/recorder.h"
#include "sqlite_util.h"

namespace sblimp::record {
namespace {

using detail::Prepare;
using detail::Statement;

std::string Quoted(const std::string& identifier) { return "\"" + identifier + "\""; }

double ColumnDouble(sqlite3_stmt* s, int i) {
  return sqlite3_column_type(s, i) == SQLITE_NULL ? std::numeric_limits<double>::quiet_NaN()
                                                  : sqlite3_column_double(s, i);
}

// Runs `s` and calls fn for each row until it returns false.
template <typename F>
void ForEachStep(sqlite3* db, sqlite3_stmt* s, F&& fn) {
  for (;;) {
    const int rc = sqlite3_step(s);
    if (rc == SQLITE_DONE) return;
    if (rc != SQLITE_ROW) detail::Fail(db, "query");
    if (!fn(s)) return;
  }
}

}  // namespace

RecordDb::RecordDb(const std::string& path) {
  if (sqlite3_open_v2(path.c_str(), &db_, SQLITE_OPEN_READONLY, nullptr) != SQLITE_OK) {
    const std::string message = "sqlite: open " + path + ": " + sqlite3_errmsg(db_);
    sqlite3_close(db_);
    db_ = nullptr;
    throw RecordError(message);
  }
  // The recorder may hold a write lock for a moment (its start, its end).
  sqlite3_busy_timeout(db_, kBusyTimeout_ms);
  // Fails here, not at the first query, when the file is no recording
  // (an SQLite file without our meta table, or no SQLite file at all:
  // then the query itself throws). Either way the handle is closed.
  bool is_recording = false;
  try {
    is_recording = !Table("meta").empty();
  } catch (const RecordError&) {
    is_recording = false;
  }
  if (!is_recording) {
    sqlite3_close(db_);
    db_ = nullptr;
    throw RecordError("sblimp-record: " + path + " is no recording (no meta table)");
  }
}

RecordDb::~RecordDb() { sqlite3_close(db_); }

std::string RecordDb::Table(const std::string& topic) const {
  const std::string name = topic.rfind("sblimp_", 0) == 0 ? topic.substr(7) : topic;
  Statement s = Prepare(db_, "SELECT name FROM sqlite_master WHERE type='table' AND name=?");
  sqlite3_bind_text(s.get(), 1, name.c_str(), -1, SQLITE_TRANSIENT);
  return sqlite3_step(s.get()) == SQLITE_ROW ? name : std::string();
}

std::vector<std::string> RecordDb::Topics() const {
  std::vector<std::string> out;
  Statement s = Prepare(db_,
                        "SELECT name FROM sqlite_master WHERE type='table' AND name NOT IN "
                        "('meta','gaps','outages') ORDER BY name");
  ForEachStep(db_, s.get(), [&](sqlite3_stmt* st) {
    out.emplace_back(reinterpret_cast<const char*>(sqlite3_column_text(st, 0)));
    return true;
  });
  return out;
}

std::int64_t RecordDb::CountRows(const std::string& topic,
                                 std::optional<std::uint16_t> vehicle) const {
  const std::string table = Table(topic);
  if (table.empty()) return 0;
  std::string sql = "SELECT COUNT(*) FROM " + Quoted(table);
  if (vehicle) sql += " WHERE vehicle_id = ?";
  Statement s = Prepare(db_, sql);
  if (vehicle) sqlite3_bind_int(s.get(), 1, *vehicle);
  if (sqlite3_step(s.get()) != SQLITE_ROW) detail::Fail(db_, sql);
  return sqlite3_column_int64(s.get(), 0);
}

std::map<std::string, std::int64_t> RecordDb::CountRowsPerTopic() const {
  std::map<std::string, std::int64_t> out;
  for (const std::string& topic : Topics()) out[topic] = CountRows(topic);
  return out;
}

std::vector<std::uint16_t> RecordDb::Vehicles(const std::string& topic) const {
  std::vector<std::uint16_t> out;
  const std::string table = Table(topic);
  if (table.empty()) return out;
  Statement s = Prepare(db_, "SELECT DISTINCT vehicle_id FROM " + Quoted(table) +
                                 " WHERE vehicle_id IS NOT NULL ORDER BY vehicle_id");
  ForEachStep(db_, s.get(), [&](sqlite3_stmt* st) {
    out.push_back(static_cast<std::uint16_t>(sqlite3_column_int(st, 0)));
    return true;
  });
  return out;
}

std::map<std::string, std::string> RecordDb::Meta() const {
  std::map<std::string, std::string> out;
  Statement s = Prepare(db_, "SELECT key, value FROM meta");
  ForEachStep(db_, s.get(), [&](sqlite3_stmt* st) {
    const auto* value = sqlite3_column_text(st, 1);
    out[reinterpret_cast<const char*>(sqlite3_column_text(st, 0))] =
        value != nullptr ? reinterpret_cast<const char*>(value) : "";
    return true;
  });
  return out;
}

std::vector<GapRow> RecordDb::Gaps() const {
  std::vector<GapRow> out;
  Statement s = Prepare(db_,
                        "SELECT topic, vehicle_id, writer, expected_seq, got_seq FROM gaps "
                        "ORDER BY rowid");
  ForEachStep(db_, s.get(), [&](sqlite3_stmt* st) {
    GapRow g;
    g.topic = reinterpret_cast<const char*>(sqlite3_column_text(st, 0));
    if (sqlite3_column_type(st, 1) != SQLITE_NULL)
      g.vehicle = static_cast<std::uint16_t>(sqlite3_column_int(st, 1));
    g.writer = reinterpret_cast<const char*>(sqlite3_column_text(st, 2));
    g.expected_seq = static_cast<std::uint64_t>(sqlite3_column_int64(st, 3));
    g.got_seq = static_cast<std::uint64_t>(sqlite3_column_int64(st, 4));
    out.push_back(std::move(g));
    return true;
  });
  return out;
}

std::vector<std::string> RecordDb::Columns(const std::string& topic) const {
  std::vector<std::string> out;
  const std::string table = Table(topic);
  if (table.empty()) return out;
  Statement s = Prepare(db_, "PRAGMA table_info(" + Quoted(table) + ")");
  ForEachStep(db_, s.get(), [&](sqlite3_stmt* st) {
    out.emplace_back(reinterpret_cast<const char*>(sqlite3_column_text(st, 1)));
    return true;
  });
  return out;
}

void RecordDb::ForEachGroundTruth(std::uint16_t vehicle,
                                  const std::function<bool(const GroundTruthRow&)>& fn) const {
  if (Table("GroundTruth").empty()) return;
  Statement s = Prepare(db_,
                        "SELECT recv_ns, stamp_ns, seq, vehicle_id, "
                        "p_WB_x, p_WB_y, p_WB_z, q_WB_w, q_WB_x, q_WB_y, q_WB_z, "
                        "v_WB_W_x, v_WB_W_y, v_WB_W_z, w_WB_B_x, w_WB_B_y, w_WB_B_z, "
                        "a_WB_W_x, a_WB_W_y, a_WB_W_z, thrust_N_0, thrust_N_1, thrust_N_2, "
                        "thrust_N_3, buoyancy_N, wind_W_x, wind_W_y, wind_W_z "
                        "FROM GroundTruth WHERE vehicle_id = ? ORDER BY stamp_ns, seq");
  sqlite3_bind_int(s.get(), 1, vehicle);
  ForEachStep(db_, s.get(), [&](sqlite3_stmt* st) {
    GroundTruthRow r;
    r.recv_ns = sqlite3_column_int64(st, 0);
    r.stamp_ns = sqlite3_column_int64(st, 1);
    r.seq = static_cast<std::uint64_t>(sqlite3_column_int64(st, 2));
    r.vehicle_id = static_cast<std::uint16_t>(sqlite3_column_int(st, 3));
    int c = 4;
    for (double& x : r.p_WB) x = ColumnDouble(st, c++);
    for (double& x : r.q_WB) x = ColumnDouble(st, c++);
    for (double& x : r.v_WB_W) x = ColumnDouble(st, c++);
    for (double& x : r.w_WB_B) x = ColumnDouble(st, c++);
    for (double& x : r.a_WB_W) x = ColumnDouble(st, c++);
    for (double& x : r.thrust_N) x = ColumnDouble(st, c++);
    r.buoyancy_N = ColumnDouble(st, c++);
    for (double& x : r.wind_W) x = ColumnDouble(st, c++);
    return fn(r);
  });
}

void RecordDb::ForEachRow(const std::string& topic, std::optional<std::uint16_t> vehicle,
                          const std::vector<std::string>& columns,
                          const std::function<bool(const std::vector<double>&)>& fn) const {
  const std::string table = Table(topic);
  if (table.empty()) return;
  const std::vector<std::string> known = Columns(table);
  std::string sql = "SELECT ";
  for (std::size_t i = 0; i < columns.size(); ++i) {
    if (std::find(known.begin(), known.end(), columns[i]) == known.end())
      throw RecordError("sblimp-record: " + table + " has no column " + columns[i]);
    sql += (i ? ", " : "") + Quoted(columns[i]);
  }
  if (columns.empty()) sql += "1";
  sql += " FROM " + Quoted(table);
  if (vehicle) sql += " WHERE vehicle_id = ?";
  sql += " ORDER BY stamp_ns, seq";
  Statement s = Prepare(db_, sql);
  if (vehicle) sqlite3_bind_int(s.get(), 1, *vehicle);
  std::vector<double> row(columns.size());
  ForEachStep(db_, s.get(), [&](sqlite3_stmt* st) {
    for (std::size_t i = 0; i < row.size(); ++i) row[i] = ColumnDouble(st, static_cast<int>(i));
    return fn(row);
  });
}

}  // namespace sblimp::record
