#pragma once
// Small RAII over the sqlite3 C API, private to sblimp_record.

#include <sqlite3.h>

#include <cstdint>
#include <cstdlib>
#include <string>
#include <utility>

#include "sblimp/record/recorder.h"

namespace sblimp::record::detail {

[[noreturn]] inline void Fail(sqlite3* db, const std::string& what) {
  throw RecordError("sqlite: " + what + ": " + (db != nullptr ? sqlite3_errmsg(db) : "no database"));
}

class Database {
 public:
  Database() = default;
  ~Database() { Close(); }
  Database(const Database&) = delete;
  Database& operator=(const Database&) = delete;

  void Open(const std::string& path, int flags) {
    if (sqlite3_open_v2(path.c_str(), &db_, flags, nullptr) != SQLITE_OK) {
      const std::string message = "open " + path + ": " + sqlite3_errmsg(db_);
      sqlite3_close(db_);
      db_ = nullptr;
      throw RecordError("sqlite: " + message);
    }
  }
  void Close() {
    if (db_ != nullptr) sqlite3_close(db_);
    db_ = nullptr;
  }
  sqlite3* get() const noexcept { return db_; }

 private:
  sqlite3* db_ = nullptr;
};

class Statement {
 public:
  Statement() = default;
  explicit Statement(sqlite3_stmt* stmt) : stmt_(stmt) {}
  ~Statement() { sqlite3_finalize(stmt_); }
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;
  Statement(Statement&& o) noexcept : stmt_(std::exchange(o.stmt_, nullptr)) {}
  Statement& operator=(Statement&& o) noexcept {
    if (this != &o) {
      sqlite3_finalize(stmt_);
      stmt_ = std::exchange(o.stmt_, nullptr);
    }
    return *this;
  }
  sqlite3_stmt* get() const noexcept { return stmt_; }

 private:
  sqlite3_stmt* stmt_ = nullptr;
};

inline void Exec(sqlite3* db, const std::string& sql) {
  char* error = nullptr;
  if (sqlite3_exec(db, sql.c_str(), nullptr, nullptr, &error) != SQLITE_OK) {
    const std::string message = sql + ": " + (error != nullptr ? error : "?");
    sqlite3_free(error);
    throw RecordError("sqlite: " + message);
  }
}

inline Statement Prepare(sqlite3* db, const std::string& sql) {
  sqlite3_stmt* stmt = nullptr;
  if (sqlite3_prepare_v2(db, sql.c_str(), static_cast<int>(sql.size()), &stmt, nullptr) !=
      SQLITE_OK)
    Fail(db, "prepare " + sql);
  return Statement(stmt);
}

inline void StepDone(sqlite3* db, sqlite3_stmt* stmt, const char* what) {
  if (sqlite3_step(stmt) != SQLITE_DONE) {
    sqlite3_reset(stmt);
    Fail(db, what);
  }
}

// One integer from `sql` (first column of the first row); 0 when none.
inline std::int64_t QueryInt(sqlite3* db, const std::string& sql) {
  Statement q = Prepare(db, sql);
  if (sqlite3_step(q.get()) != SQLITE_ROW || sqlite3_column_type(q.get(), 0) == SQLITE_NULL)
    return 0;
  return sqlite3_column_int64(q.get(), 0);
}

inline std::int64_t CountRows(sqlite3* db, const std::string& table) {
  return QueryInt(db, "SELECT COUNT(*) FROM \"" + table + "\"");
}

inline std::int64_t MaxRecvNs(sqlite3* db, const std::string& table) {
  return QueryInt(db, "SELECT MAX(recv_ns) FROM \"" + table + "\"");
}

// A meta value read as an integer (0 when absent).
inline std::int64_t MetaInt(sqlite3* db, const std::string& key) {
  Statement q = Prepare(db, "SELECT value FROM meta WHERE key = ?");
  sqlite3_bind_text(q.get(), 1, key.c_str(), -1, SQLITE_TRANSIENT);
  if (sqlite3_step(q.get()) != SQLITE_ROW) return 0;
  const unsigned char* text = sqlite3_column_text(q.get(), 0);
  return text != nullptr ? std::strtoll(reinterpret_cast<const char*>(text), nullptr, 10) : 0;
}

}  // namespace sblimp::record::detail
