#include "optimizer/output/campaign_store.hpp"

#include <fcntl.h>
#include <sqlite3.h>
#include <unistd.h>

#include <array>
#include <bit>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>
#include <mutex>
#include <span>
#include <stdexcept>
#include <string_view>
#include <system_error>

namespace pma::optimizer {
namespace {

constexpr int kBusyTimeoutMs = 5000;
constexpr std::string_view kFormat = "pma-campaign";

// Typeless value columns (f, best_f): REAL affinity would store integral values as integers, losing -0.0.
constexpr const char* kSchema = R"sql(
CREATE TABLE meta (
  key TEXT PRIMARY KEY NOT NULL,
  value TEXT NOT NULL
);
CREATE TABLE studies (
  seq INTEGER PRIMARY KEY AUTOINCREMENT,
  id TEXT NOT NULL UNIQUE,
  spec TEXT NOT NULL,
  status TEXT NOT NULL DEFAULT 'pending' CHECK (status IN ('pending', 'running', 'done', 'failed')),
  evaluations INTEGER NOT NULL DEFAULT 0,
  failures INTEGER NOT NULL DEFAULT 0,
  best_f,
  best_x BLOB,
  wall_time_s REAL NOT NULL DEFAULT 0,
  stop_reason TEXT NOT NULL DEFAULT '',
  message TEXT NOT NULL DEFAULT '',
  started_unix REAL,
  finished_unix REAL
);
CREATE TABLE evaluations (
  study TEXT NOT NULL REFERENCES studies(id),
  id INTEGER NOT NULL CHECK (id >= 0),
  x BLOB NOT NULL,
  f NOT NULL,
  failed INTEGER NOT NULL CHECK (failed IN (0, 1)),
  worker TEXT NOT NULL,
  attempt INTEGER NOT NULL,
  seconds REAL NOT NULL,
  finished_unix REAL NOT NULL,
  PRIMARY KEY (study, id)
) WITHOUT ROWID;
)sql";

constexpr const char* kInsertEvaluation =
    "INSERT INTO evaluations (study, id, x, f, failed, worker, attempt, seconds, finished_unix) "
    "VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?) ON CONFLICT (study, id) DO NOTHING";

constexpr const char* kStudyColumns =
    "SELECT id, spec, status, evaluations, failures, best_f, best_x, wall_time_s, stop_reason, message FROM studies";

constexpr const char* kEvaluationColumns =
    "SELECT study, id, x, f, failed, worker, attempt, seconds, finished_unix FROM evaluations";

/// False for a value cast from an integer outside the enum.
bool is_study_status(StudyStatus s) {
  return s == StudyStatus::pending || s == StudyStatus::running || s == StudyStatus::done || s == StudyStatus::failed;
}

double now_unix() { return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count(); }

/// Little-endian IEEE-754 bytes, whatever the host's byte order, so that a file moves between machines.
std::vector<unsigned char> encode_doubles(std::span<const double> values) {
  std::vector<unsigned char> bytes(values.size() * 8);
  for (std::size_t i = 0; i < values.size(); ++i) {
    const auto bits = std::bit_cast<std::uint64_t>(values[i]);
    for (std::size_t b = 0; b < 8; ++b) bytes[8 * i + b] = static_cast<unsigned char>(bits >> (8 * b));
  }
  return bytes;
}

[[noreturn]] void fail(const std::filesystem::path& file, std::string_view what, sqlite3* db) {
  std::string message = file.string() + ": " + std::string(what);
  if (db != nullptr) message += ": " + std::string(sqlite3_errmsg(db));
  throw StoreError(message);
}

/// One prepared statement; every use ends with reset() (Use does it), so a cached statement never holds a read
/// transaction open between calls.
class Statement {
 public:
  /// `persistent`: kept for the store's lifetime (a hint to SQLite's allocator).
  Statement(sqlite3* db, const std::filesystem::path& file, const char* sql, bool persistent = false)
      : db_(db), file_(&file) {
    if (sqlite3_prepare_v3(db, sql, -1, persistent ? SQLITE_PREPARE_PERSISTENT : 0, &stmt_, nullptr) != SQLITE_OK) {
      fail(file, std::string("cannot prepare '") + sql + "'", db);
    }
  }
  ~Statement() { sqlite3_finalize(stmt_); }
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;

