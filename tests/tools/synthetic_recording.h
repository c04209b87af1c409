#pragma once
// A recording written row by row: the recorder makes the file and its
// schema (a Recorder on a domain where nothing is published, closed at
// once), and the test inserts GroundTruth, FullStateSetpoint and
// ContactEvent rows with known stamps and errors straight into its tables,
// so a case states its timeline exactly (no DDS timing in the numbers).

#include <gtest/gtest.h>
#include <sqlite3.h>

#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>

#include "../idl/dds_test_support.h"
#include "sblimp.h"
#include "sblimp/record/recorder.h"

namespace sblimp::testing {

class SyntheticRecording {
 public:
  /// A copy of the schema-only recording at `path` (made once per process).
  explicit SyntheticRecording(const std::string& path) : path_(path) {
    std::filesystem::remove(path);
    std::filesystem::copy_file(Schema(), path);
    EXPECT_EQ(sqlite3_open(path.c_str(), &db_), SQLITE_OK);
    Exec("BEGIN");
  }
  ~SyntheticRecording() { Close(); }
  SyntheticRecording(const SyntheticRecording&) = delete;
  SyntheticRecording& operator=(const SyntheticRecording&) = delete;

  /// Commits and closes; the file is then ready for RecordDb.
  void Close() {
    if (db_ == nullptr) return;
    Exec("COMMIT");
    sqlite3_close(db_);
    db_ = nullptr;
  }

  /// Vehicle `id` at its reference (0, 0, 1) plus error_m(t) along x, every
  /// tick_s from 0 to end_s (both included).
  void Fly(std::uint16_t id, double end_s, const std::function<double(double)>& error_m,
           double tick_s = 0.01) {
    const auto ticks = static_cast<std::int64_t>(end_s / tick_s + 0.5);
    const auto tick_ns = static_cast<std::int64_t>(tick_s * 1e9 + 0.5);
    for (std::int64_t k = 0; k <= ticks; ++k) {
      const std::int64_t stamp = k * tick_ns;
      const double e = error_m(static_cast<double>(stamp) * 1e-9);
      Exec("INSERT INTO GroundTruth (recv_ns, writer, seq, stamp_ns, vehicle_id, p_WB_x, p_WB_y, "
           "p_WB_z, q_WB_w, v_WB_W_x, v_WB_W_y, v_WB_W_z) VALUES (0, 'w', " +
           std::to_string(k + 1) + ", " + std::to_string(stamp) + ", " + std::to_string(id) + ", " +
           Num(e) + ", 0, 1, 1, 0, 0, 0)");
      Exec("INSERT INTO FullStateSetpoint (recv_ns, writer, seq, stamp_ns, vehicle_id, p_WB_x, "
           "p_WB_y, p_WB_z, v_WB_W_x, v_WB_W_y, v_WB_W_z) VALUES (0, 'a', " +
           std::to_string(k + 1) + ", " + std::to_string(stamp) + ", " + std::to_string(id) +
           ", 0, 0, 1, 0, 0, 0)");
    }
  }

  /// One ContactEvent row of vehicle `id` at t_s.
  /// as_b: written as a world that sends both vehicles the same (a, b)
  /// does for its second vehicle: the other as body_a, this one as body_b.
  void Contact(std::uint16_t id, double t_s, sblimp_BodyKind other_kind, std::uint32_t other_id,
               double impulse_Ns = 0.002, double normal_speed_mps = 0.2, bool as_b = false) {
    const std::string self = "0, " + std::to_string(id);
    const std::string other = std::to_string(static_cast<int>(other_kind)) + ", " + std::to_string(other_id);
    ++contacts_;
    Exec("INSERT INTO ContactEvent (recv_ns, writer, seq, stamp_ns, vehicle_id, contact_id, "
         "body_a_kind, body_a_id, body_b_kind, body_b_id, normal_speed_mps, impulse_Ns) VALUES "
         "(0, 'c', " + std::to_string(contacts_) + ", " +
         std::to_string(static_cast<std::int64_t>(t_s * 1e9 + 0.5)) + ", " + std::to_string(id) +
         ", " + std::to_string(contacts_) + ", " + (as_b ? other : self) + ", " +
         (as_b ? self : other) + ", " + Num(normal_speed_mps) + ", " + Num(impulse_Ns) + ")");
  }

  void Exec(const std::string& sql) {
    char* error = nullptr;
    ASSERT_EQ(sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, &error), SQLITE_OK)
        << sql << ": " << (error ? error : "");
  }

  const std::string& path() const { return path_; }

 private:
  static std::string Num(double x) {
    char b[40];
    std::snprintf(b, sizeof b, "%.17g", x);
    return b;
  }
  // The recorder's own file and tables, nothing in them.
  static const std::string& Schema() {
    static const std::string path = [] {
      const std::string p = ::testing::TempDir() + "/sblimp_synthetic_schema_" +
                            std::to_string(::getpid()) + ".sqlite";
      record::RecorderOptions options;
      options.out_path = p;
      options.overwrite = true;
      options.domain = dds::testing::TestDomain(0);
      options.argv = "synthetic_recording";
      record::Recorder recorder(options);
      recorder.Close();
      return p;
    }();
    return path;
  }

  std::string path_;
  sqlite3* db_ = nullptr;
  int contacts_ = 0;
};

}  // namespace sblimp::testing
