#pragma once
/// @file
/// sblimp-record's engine: every topic of a domain, every partition ("*"),
/// into one SQLite file.
///
/// Inputs: samples of every topic type (ForEachTopicType), read with RecorderQos (the
/// writers' reliability and durability for `mode`, keep all), so a
/// reliable writer keeps its samples until the recorder has them and a
/// latched one hands over its current value.
/// Output: an SQLite file (libsqlite3), schema:
///   meta(key TEXT PRIMARY KEY, value TEXT)     start_ns, start_utc, domain,
///                                              mode, argv; at close end_ns,
///                                              rows, gaps
///   <Type>(recv_ns, source_ns, writer, seq, stamp_ns, vehicle_id, fields...)
///       one table per topic, named by the topic type ("GroundTruth").
///       recv_ns: wall clock (ns since the Unix epoch) when the recorder
///       took the sample; source_ns: DDS source timestamp; writer: the
///       writer's publication handle (16 hex digits; unique per writer in
///       one recording); seq, stamp_ns: Header; vehicle_id: the key (NULL
///       for EmergencyStop and SimStatus). Then every member flattened to
///       a typed column in IDL order (p_WB_x, q_WB_w, thrust_N_0,
///       rejections_stale_input; REAL, INTEGER, TEXT; enums as INTEGER,
///       booleans 0/1); a sequence (Tick.samples, Mission.waypoints) is one
///       TEXT column of JSON. See sample_fields.h. A member appended to
///       the IDL is a column appended to the table: --append on an older
///       file adds it (ALTER TABLE), older rows read NULL there (e.g.
///       ContactEvent.part_a, part_b).
///   gaps(topic, vehicle_id, writer, expected_seq, got_seq, recv_ns)
///       a row each time Header.seq of one (writer, vehicle) skips forward.
///       One writer per (topic, vehicle) is the project's rule (per-vehicle
///       partitions), so its seq counts 1, 2, 3... A writer's first sample
///       is never a gap (the recorder may have started late).
///   outages(start_ns, end_ns, why)
///       a row per restart of the recorder on this file (append): from
///       its last recorded row (NULL if none) to the restart, wall clock.
///       Nothing sent in between is in the file.
/// State: the open transaction (committed every commit_period or
/// commit_rows rows, whichever comes first), the last seq per (topic,
/// writer, vehicle).
///
/// Threading: one thread calls Poll/Run/Commit/Close; nothing runs on
/// Cyclone's threads. rows() may be read from any thread.

#include <dds/dds.h>

#include <atomic>
#include <chrono>
#include <cstdint>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>

#include "sblimp/dds/qos.h"

namespace sblimp::record {

/// SQLite or DDS refused something while opening or writing a recording.
class RecordError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct RecorderOptions {
  std::string out_path;                         ///< the SQLite file to create
  bool overwrite = false;                       ///< replace an existing file
  /// Go on with an existing recording (a restarted recorder): its tables
  /// are kept, and the time no recorder ran becomes a row of `outages`.
  bool append = false;
  dds_domainid_t domain = 0;
  /// Picks the readers' reliability: sensor topics are best effort in real
  /// time and reliable in lockstep (a reliable reader never matches a
  /// best-effort writer; a best-effort one matches both).
  dds::RunMode mode = dds::RunMode::kLockstep;
  std::chrono::milliseconds commit_period{100};  ///< at most this long uncommitted
  std::size_t commit_rows = 20000;               ///< or this many rows
  std::size_t take_batch = 256;                  ///< samples per take, per topic
  std::string argv;                              ///< the command line, for meta
};

struct RecorderStats {
  std::uint64_t rows = 0;
  std::uint64_t gaps = 0;
  std::uint64_t commits = 0;
  std::map<std::string, std::uint64_t> rows_per_topic;  ///< by table name
};

class Recorder {
 public:
  /// Creates the file, its tables and every reader; throws RecordError or
  /// dds::Error.
  explicit Recorder(RecorderOptions options);
  /// Close().
  ~Recorder();
  Recorder(const Recorder&) = delete;
  Recorder& operator=(const Recorder&) = delete;

  /// Waits up to `timeout` for samples, writes whatever arrived on any
  /// topic, and commits when due. Returns the rows written.
  std::size_t Poll(std::chrono::nanoseconds timeout);
  /// Polls until `stop` is set or `duration` (if > 0) has passed, then
  /// Close()s. `stop` may be set from a signal handler.
  void Run(const std::atomic<bool>& stop,
           std::chrono::nanoseconds duration = std::chrono::nanoseconds::zero());
  /// Commits the open transaction now.
  void Commit();
  /// Takes what is left, commits, writes end_ns/rows/gaps to meta, adds the
  /// (vehicle_id, stamp_ns) indexes and closes the file. Idempotent.
  void Close();

  /// Rows written so far; safe from any thread.
  std::uint64_t rows() const noexcept;
  /// Writers matched on all topics right now (discovery only).
  std::int32_t matched_writers() const;
  RecorderStats stats() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace sblimp::record