  void bind(int i, std::int64_t v) { check(sqlite3_bind_int64(stmt_, i, v)); }
  void bind(int i, double v) { check(sqlite3_bind_double(stmt_, i, v)); }
  void bind(int i, std::string_view v) {
    check(sqlite3_bind_text64(stmt_, i, v.data(), v.size(), SQLITE_TRANSIENT, SQLITE_UTF8));
  }
  void bind(int i, const char* v) { bind(i, std::string_view(v)); }
  void bind_null(int i) { check(sqlite3_bind_null(stmt_, i)); }
  void bind_doubles(int i, std::span<const double> values) {
    const std::vector<unsigned char> bytes = encode_doubles(values);
    // A null pointer would bind NULL, not an empty BLOB.
    if (bytes.empty())
      check(sqlite3_bind_zeroblob(stmt_, i, 0));
    else
      check(sqlite3_bind_blob64(stmt_, i, bytes.data(), bytes.size(), SQLITE_TRANSIENT));
  }

  /// The raw result code of one step (SQLITE_ROW, SQLITE_DONE or an error).
  int step_code() { return sqlite3_step(stmt_); }
  /// True while there is a row; throws StoreError on an error.
  bool step() {
    const int rc = step_code();
    if (rc == SQLITE_ROW) return true;
    if (rc == SQLITE_DONE) return false;
    fail(*file_, std::string("'") + sqlite3_sql(stmt_) + "' failed", db_);
  }
  void reset() {
    sqlite3_reset(stmt_);
    sqlite3_clear_bindings(stmt_);
  }

  [[nodiscard]] bool is_null(int col) const { return sqlite3_column_type(stmt_, col) == SQLITE_NULL; }
  [[nodiscard]] std::int64_t int64(int col) const { return sqlite3_column_int64(stmt_, col); }
  [[nodiscard]] double real(int col) const { return sqlite3_column_double(stmt_, col); }
  [[nodiscard]] std::string text(int col) const {
    const auto* p = reinterpret_cast<const char*>(sqlite3_column_text(stmt_, col));
    return p == nullptr ? std::string() : std::string(p, static_cast<std::size_t>(sqlite3_column_bytes(stmt_, col)));
  }
  [[nodiscard]] std::vector<double> doubles(int col) const {
    const auto* p = static_cast<const unsigned char*>(sqlite3_column_blob(stmt_, col));
    const auto n = static_cast<std::size_t>(sqlite3_column_bytes(stmt_, col));
    if (n % 8 != 0) throw StoreError(file_->string() + ": corrupt point: a BLOB of " + std::to_string(n) + " bytes");
    std::vector<double> values(n / 8);
    for (std::size_t i = 0; i < values.size(); ++i) {
      std::uint64_t bits = 0;
      for (std::size_t b = 0; b < 8; ++b) bits |= static_cast<std::uint64_t>(p[8 * i + b]) << (8 * b);
      values[i] = std::bit_cast<double>(bits);
    }
    return values;
  }

 private:
  void check(int rc) {
    if (rc != SQLITE_OK) fail(*file_, "cannot bind a parameter", db_);
  }

  sqlite3* db_;
  const std::filesystem::path* file_;
  sqlite3_stmt* stmt_ = nullptr;
};

/// Resets a statement at the end of a scope, whatever happened.
class Use {
 public:
  explicit Use(Statement& s) : s_(s) {}
  ~Use() { s_.reset(); }
  Use(const Use&) = delete;
  Use& operator=(const Use&) = delete;
  Statement* operator->() { return &s_; }

