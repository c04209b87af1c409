#include "sblimp/record/recorder.h"

#include <sqlite3.h>

#include <algorithm>
#include <cinttypes>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <map>
#include <set>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "sblimp/dds/dds.h"
#include "sblimp/record/record_db.h"
#include "sblimp/record/sample_fields.h"
#include "sblimp/record/sample_json.h"
#include "sqlite_util.h"

namespace sblimp::record {
namespace {

using detail::Exec;
using detail::Prepare;
using detail::Statement;

std::int64_t WallNowNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

std::string HandleText(dds_instance_handle_t handle) {
  char buf[20];
  std::snprintf(buf, sizeof buf, "%016" PRIx64, static_cast<std::uint64_t>(handle));
  return buf;
}

// Column names and SQL types of a topic's body, from sample_fields.h.
class SchemaVisitor {
 public:
  std::vector<std::pair<std::string, const char*>> columns;

  template <typename X>
  void value(const char* name, X) {
    if (sequence_depth_ > 0) return;
    const char* type = std::is_same_v<X, double>        ? "REAL"
                       : std::is_same_v<X, const char*> ? "TEXT"
                                                        : "INTEGER";
    columns.emplace_back(Name(name), type);
  }
  void begin_struct(const char* name) { Push(name); }
  void end_struct() { Pop(); }
  void begin_array(const char* name) { Push(name); }
  void end_array() { Pop(); }
  void begin_sequence(const char* name) {
    if (sequence_depth_++ == 0) columns.emplace_back(Name(name), "TEXT");
  }
  void end_sequence() { --sequence_depth_; }

 private:
  struct Frame {
    std::string prefix;
    int next_index = 0;
  };
  std::string Name(const char* name) {
    if (frames_.empty()) return name;
    Frame& f = frames_.back();
    return f.prefix + "_" + (name != nullptr ? std::string(name) : std::to_string(f.next_index++));
  }
  void Push(const char* name) {
    if (sequence_depth_ > 0) return;
    frames_.push_back(Frame{Name(name), 0});
  }
  void Pop() {
    if (sequence_depth_ > 0) return;
    frames_.pop_back();
  }
  std::vector<Frame> frames_;
  int sequence_depth_ = 0;
};

// Binds a body to an INSERT, in the order SchemaVisitor named the columns.
class BindVisitor {
 public:
  BindVisitor(sqlite3_stmt* stmt, int first_index) : stmt_(stmt), index_(first_index) {}

  void value(const char* name, double x) {
    if (sequence_depth_ > 0) return json_.value(name, x);
    sqlite3_bind_double(stmt_, index_++, x);
  }
  void value(const char* name, const char* text) {
    if (sequence_depth_ > 0) return json_.value(name, text);
    sqlite3_bind_text(stmt_, index_++, text, -1, SQLITE_TRANSIENT);
  }
  void value(const char* name, bool x) {
    if (sequence_depth_ > 0) return json_.value(name, x);
    sqlite3_bind_int(stmt_, index_++, x ? 1 : 0);
  }
  template <typename X>
  void value(const char* name, X x) {
    static_assert(std::is_integral_v<X>);
    if (sequence_depth_ > 0) return json_.value(name, x);
    sqlite3_bind_int64(stmt_, index_++, static_cast<sqlite3_int64>(x));
  }
  void begin_struct(const char* name) {
    if (sequence_depth_ > 0) json_.begin_struct(name);
  }
  void end_struct() {
    if (sequence_depth_ > 0) json_.end_struct();
  }
  void begin_array(const char* name) {
    if (sequence_depth_ > 0) json_.begin_array(name);
  }
  void end_array() {
    if (sequence_depth_ > 0) json_.end_array();
  }
  void begin_sequence(const char* name) {
    if (sequence_depth_++ == 0) {
      text_.clear();
      json_ = JsonVisitor(&text_);
      json_.begin_array(nullptr);
    } else {
      json_.begin_array(name);
    }
  }
  void end_sequence() {
    json_.end_array();
    if (--sequence_depth_ == 0)
      sqlite3_bind_text(stmt_, index_++, text_.c_str(), static_cast<int>(text_.size()),
                        SQLITE_TRANSIENT);
  }

