#pragma once
/// @file
/// The SQLite store of a tuning campaign: the campaign's resolved configuration, its studies (one scenario x
/// algorithm x seed x bounds x backend each) and every evaluation, each written in its own transaction as it
/// completes, so that `pma optimize --resume` continues after the optimizer was killed (even with kill -9) and
/// `pma campaign report` can read a campaign while it runs.
///
/// One file, journal_mode=WAL, synchronous=NORMAL (a committed evaluation survives a process kill; a power cut may
/// lose the last ones, never corrupt the file), foreign_keys=ON, busy_timeout 5 s (a reader never makes a writer
/// fail). Schema version 1:
///
///     meta(key TEXT PRIMARY KEY, value TEXT)   -- format = 'pma-campaign', schema_version = '1', campaign = JSON,
///                                              -- created_unix
///     studies(seq INTEGER PRIMARY KEY AUTOINCREMENT,            -- insertion order
///             id TEXT UNIQUE, spec TEXT (JSON), status TEXT CHECK(pending|running|done|failed),
///             evaluations, failures, best_f, best_x BLOB, wall_time_s, stop_reason, message,
///             started_unix, finished_unix)
///     evaluations(study TEXT REFERENCES studies(id), id INTEGER, x BLOB, f, failed, worker, attempt, seconds,
///                 finished_unix, PRIMARY KEY (study, id)) WITHOUT ROWID
///
/// Points (x, best_x) are BLOBs of little-endian IEEE-754 doubles: bit for bit, -0.0, denormals and NaN payloads
/// included. The values f and best_f are stored as 8-byte IEEE reals in columns without a declared type: a column
/// of REAL affinity would store integral values as integers and read -0.0 back as +0.0. NaN values are refused
/// (SQLite would store NULL).
///
/// Thread-safe: one connection guarded by a mutex; several threads (one per running study) may record evaluations
/// at once. Several processes may open the same file (e.g. a report beside a running campaign).

#include <nlohmann/json.hpp>

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace pma::optimizer {

/// Any failure of the store. The message names the file.
class StoreError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The version create() writes and open() accepts.
inline constexpr int kCampaignSchemaVersion = 1;

/// Where a study is: not started, started (and not finished, or interrupted: resumable), finished, failed.
enum class StudyStatus { pending, running, done, failed };

/// "pending", "running", "done", "failed": the text of the studies.status column, the report and the progress board
/// ("?" for a value outside the enum).
std::string_view to_string(StudyStatus status);
/// The status `name` spells; throws std::invalid_argument for any other text.
StudyStatus study_status_from_string(std::string_view name);

struct StoredEvaluation {
  std::string study;
  std::int64_t id = 0;    ///< 0, 1, ... within its study
  std::vector<double> x;  ///< the point in the problem's units, stored bit for bit
  double f = 0.0;         ///< the value (the failure penalty when failed), stored bit for bit; not NaN
  bool failed = false;
  std::string worker;          ///< who computed it ("" if replayed or unknown)
  std::int64_t attempt = 0;    ///< 0 = first try; > 0 after re-sends
  double seconds = 0.0;        ///< time the worker spent
  double finished_unix = 0.0;  ///< wall clock when stored, seconds since the epoch (record_evaluation sets it if 0)
  friend bool operator==(const StoredEvaluation&, const StoredEvaluation&) = default;
};

struct StudyRecord {
  std::string id;
  /// The resolved study as the campaign configuration serialises it: {"id", "scenario_file", "scenario" (with
  /// "name"), "backend" ("inproc" | "dds"), "optimizer" {"algorithm", "seed", "max_evaluations", "parameters"
  /// [{"name", "min", "max", "log"}], ...}}.
  nlohmann::json spec;
  StudyStatus status = StudyStatus::pending;
  std::int64_t evaluations = 0;
  std::int64_t failures = 0;
  std::optional<double> best_f;
  std::vector<double> best_x;
  double wall_time_s = 0.0;
  std::string stop_reason;  ///< converged | max_evaluations | max_time | ""
  std::string message;      ///< the error when failed
};

class CampaignStore {
 public:
  /// Creates a new database file (and its parent folders) holding the campaign's resolved configuration, which has
  /// at least {"name", "studies"}; the rest is opaque. Throws StoreError if the file already exists or cannot be
  /// created (a half-made file is removed).
  static CampaignStore create(const std::filesystem::path& file, const nlohmann::json& campaign);
  /// Opens an existing one. Throws StoreError naming the file when it is missing, not an SQLite database, or not a
  /// campaign database of schema version kCampaignSchemaVersion. Opening changes nothing in a file it refuses.
  static CampaignStore open(const std::filesystem::path& file);

  CampaignStore(CampaignStore&&) noexcept;
  CampaignStore& operator=(CampaignStore&&) noexcept;
  ~CampaignStore();

  [[nodiscard]] const std::filesystem::path& file() const;
  [[nodiscard]] nlohmann::json campaign() const;

  /// Adds a study (status pending) unless one with this id exists (then nothing changes). Insertion order is kept.
  void add_study(const std::string& id, const nlohmann::json& spec);
  [[nodiscard]] std::vector<StudyRecord> studies() const;  ///< in insertion order
  [[nodiscard]] std::optional<StudyRecord> study(const std::string& id) const;
  /// Sets the status to running. Throws StoreError for an unknown study.
  void mark_running(const std::string& id);
  /// Stores the final state of a study (every field of `record` but its spec, which never changes). Throws
  /// StoreError for an unknown study or a status outside StudyStatus.
  void finish_study(const StudyRecord& record);

  /// Inserts one evaluation in its own transaction, durable against a process kill once it returns. Returns false,
  /// changing nothing, when (study, id) is already stored (a duplicate, e.g. a re-sent request answered twice).
  /// Throws StoreError for an unknown study, a NaN value or a negative id.
  bool record_evaluation(const StoredEvaluation& e);
  /// A study's evaluations in id order (empty for an unknown study).
  [[nodiscard]] std::vector<StoredEvaluation> evaluations(const std::string& study) const;
  [[nodiscard]] std::int64_t evaluation_count(const std::string& study) const;
  [[nodiscard]] std::int64_t evaluation_count() const;  ///< all studies
  /// The failed evaluations of a study so far.
  [[nodiscard]] std::int64_t failure_count(const std::string& study) const;
  /// The successful evaluation of lowest f so far (the lowest id among equal values); nullopt when there is none.
  [[nodiscard]] std::optional<StoredEvaluation> best_evaluation(const std::string& study) const;

 private:
  struct Impl;
  explicit CampaignStore(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace pma::optimizer