 private:
  Statement& s_;
};

nlohmann::json parse_json(const std::filesystem::path& file, const std::string& text, std::string_view what) {
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    throw StoreError(file.string() + ": corrupt " + std::string(what) + ": " + e.what());
  }
}

std::string dump_json(const std::filesystem::path& file, const nlohmann::json& j, std::string_view what) {
  try {
    return j.dump();
  } catch (const nlohmann::json::exception& e) {
    throw StoreError(file.string() + ": cannot store " + std::string(what) + ": " + e.what());
  }
}

}  // namespace

std::string_view to_string(StudyStatus status) {
  switch (status) {
    case StudyStatus::pending: return "pending";
    case StudyStatus::running: return "running";
    case StudyStatus::done: return "done";
    case StudyStatus::failed: return "failed";
  }
  return "?";
}

StudyStatus study_status_from_string(std::string_view name) {
  for (const StudyStatus s : {StudyStatus::pending, StudyStatus::running, StudyStatus::done, StudyStatus::failed}) {
    if (name == to_string(s)) return s;
  }
  throw std::invalid_argument("study status: expected pending | running | done | failed, got '" + std::string(name) +
                              "'");
}

struct CampaignStore::Impl {
  std::filesystem::path file;
  sqlite3* db = nullptr;
  mutable std::mutex mutex;
  std::unique_ptr<Statement> insert_evaluation;  // the hot path, prepared once

  explicit Impl(std::filesystem::path f) : file(std::move(f)) {
    if (sqlite3_open_v2(file.c_str(), &db, SQLITE_OPEN_READWRITE, nullptr) != SQLITE_OK) {
      const std::string reason = db != nullptr ? sqlite3_errmsg(db) : "out of memory";
      sqlite3_close_v2(db);
      db = nullptr;
      throw StoreError(file.string() + ": cannot open: " + reason);
    }
    sqlite3_extended_result_codes(db, 1);
    sqlite3_busy_timeout(db, kBusyTimeoutMs);
  }
  ~Impl() {
    insert_evaluation.reset();
    sqlite3_close_v2(db);
  }
  Impl(const Impl&) = delete;
  Impl& operator=(const Impl&) = delete;

  void exec(const char* sql, std::string_view what) const {
    if (sqlite3_exec(db, sql, nullptr, nullptr, nullptr) != SQLITE_OK) fail(file, what, db);
  }

  /// WAL (checked: some file systems cannot share its memory index), NORMAL sync, foreign keys.
  void configure() const {
    Statement mode(db, file, "PRAGMA journal_mode=WAL");
    const std::string got = mode.step() ? mode.text(0) : std::string();
    if (got != "wal") throw StoreError(file.string() + ": cannot use the WAL journal (journal_mode is '" + got + "')");
    exec("PRAGMA synchronous=NORMAL", "cannot set synchronous=NORMAL");
    exec("PRAGMA foreign_keys=ON", "cannot enable foreign keys");
  }

  [[nodiscard]] std::optional<std::string> meta(const char* key) const {
    Statement s(db, file, "SELECT value FROM meta WHERE key = ?");
    s.bind(1, key);
    if (!s.step()) return std::nullopt;
    return s.text(0);
  }

  /// Reads only, so that a file that is refused is left untouched.
  void check_schema() const {
    // The first statement reads the file's header: this is where a file that is not SQLite shows.
    sqlite3_stmt* raw = nullptr;
    const int rc = sqlite3_prepare_v2(db, "SELECT count(*) FROM sqlite_master WHERE type = 'table' AND name = 'meta'",
                                      -1, &raw, nullptr);
    const int step = rc == SQLITE_OK ? sqlite3_step(raw) : rc;
    const std::int64_t tables = step == SQLITE_ROW ? sqlite3_column_int64(raw, 0) : 0;
    sqlite3_finalize(raw);
    if ((step & 0xff) == SQLITE_NOTADB) fail(file, "not an SQLite database", db);
    if (step != SQLITE_ROW) fail(file, "cannot read", db);
    if (tables == 0) throw StoreError(file.string() + ": not a campaign database (no meta table)");
    const std::optional<std::string> format = meta("format");
    if (format != kFormat) {
      throw StoreError(file.string() + ": not a campaign database (format '" + format.value_or("") + "', expected '" +
                       std::string(kFormat) + "')");
    }
    const std::string version = meta("schema_version").value_or("");
    if (version != std::to_string(kCampaignSchemaVersion)) {
      throw StoreError(file.string() + ": campaign database of schema version '" + version + "', expected " +
                       std::to_string(kCampaignSchemaVersion));
    }
  }