 private:
  sqlite3_stmt* stmt_;
  int index_;
  int sequence_depth_ = 0;
  std::string text_;
  JsonVisitor json_{&text_};
};

constexpr int kFixedColumns = 6;  // recv_ns, source_ns, writer, seq, stamp_ns, vehicle_id

}  // namespace

// What every topic's sink shares: the file and the gap statement.
struct SinkContext {
  sqlite3* db = nullptr;
  Statement insert_gap;
  std::uint64_t gaps = 0;
};

class TopicSink {
 public:
  virtual ~TopicSink() = default;
  /// Takes everything the reader holds into the open transaction.
  virtual std::size_t Drain(std::int64_t now_ns) = 0;
  virtual dds_entity_t condition() const = 0;
  virtual std::int32_t matched_writers() const = 0;
  const std::string& table() const { return table_; }
  std::uint64_t rows() const { return rows_; }

 protected:
  std::string table_;
  std::uint64_t rows_ = 0;
};

namespace {

template <typename T>
class TypedSink final : public TopicSink {
 public:
  TypedSink(SinkContext* ctx, const dds::Participant& participant,
            const dds::Subscriber& subscriber, dds::RunMode mode, std::size_t batch)
      : ctx_(ctx),
        topic_(participant),
        reader_(subscriber, topic_, dds::RecorderQos(dds::TopicQos<T>(mode))),
        buffer_(batch) {
    table_ = TableName<T>();
    T zero{};
    SchemaVisitor schema;
    VisitBody(zero, schema);
    std::string create = "CREATE TABLE IF NOT EXISTS \"" + table_ +
                         "\" (recv_ns INTEGER NOT NULL, source_ns INTEGER, writer TEXT NOT NULL, "
                         "seq INTEGER, stamp_ns INTEGER, vehicle_id INTEGER";
    std::string insert = "INSERT INTO \"" + table_ +
                         "\" (recv_ns, source_ns, writer, seq, stamp_ns, vehicle_id";
    std::string values = ") VALUES (?,?,?,?,?,?";
    for (const auto& [name, type] : schema.columns) {
      create += ", \"" + name + "\" " + type;
      insert += ", \"" + name + "\"";
      values += ",?";
    }
    create += ")";
    insert += values + ")";
    Exec(ctx_->db, create);
    AddAppendedColumns(schema);
    insert_ = Prepare(ctx_->db, insert);
  }

  // A recording made before a member was appended to the IDL (--append on
  // an older file) lacks its column: add it, so the recorder goes on and
  // the older rows read NULL there. Readers that name their columns keep
  // working on either file.
  void AddAppendedColumns(const SchemaVisitor& schema) {
    std::set<std::string> have;
    Statement info = Prepare(ctx_->db, "PRAGMA table_info(\"" + table_ + "\")");
    while (sqlite3_step(info.get()) == SQLITE_ROW)
      if (const unsigned char* name = sqlite3_column_text(info.get(), 1))
        have.insert(reinterpret_cast<const char*>(name));
    for (const auto& [name, type] : schema.columns)
      if (have.count(name) == 0)
        Exec(ctx_->db, "ALTER TABLE \"" + table_ + "\" ADD COLUMN \"" + name + "\" " + type);
  }

  dds_entity_t condition() const override { return reader_.condition(); }
  std::int32_t matched_writers() const override { return reader_.matched_writers(); }

  std::size_t Drain(std::int64_t now_ns) override {
    std::size_t total = 0;
    for (;;) {
      const dds_return_t n = reader_.take(buffer_);
      if (n < 0) break;
      for (std::size_t i = 0; i < buffer_.size(); ++i) Insert(buffer_[i], buffer_.info(i), now_ns);
      total += buffer_.size();
      if (buffer_.size() + buffer_.invalid_size() < buffer_.capacity()) break;
    }
    rows_ += total;
    return total;
  }

 private:
  void Insert(const T& sample, const dds_sample_info_t& info, std::int64_t now_ns) {
    sqlite3_stmt* s = insert_.get();
    const std::string& writer = WriterText(info.publication_handle);
    sqlite3_bind_int64(s, 1, now_ns);
    sqlite3_bind_int64(s, 2, info.source_timestamp);
    // STATIC: the cached text outlives the step.
    sqlite3_bind_text(s, 3, writer.c_str(), static_cast<int>(writer.size()), SQLITE_STATIC);
    sqlite3_bind_int64(s, 4, static_cast<sqlite3_int64>(sample.header.seq));
    sqlite3_bind_int64(s, 5, sample.header.stamp_ns);
    std::int64_t vehicle = -1;
    if constexpr (HasVehicleId<T>::value) {
      vehicle = sample.vehicle_id;
      sqlite3_bind_int64(s, 6, vehicle);
    } else {
      sqlite3_bind_null(s, 6);
    }
    BindVisitor bind(s, kFixedColumns + 1);
    VisitBody(sample, bind);
    detail::StepDone(ctx_->db, s, "insert");
    sqlite3_reset(s);
    TrackSeq(info.publication_handle, vehicle, sample.header.seq, writer, now_ns);
  }