  [[nodiscard]] StudyRecord read_study(const Statement& s) const {
    StudyRecord r;
    r.id = s.text(0);
    r.spec = parse_json(file, s.text(1), "spec of study '" + r.id + "'");
    try {
      r.status = study_status_from_string(s.text(2));
    } catch (const std::invalid_argument& e) {
      throw StoreError(file.string() + ": study '" + r.id + "': " + e.what());
    }
    r.evaluations = s.int64(3);
    r.failures = s.int64(4);
    if (!s.is_null(5)) r.best_f = s.real(5);
    r.best_x = s.doubles(6);
    r.wall_time_s = s.real(7);
    r.stop_reason = s.text(8);
    r.message = s.text(9);
    return r;
  }

  [[nodiscard]] StoredEvaluation read_evaluation(const Statement& s) const {
    StoredEvaluation e;
    e.study = s.text(0);
    e.id = s.int64(1);
    e.x = s.doubles(2);
    e.f = s.real(3);
    e.failed = s.int64(4) != 0;
    e.worker = s.text(5);
    e.attempt = s.int64(6);
    e.seconds = s.real(7);
    e.finished_unix = s.real(8);
    return e;
  }

  [[nodiscard]] std::int64_t count(const char* sql, const std::string* study) const {
    Statement s(db, file, sql);
    if (study != nullptr) s.bind(1, *study);
    return s.step() ? s.int64(0) : 0;
  }
};

CampaignStore::CampaignStore(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
CampaignStore::CampaignStore(CampaignStore&&) noexcept = default;
CampaignStore& CampaignStore::operator=(CampaignStore&&) noexcept = default;
CampaignStore::~CampaignStore() = default;

CampaignStore CampaignStore::create(const std::filesystem::path& file, const nlohmann::json& campaign) {
  std::error_code ec;
  if (std::filesystem::exists(std::filesystem::symlink_status(file, ec))) {
    throw StoreError(file.string() + ": already exists (a campaign database is never overwritten)");
  }
  if (file.has_parent_path()) {
    std::filesystem::create_directories(file.parent_path(), ec);
    if (ec) throw StoreError(file.string() + ": cannot create its folder: " + ec.message());
  }
  // O_EXCL: of two processes creating the same campaign, exactly one succeeds.
  const int fd = ::open(file.c_str(), O_CREAT | O_EXCL | O_WRONLY | O_CLOEXEC, 0644);
  if (fd < 0) {
    const int err = errno;
    if (err == EEXIST) throw StoreError(file.string() + ": already exists (a campaign database is never overwritten)");
    throw StoreError(file.string() + ": cannot create: " + std::strerror(err));
  }
  ::close(fd);

  const std::string campaign_text = [&] {
    try {
      return dump_json(file, campaign, "the campaign configuration");
    } catch (...) {
      std::filesystem::remove(file, ec);
      throw;
    }
  }();
  auto impl = std::make_unique<Impl>(file);
  try {
    impl->configure();
    impl->exec("BEGIN IMMEDIATE", "cannot begin a transaction");
    impl->exec(kSchema, "cannot create the schema");
    {
      Statement insert(impl->db, impl->file, "INSERT INTO meta (key, value) VALUES (?, ?)");
      const std::array<std::pair<std::string, std::string>, 4> rows{{
          {"format", std::string(kFormat)},
          {"schema_version", std::to_string(kCampaignSchemaVersion)},
          {"created_unix", std::to_string(now_unix())},
          {"campaign", campaign_text},
      }};
      for (const auto& [key, value] : rows) {
        Use use(insert);
        use->bind(1, key);
        use->bind(2, value);
        use->step();
      }
    }
    // Makes the file recognisable by `file(1)`: "PMAC".
    impl->exec("PRAGMA application_id = 1347240259", "cannot set the application id");
    impl->exec("COMMIT", "cannot commit the schema");
  } catch (...) {
    impl.reset();
    for (const char* suffix : {"", "-wal", "-shm", "-journal"}) {
      std::filesystem::remove(file.string() + suffix, ec);
    }
    throw;
  }
  return CampaignStore(std::move(impl));
}

CampaignStore CampaignStore::open(const std::filesystem::path& file) {
  std::error_code ec;
  if (!std::filesystem::exists(file, ec)) throw StoreError(file.string() + ": no such file");
  if (!std::filesystem::is_regular_file(file, ec)) throw StoreError(file.string() + ": not a regular file");
  auto impl = std::make_unique<Impl>(file);
  impl->check_schema();
  impl->configure();
  return CampaignStore(std::move(impl));
}

const std::filesystem::path& CampaignStore::file() const { return impl_->file; }

nlohmann::json CampaignStore::campaign() const {
  const std::lock_guard lock(impl_->mutex);
  return parse_json(impl_->file, impl_->meta("campaign").value_or("null"), "campaign configuration");
}

void CampaignStore::add_study(const std::string& id, const nlohmann::json& spec) {
  const std::string text = dump_json(impl_->file, spec, "the spec of study '" + id + "'");
  const std::lock_guard lock(impl_->mutex);
  Statement s(impl_->db, impl_->file, "INSERT INTO studies (id, spec) VALUES (?, ?) ON CONFLICT (id) DO NOTHING");
  s.bind(1, id);
  s.bind(2, text);
  s.step();
}

std::vector<StudyRecord> CampaignStore::studies() const {
  const std::lock_guard lock(impl_->mutex);
  Statement s(impl_->db, impl_->file, (std::string(kStudyColumns) + " ORDER BY seq").c_str());
  std::vector<StudyRecord> out;
  while (s.step()) out.push_back(impl_->read_study(s));
  return out;
}

std::optional<StudyRecord> CampaignStore::study(const std::string& id) const {
  const std::lock_guard lock(impl_->mutex);
  Statement s(impl_->db, impl_->file, (std::string(kStudyColumns) + " WHERE id = ?").c_str());
  s.bind(1, id);
  if (!s.step()) return std::nullopt;
  return impl_->read_study(s);
}

void CampaignStore::mark_running(const std::string& id) {
  const std::lock_guard lock(impl_->mutex);
  Statement s(impl_->db, impl_->file, "UPDATE studies SET status = ?, started_unix = ? WHERE id = ?");
  s.bind(1, to_string(StudyStatus::running));
  s.bind(2, now_unix());
  s.bind(3, id);
  s.step();
  if (sqlite3_changes(impl_->db) == 0) throw StoreError(impl_->file.string() + ": unknown study '" + id + "'");
}

void CampaignStore::finish_study(const StudyRecord& r) {
  if (!is_study_status(r.status)) {
    throw StoreError(impl_->file.string() + ": study '" + r.id + "': status " +
                     std::to_string(static_cast<int>(r.status)) + ", expected pending, running, done or failed");
  }
  if (r.best_f && std::isnan(*r.best_f)) {
    throw StoreError(impl_->file.string() + ": study '" + r.id + "': best value is NaN");
  }
  const std::lock_guard lock(impl_->mutex);
  Statement s(impl_->db, impl_->file,
              "UPDATE studies SET status = ?, evaluations = ?, failures = ?, best_f = ?, best_x = ?, wall_time_s = ?, "
              "stop_reason = ?, message = ?, finished_unix = ? WHERE id = ?");
  s.bind(1, to_string(r.status));
  s.bind(2, r.evaluations);
  s.bind(3, r.failures);
  if (r.best_f)
    s.bind(4, *r.best_f);
  else
    s.bind_null(4);
  s.bind_doubles(5, r.best_x);
  s.bind(6, r.wall_time_s);
  s.bind(7, r.stop_reason);
  s.bind(8, r.message);
  if (r.status == StudyStatus::done || r.status == StudyStatus::failed)
    s.bind(9, now_unix());
  else
    s.bind_null(9);
  s.bind(10, r.id);
  s.step();
  if (sqlite3_changes(impl_->db) == 0) throw StoreError(impl_->file.string() + ": unknown study '" + r.id + "'");
}

bool CampaignStore::record_evaluation(const StoredEvaluation& e) {
  const std::string where =
      impl_->file.string() + ": evaluation " + std::to_string(e.id) + " of study '" + e.study + "'";
  if (std::isnan(e.f)) throw StoreError(where + ": the value is NaN (a failed evaluation stores its penalty)");
  if (e.id < 0) throw StoreError(where + ": negative id");
  const double finished = e.finished_unix != 0.0 ? e.finished_unix : now_unix();

  const std::lock_guard lock(impl_->mutex);
  if (!impl_->insert_evaluation) {
    impl_->insert_evaluation = std::make_unique<Statement>(impl_->db, impl_->file, kInsertEvaluation, true);
  }
  Use s(*impl_->insert_evaluation);
  s->bind(1, e.study);
  s->bind(2, e.id);
  s->bind_doubles(3, e.x);
  s->bind(4, e.f);
  s->bind(5, std::int64_t{e.failed ? 1 : 0});
  s->bind(6, e.worker);
  s->bind(7, e.attempt);
  s->bind(8, e.seconds);
  s->bind(9, finished);
  const int rc = s->step_code();
  if (rc == SQLITE_CONSTRAINT_FOREIGNKEY) throw StoreError(where + ": unknown study '" + e.study + "'");
  if (rc != SQLITE_DONE) throw StoreError(where + ": cannot store: " + sqlite3_errmsg(impl_->db));
  return sqlite3_changes(impl_->db) == 1;
}

std::vector<StoredEvaluation> CampaignStore::evaluations(const std::string& study) const {
  const std::lock_guard lock(impl_->mutex);
  Statement s(impl_->db, impl_->file, (std::string(kEvaluationColumns) + " WHERE study = ? ORDER BY id").c_str());
  s.bind(1, study);
  std::vector<StoredEvaluation> out;
  while (s.step()) out.push_back(impl_->read_evaluation(s));
  return out;
}

std::int64_t CampaignStore::evaluation_count(const std::string& study) const {
  const std::lock_guard lock(impl_->mutex);
  return impl_->count("SELECT count(*) FROM evaluations WHERE study = ?", &study);
}

std::int64_t CampaignStore::evaluation_count() const {
  const std::lock_guard lock(impl_->mutex);
  return impl_->count("SELECT count(*) FROM evaluations", nullptr);
}

std::int64_t CampaignStore::failure_count(const std::string& study) const {
  const std::lock_guard lock(impl_->mutex);
  return impl_->count("SELECT count(*) FROM evaluations WHERE study = ? AND failed = 1", &study);
}

std::optional<StoredEvaluation> CampaignStore::best_evaluation(const std::string& study) const {
  const std::lock_guard lock(impl_->mutex);
  Statement s(impl_->db, impl_->file,
              (std::string(kEvaluationColumns) + " WHERE study = ? AND failed = 0 ORDER BY f, id LIMIT 1").c_str());
  s.bind(1, study);
  if (!s.step()) return std::nullopt;
  return impl_->read_evaluation(s);
}

}  // namespace pma::optimizer