  const std::string& WriterText(dds_instance_handle_t handle) {
    auto it = writer_text_.find(handle);
    if (it == writer_text_.end()) it = writer_text_.emplace(handle, HandleText(handle)).first;
    return it->second;
  }

  void TrackSeq(dds_instance_handle_t writer, std::int64_t vehicle, std::uint64_t seq,
                const std::string& writer_text, std::int64_t now_ns) {
    if (seq == 0) return;  // "not set"
    const auto key = std::make_pair(static_cast<std::uint64_t>(writer), vehicle);
    auto it = last_seq_.find(key);
    if (it == last_seq_.end()) {
      last_seq_.emplace(key, seq);
      return;
    }
    const std::uint64_t expected = it->second + 1;
    if (seq > expected) {
      sqlite3_stmt* g = ctx_->insert_gap.get();
      sqlite3_bind_text(g, 1, table_.c_str(), -1, SQLITE_TRANSIENT);
      if (vehicle >= 0)
        sqlite3_bind_int64(g, 2, vehicle);
      else
        sqlite3_bind_null(g, 2);
      sqlite3_bind_text(g, 3, writer_text.c_str(), -1, SQLITE_TRANSIENT);
      sqlite3_bind_int64(g, 4, static_cast<sqlite3_int64>(expected));
      sqlite3_bind_int64(g, 5, static_cast<sqlite3_int64>(seq));
      sqlite3_bind_int64(g, 6, now_ns);
      detail::StepDone(ctx_->db, g, "insert gap");
      sqlite3_reset(g);
      ++ctx_->gaps;
    }
    it->second = std::max(it->second, seq);
  }

  SinkContext* ctx_;
  dds::Topic<T> topic_;
  dds::Reader<T> reader_;
  dds::SampleBuffer<T> buffer_;
  Statement insert_;
  std::map<std::pair<std::uint64_t, std::int64_t>, std::uint64_t> last_seq_;
  std::map<dds_instance_handle_t, std::string> writer_text_;
};

std::string UtcText(std::int64_t ns) {
  const std::time_t secs = static_cast<std::time_t>(ns / 1000000000);
  std::tm tm{};
  gmtime_r(&secs, &tm);
  char buf[40];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

}  // namespace

struct Recorder::Impl {
  RecorderOptions options;
  detail::Database db;
  SinkContext ctx;
  Statement put_meta;
  // DDS entities after the database: destroyed first, so no reader
  // outlives the statements... order among them: participant first.
  std::unique_ptr<dds::Participant> participant;
  std::unique_ptr<dds::Subscriber> subscriber;
  std::vector<std::unique_ptr<TopicSink>> sinks;
  std::unique_ptr<dds::WaitSet> waitset;
  std::vector<dds_attach_t> tags;
  std::chrono::steady_clock::time_point last_commit;
  std::size_t rows_since_commit = 0;
  std::uint64_t commits = 0;
  std::atomic<std::uint64_t> rows{0};
  bool closed = false;
  RecorderStats final_stats;  // kept when Close() drops the sinks
  // Appending after a restart: what the file held already.
  std::int64_t prior_rows = 0;
  std::int64_t prior_gaps = 0;

  void Meta(const std::string& key, const std::string& value) {
    sqlite3_stmt* s = put_meta.get();
    sqlite3_bind_text(s, 1, key.c_str(), -1, SQLITE_TRANSIENT);
    sqlite3_bind_text(s, 2, value.c_str(), -1, SQLITE_TRANSIENT);
    detail::StepDone(db.get(), s, "meta");
    sqlite3_reset(s);
  }

  std::size_t DrainAll() {
    const std::int64_t now = WallNowNs();
    std::size_t n = 0;
    for (auto& sink : sinks) n += sink->Drain(now);
    rows_since_commit += n;
    rows.fetch_add(n, std::memory_order_relaxed);
    return n;
  }

  void Commit() {
    Exec(db.get(), "COMMIT");
    Exec(db.get(), "BEGIN");
    ++commits;
    rows_since_commit = 0;
    last_commit = std::chrono::steady_clock::now();
  }
};

Recorder::Recorder(RecorderOptions options) : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.options = std::move(options);
  namespace fs = std::filesystem;
  const fs::path path(m.options.out_path);
  if (path.empty()) throw RecordError("sblimp-record: no output file");
  std::error_code ec;
  const bool resume = m.options.append && fs::exists(path, ec);
  if (fs::exists(path, ec) && !resume) {
    if (!m.options.overwrite)
      throw RecordError("sblimp-record: " + m.options.out_path +
                        " exists (use --force to replace it, --append to go on with it)");
    for (const char* suffix : {"", "-wal", "-shm", "-journal"})
      fs::remove(m.options.out_path + suffix, ec);
  }
  m.db.Open(m.options.out_path, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE);
  sqlite3* db = m.db.get();
  m.ctx.db = db;
  // A reader that opens the file while the recorder starts (sblimp-report,
  // a test, a user's sqlite3) holds a lock for a moment: wait for it rather
  // than fail ("database is locked" on the journal switch below cost a
  // recorder restart).
  sqlite3_busy_timeout(db, kBusyTimeout_ms);
  // WAL + synchronous NORMAL: a commit is an append, no fsync per batch.
  Exec(db, "PRAGMA journal_mode=WAL");
  Exec(db, "PRAGMA synchronous=NORMAL");
  Exec(db, "CREATE TABLE IF NOT EXISTS meta (key TEXT PRIMARY KEY, value TEXT)");
  Exec(db,
       "CREATE TABLE IF NOT EXISTS gaps (topic TEXT NOT NULL, vehicle_id INTEGER, writer TEXT "
       "NOT NULL, expected_seq INTEGER NOT NULL, got_seq INTEGER NOT NULL, recv_ns INTEGER)");
  Exec(db,
       "CREATE TABLE IF NOT EXISTS outages (start_ns INTEGER, end_ns INTEGER NOT NULL, "
       "why TEXT NOT NULL)");
  m.ctx.insert_gap = Prepare(db, "INSERT INTO gaps VALUES (?,?,?,?,?,?)");
  m.put_meta = Prepare(db, "INSERT OR REPLACE INTO meta VALUES (?,?)");

  m.participant = std::make_unique<dds::Participant>(m.options.domain);
  m.subscriber = std::make_unique<dds::Subscriber>(*m.participant, dds::kAllPartitions);
  Exec(db, "BEGIN");
  ForEachTopicType([&](auto tag) {
    using T = typename decltype(tag)::type;
    m.sinks.push_back(std::make_unique<TypedSink<T>>(&m.ctx, *m.participant, *m.subscriber,
                                                     m.options.mode, m.options.take_batch));
  });
  m.waitset = std::make_unique<dds::WaitSet>(*m.participant);
  for (std::size_t i = 0; i < m.sinks.size(); ++i)
    m.waitset->attach(*m.sinks[i], static_cast<dds_attach_t>(i));
  m.tags.resize(m.sinks.size());

  const std::int64_t start = WallNowNs();
  if (resume) {
    // A restarted recorder: what was sent while none ran is lost to this
    // file; the outage says from when (the last row recorded) to when.
    m.prior_rows = detail::MetaInt(db, "rows_before_restart");
    std::int64_t last_ns = 0;
    for (const auto& sink : m.sinks) {
      m.prior_rows += detail::CountRows(db, sink->table());
      last_ns = std::max(last_ns, detail::MaxRecvNs(db, sink->table()));
    }
    m.prior_gaps = detail::CountRows(db, "gaps");
    sqlite3_stmt* o = nullptr;
    Statement outage = Prepare(db, "INSERT INTO outages VALUES (?,?,?)");
    o = outage.get();
    if (last_ns > 0) sqlite3_bind_int64(o, 1, last_ns);
    else sqlite3_bind_null(o, 1);
    sqlite3_bind_int64(o, 2, start);
    sqlite3_bind_text(o, 3, "recorder restarted", -1, SQLITE_STATIC);
    detail::StepDone(db, o, "insert outage");
    const std::int64_t restarts = detail::MetaInt(db, "restarts") + 1;
    m.Meta("restarts", std::to_string(restarts));
    m.Meta("restart_" + std::to_string(restarts) + "_ns", std::to_string(start));
    m.Meta("rows_before_restart", std::to_string(m.prior_rows));
    std::fprintf(stderr, "sblimp-record: %s: going on after a restart (outage %lld)\n",
                 m.options.out_path.c_str(), static_cast<long long>(restarts));
  } else {
    m.Meta("start_ns", std::to_string(start));
    m.Meta("start_utc", UtcText(start));
    m.Meta("domain", std::to_string(m.options.domain));
    m.Meta("mode", m.options.mode == dds::RunMode::kLockstep ? "lockstep" : "realtime");
    m.Meta("argv", m.options.argv);
    m.Meta("schema_version", "2");
  }
  m.Commit();
}

Recorder::~Recorder() {
  try {
    Close();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "sblimp-record: closing: %s\n", e.what());
  }
}

std::size_t Recorder::Poll(std::chrono::nanoseconds timeout) {
  Impl& m = *impl_;
  if (m.closed) return 0;
  const auto due = m.last_commit + m.options.commit_period;
  const auto now = std::chrono::steady_clock::now();
  const auto until_commit = std::max(std::chrono::nanoseconds::zero(),
                                     std::chrono::nanoseconds(due - now));
  const dds_return_t n = m.waitset->wait(std::min(timeout, until_commit));
  std::size_t rows = 0;
  if (n > 0) rows = m.DrainAll();
  if (m.rows_since_commit > 0 && (m.rows_since_commit >= m.options.commit_rows ||
                                  std::chrono::steady_clock::now() >= due))
    m.Commit();
  else if (m.rows_since_commit == 0 && std::chrono::steady_clock::now() >= due)
    m.last_commit = std::chrono::steady_clock::now();
  return rows;
}

void Recorder::Run(const std::atomic<bool>& stop, std::chrono::nanoseconds duration) {
  using namespace std::chrono_literals;
  const auto start = std::chrono::steady_clock::now();
  while (!stop.load()) {
    auto slice = std::chrono::nanoseconds(50ms);
    if (duration > 0ns) {
      const auto left = duration - (std::chrono::steady_clock::now() - start);
      if (left <= 0ns) break;
      slice = std::min(slice, std::chrono::nanoseconds(left));
    }
    Poll(slice);
  }
  Close();
}

void Recorder::Commit() {
  if (impl_->closed) return;
  impl_->DrainAll();
  impl_->Commit();
}

void Recorder::Close() {
  Impl& m = *impl_;
  if (m.closed) return;
  m.closed = true;
  m.DrainAll();
  // No more samples: readers go before the statements and the file.
  m.waitset.reset();
  m.final_stats = stats();
  const RecorderStats& s = m.final_stats;
  m.sinks.clear();
  m.subscriber.reset();
  m.participant.reset();
  sqlite3* db = m.db.get();
  m.Meta("end_ns", std::to_string(WallNowNs()));
  m.Meta("rows", std::to_string(s.rows + static_cast<std::uint64_t>(m.prior_rows)));
  m.Meta("gaps", std::to_string(s.gaps + static_cast<std::uint64_t>(m.prior_gaps)));
  for (const auto& [table, count] : s.rows_per_topic) {
    if (count == 0 && m.prior_rows == 0) continue;
    Exec(db, "CREATE INDEX IF NOT EXISTS \"" + table + "_by_vehicle\" ON \"" + table +
                 "\" (vehicle_id, stamp_ns, seq)");
  }
  Exec(db, "COMMIT");
  m.put_meta = Statement();
  m.ctx.insert_gap = Statement();
  // Back to a single self-contained file (no -wal, -shm beside it).
  Exec(db, "PRAGMA journal_mode=DELETE");
  m.db.Close();
}

std::uint64_t Recorder::rows() const noexcept { return impl_->rows.load(); }

std::int32_t Recorder::matched_writers() const {
  std::int32_t n = 0;
  for (const auto& sink : impl_->sinks) n += sink->matched_writers();
  return n;
}

RecorderStats Recorder::stats() const {
  if (impl_->closed && impl_->sinks.empty()) return impl_->final_stats;
  RecorderStats s;
  for (const auto& sink : impl_->sinks) {
    s.rows_per_topic[sink->table()] = sink->rows();
    s.rows += sink->rows();
  }
  s.gaps = impl_->ctx.gaps;
  s.commits = impl_->commits;
  return s;
}

}  // namespace sblimp::record
