// The SQLite store of a campaign: exact round trips, duplicates, errors naming the file, WAL, durability across a
// killed writer, and concurrent writers and readers.
#include "optimizer/output/campaign_store.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sqlite3.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <bit>
#include <cmath>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>
#include <stdexcept>
#include <thread>
#include <utility>

#include "tests/support/test_files.hpp"

namespace pma::optimizer {
namespace {

using ::testing::HasSubstr;
using testing_support::TempDir;

nlohmann::json spec(const std::string& id, const std::string& algorithm = "LN_SBPLX") {
  return {{"id", id},
          {"scenario_file", "scenarios/03_pma_reference_1.yaml"},
          {"scenario", {{"name", "03_pma_reference_1"}}},
          {"backend", "inproc"},
          {"optimizer",
           {{"algorithm", algorithm},
            {"seed", 1},
            {"max_evaluations", 300},
            {"parameters", {{{"name", "kp"}, {"min", 0.01}, {"max", 100.0}, {"log", true}}}}}}};
}

nlohmann::json campaign_json() { return {{"name", "demo"}, {"studies", {spec("a")}}, {"opaque", {{"k", 1.5}}}}; }

StoredEvaluation evaluation(const std::string& study, std::int64_t id, double f = 1.0, bool failed = false) {
  StoredEvaluation e;
  e.study = study;
  e.id = id;
  e.x = {static_cast<double>(id) / 3.0, -static_cast<double>(id)};
  e.f = f;
  e.failed = failed;
  e.worker = "worker-" + std::to_string(id % 3);
  e.attempt = id % 2;
  e.seconds = 0.25 * static_cast<double>(id);
  return e;
}

std::vector<std::uint64_t> bits(const std::vector<double>& v) {
  std::vector<std::uint64_t> out;
  for (const double x : v) out.push_back(std::bit_cast<std::uint64_t>(x));
  return out;
}

std::string read(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

/// The store error's message, or "" when nothing is thrown.
template <typename F>
std::string store_error(F&& f) {
  try {
    f();
  } catch (const StoreError& e) {
    return e.what();
  }
  return "";
}

/// One text value of a query on a separate raw connection (what another program sees in the file).
std::string query(const std::filesystem::path& file, const char* sql) {
  sqlite3* db = nullptr;
  EXPECT_EQ(sqlite3_open_v2(file.c_str(), &db, SQLITE_OPEN_READWRITE, nullptr), SQLITE_OK);
  sqlite3_stmt* s = nullptr;
  EXPECT_EQ(sqlite3_prepare_v2(db, sql, -1, &s, nullptr), SQLITE_OK) << sqlite3_errmsg(db);
  std::string value;
  if (sqlite3_step(s) == SQLITE_ROW) value = reinterpret_cast<const char*>(sqlite3_column_text(s, 0));
  sqlite3_finalize(s);
  sqlite3_close(db);
  return value;
}

TEST(CampaignStore, CreatesThenOpensTheCampaignAndItsStudiesInInsertionOrder) {
  TempDir dir;
  const auto file = dir.path() / "nested" / "folders" / "campaign.sqlite";
  {
    CampaignStore store = CampaignStore::create(file, campaign_json());
    EXPECT_EQ(store.file(), file);
    for (const char* id : {"zeta", "alpha", "mid"}) store.add_study(id, spec(id));
    // An existing id changes nothing, not even its spec.
    store.add_study("alpha", spec("alpha", "GN_DIRECT_L"));
  }
  const CampaignStore store = CampaignStore::open(file);
  EXPECT_EQ(store.campaign(), campaign_json());
  const std::vector<StudyRecord> studies = store.studies();
  ASSERT_EQ(studies.size(), 3u);
  EXPECT_EQ(studies[0].id, "zeta");
  EXPECT_EQ(studies[1].id, "alpha");
  EXPECT_EQ(studies[2].id, "mid");
  EXPECT_EQ(studies[1].spec, spec("alpha"));
  for (const StudyRecord& s : studies) {
    EXPECT_EQ(s.status, StudyStatus::pending);
    EXPECT_EQ(s.evaluations, 0);
    EXPECT_FALSE(s.best_f.has_value());
    EXPECT_TRUE(s.best_x.empty());
  }
  ASSERT_TRUE(store.study("mid").has_value());
  EXPECT_EQ(store.study("mid")->spec, spec("mid"));
  EXPECT_FALSE(store.study("missing").has_value());
  EXPECT_EQ(query(file, "SELECT value FROM meta WHERE key = 'schema_version'"), "1");
}

TEST(CampaignStore, PointsAndValuesRoundTripBitForBit) {
  TempDir dir;
  const auto file = dir.path() / "campaign.sqlite";
  const double nan_payload = std::bit_cast<double>(std::uint64_t{0x7ff8'0000'dead'beefULL});
  const std::vector<double> x{0.1 + 0.2,
                              std::numeric_limits<double>::denorm_min(),
                              -0.0,
                              0.0,
                              3.0,
                              -std::numeric_limits<double>::infinity(),
                              std::numeric_limits<double>::max(),
                              std::numeric_limits<double>::lowest(),
                              1.0 / 3.0,
                              nan_payload};
  // f: values a REAL column would not keep (-0.0, integral values) beside the ordinary ones.
  const std::vector<double> fs{
      0.1 + 0.2, -0.0, std::numeric_limits<double>::denorm_min(), 1e6, std::numeric_limits<double>::infinity(),
      2.0 / 3.0};
  {
    CampaignStore store = CampaignStore::create(file, campaign_json());
    store.add_study("a", spec("a"));
    for (std::size_t i = 0; i < fs.size(); ++i) {
      StoredEvaluation e = evaluation("a", static_cast<std::int64_t>(i), fs[i]);
      e.x = x;
      e.finished_unix = 1.7e9 + 0.1;
      ASSERT_TRUE(store.record_evaluation(e));
    }
    StoredEvaluation empty = evaluation("a", 100);
    empty.x.clear();
    ASSERT_TRUE(store.record_evaluation(empty));
  }
  const CampaignStore store = CampaignStore::open(file);
  const std::vector<StoredEvaluation> got = store.evaluations("a");
  ASSERT_EQ(got.size(), fs.size() + 1);
  for (std::size_t i = 0; i < fs.size(); ++i) {
    EXPECT_EQ(got[i].id, static_cast<std::int64_t>(i));
    EXPECT_EQ(bits(got[i].x), bits(x));
    EXPECT_EQ(std::bit_cast<std::uint64_t>(got[i].f), std::bit_cast<std::uint64_t>(fs[i])) << i;
    EXPECT_EQ(got[i].worker, "worker-" + std::to_string(i % 3));
    EXPECT_EQ(got[i].attempt, static_cast<std::int64_t>(i % 2));
    EXPECT_EQ(got[i].seconds, 0.25 * static_cast<double>(i));
    EXPECT_EQ(got[i].finished_unix, 1.7e9 + 0.1);
  }
  EXPECT_TRUE(std::signbit(got[1].f));
  EXPECT_TRUE(got.back().x.empty());
  EXPECT_GT(got.back().finished_unix, 1.6e9);  // set by record_evaluation
}

TEST(CampaignStore, DuplicateReturnsFalseAndKeepsTheFirstRow) {
  TempDir dir;
  CampaignStore store = CampaignStore::create(dir.path() / "c.sqlite", campaign_json());
  store.add_study("a", spec("a"));
  StoredEvaluation first = evaluation("a", 7, 0.5);
  first.finished_unix = 123.0;
  ASSERT_TRUE(store.record_evaluation(first));
  StoredEvaluation second = evaluation("a", 7, 0.25, true);
  second.x = {9.0};
  second.worker = "other";
  EXPECT_FALSE(store.record_evaluation(second));
  const std::vector<StoredEvaluation> got = store.evaluations("a");
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0], first);
  // The same id in another study is no duplicate.
  store.add_study("b", spec("b"));
  EXPECT_TRUE(store.record_evaluation(evaluation("b", 7)));
  EXPECT_EQ(store.evaluation_count(), 2);
}

TEST(CampaignStore, UnknownStudiesAndBadValuesThrowNamingTheFile) {
  TempDir dir;
  const auto file = dir.path() / "c.sqlite";
  CampaignStore store = CampaignStore::create(file, campaign_json());
  store.add_study("a", spec("a"));
  std::string e = store_error([&] { store.record_evaluation(evaluation("nope", 0)); });
  EXPECT_THAT(e, HasSubstr(file.string()));
  EXPECT_THAT(e, HasSubstr("unknown study 'nope'"));
  EXPECT_THAT(store_error([&] { store.mark_running("nope"); }), HasSubstr("unknown study 'nope'"));
  StudyRecord r;
  r.id = "nope";
  r.status = StudyStatus::done;
  EXPECT_THAT(store_error([&] { store.finish_study(r); }), HasSubstr("unknown study 'nope'"));
  r.id = "a";
  r.status = static_cast<StudyStatus>(7);  // a status no text spells; 'finished' is refused by the text's parse
  EXPECT_THAT(store_error([&] { store.finish_study(r); }), HasSubstr("status 7"));
  e = store_error([&] { store.record_evaluation(evaluation("a", 0, std::nan(""))); });
  EXPECT_THAT(e, HasSubstr(file.string()));
  EXPECT_THAT(e, HasSubstr("NaN"));
  EXPECT_THAT(store_error([&] { store.record_evaluation(evaluation("a", -1)); }), HasSubstr("negative id"));
  EXPECT_EQ(store.evaluation_count(), 0);
  EXPECT_EQ(store.study("a")->status, StudyStatus::pending);
}

TEST(CampaignStore, CreateNeverOverwritesAnExistingFile) {
  TempDir dir;
  const auto file = dir.path() / "c.sqlite";
  { CampaignStore::create(file, campaign_json()).add_study("a", spec("a")); }
  EXPECT_THAT(store_error([&] {
                CampaignStore::create(file, {{"name", "other"}});
              }),
              HasSubstr(file.string() + ": already exists"));
  EXPECT_EQ(CampaignStore::open(file).studies().size(), 1u);

  const auto text = dir.write("notes.txt", "not a database\n");
  EXPECT_THAT(store_error([&] { CampaignStore::create(text, campaign_json()); }), HasSubstr("already exists"));
  EXPECT_EQ(read(text), "not a database\n");

  EXPECT_THAT(store_error([&] { CampaignStore::create("/proc/no/such/campaign.sqlite", campaign_json()); }),
              HasSubstr("/proc/no/such/campaign.sqlite"));
}

TEST(CampaignStore, OpenRefusesMissingAndForeignFilesNamingThemAndChangingNothing) {
  TempDir dir;
  const auto missing = dir.path() / "missing.sqlite";
  EXPECT_THAT(store_error([&] { CampaignStore::open(missing); }), HasSubstr(missing.string() + ": no such file"));
  EXPECT_FALSE(std::filesystem::exists(missing));

  const std::string junk = "name,value\n" + std::string(2000, 'x') + "\n";
  const auto text = dir.write("junk.sqlite", junk);
  EXPECT_THAT(store_error([&] { CampaignStore::open(text); }), HasSubstr(text.string() + ": not an SQLite database"));
  EXPECT_EQ(read(text), junk);

  const auto empty = dir.write("empty.sqlite", "");
  EXPECT_THAT(store_error([&] { CampaignStore::open(empty); }),
              HasSubstr(empty.string() + ": not a campaign database"));
  EXPECT_EQ(std::filesystem::file_size(empty), 0u);

  // Another SQLite database: tables, but not ours.
  const auto other = dir.path() / "other.sqlite";
  {
    sqlite3* db = nullptr;
    ASSERT_EQ(sqlite3_open(other.c_str(), &db), SQLITE_OK);
    ASSERT_EQ(sqlite3_exec(db, "CREATE TABLE meta (key TEXT, value TEXT); INSERT INTO meta VALUES ('x', 'y');", nullptr,
                           nullptr, nullptr),
              SQLITE_OK);
    sqlite3_close(db);
  }
  EXPECT_THAT(store_error([&] { CampaignStore::open(other); }),
              HasSubstr(other.string() + ": not a campaign database"));

  // Ours, of another schema version.
  const auto old = dir.path() / "old.sqlite";
  { CampaignStore::create(old, campaign_json()); }
  {
    sqlite3* db = nullptr;
    ASSERT_EQ(sqlite3_open(old.c_str(), &db), SQLITE_OK);
    ASSERT_EQ(sqlite3_exec(db, "UPDATE meta SET value = '99' WHERE key = 'schema_version'", nullptr, nullptr, nullptr),
              SQLITE_OK);
    sqlite3_close(db);
  }
  const std::string e = store_error([&] { CampaignStore::open(old); });
  EXPECT_THAT(e, HasSubstr(old.string()));
  EXPECT_THAT(e, HasSubstr("schema version '99', expected 1"));
}

TEST(CampaignStore, UsesTheWalJournal) {
  TempDir dir;
  const auto file = dir.path() / "c.sqlite";
  CampaignStore store = CampaignStore::create(file, campaign_json());
  store.add_study("a", spec("a"));
  ASSERT_TRUE(store.record_evaluation(evaluation("a", 0)));
  // The journal mode is a property of the file: another connection sees it.
  EXPECT_EQ(query(file, "PRAGMA journal_mode"), "wal");
  EXPECT_TRUE(std::filesystem::exists(file.string() + "-wal"));
  EXPECT_EQ(query(file, "PRAGMA application_id"), std::to_string(0x504D4143));
}

TEST(CampaignStore, FinishStudyRoundTrips) {
  TempDir dir;
  const auto file = dir.path() / "c.sqlite";
  StudyRecord done;
  done.id = "a";
  done.status = StudyStatus::done;
  done.evaluations = 300;
  done.failures = 4;
  done.best_f = 3.0321e-5;
  done.best_x = {1.0 / 3.0, -0.0, 285.25, std::numeric_limits<double>::denorm_min()};
  done.wall_time_s = 12.5;
  done.stop_reason = "max_evaluations";
  StudyRecord failed;
  failed.id = "b";
  failed.status = StudyStatus::failed;
  failed.evaluations = 2;
  failed.message = "worker pool: no worker answered within 30 s";
  {
    CampaignStore store = CampaignStore::create(file, campaign_json());
    store.add_study("a", spec("a"));
    store.add_study("b", spec("b"));
    store.add_study("c", spec("c"));
    store.mark_running("a");
    EXPECT_EQ(store.study("a")->status, StudyStatus::running);
    store.finish_study(done);
    store.finish_study(failed);
  }
  const CampaignStore store = CampaignStore::open(file);
  const StudyRecord a = *store.study("a");
  EXPECT_EQ(a.spec, spec("a"));
  EXPECT_EQ(a.status, StudyStatus::done);
  EXPECT_EQ(a.evaluations, 300);
  EXPECT_EQ(a.failures, 4);
  ASSERT_TRUE(a.best_f.has_value());
  EXPECT_EQ(*a.best_f, 3.0321e-5);
  EXPECT_EQ(bits(a.best_x), bits(done.best_x));
  EXPECT_EQ(a.wall_time_s, 12.5);
  EXPECT_EQ(a.stop_reason, "max_evaluations");
  EXPECT_EQ(a.message, "");
  const StudyRecord b = *store.study("b");
  EXPECT_EQ(b.status, StudyStatus::failed);
  EXPECT_FALSE(b.best_f.has_value());
  EXPECT_TRUE(b.best_x.empty());
  EXPECT_EQ(b.message, failed.message);
  EXPECT_EQ(store.study("c")->status, StudyStatus::pending);
}

TEST(CampaignStore, EveryStudyStatusRoundTripsThroughItsText) {
  const std::vector<std::pair<StudyStatus, std::string>> names{{StudyStatus::pending, "pending"},
                                                               {StudyStatus::running, "running"},
                                                               {StudyStatus::done, "done"},
                                                               {StudyStatus::failed, "failed"}};
  for (const auto& [status, name] : names) {
    EXPECT_EQ(to_string(status), name);
    EXPECT_EQ(study_status_from_string(name), status) << name;
  }
  for (const char* bad : {"finished", "", "Done", "done ", "?"}) {
    try {
      study_status_from_string(bad);
      ADD_FAILURE() << "'" << bad << "' was accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_EQ(std::string(e.what()),
                "study status: expected pending | running | done | failed, got '" + std::string(bad) + "'");
    }
  }
}

// The file keeps the text of schema version 1, so that campaigns stored before the statuses were an enum resume.
TEST(CampaignStore, StoresEachStatusAsTheTextOfSchemaVersion1) {
  TempDir dir;
  const auto file = dir.path() / "c.sqlite";
  CampaignStore store = CampaignStore::create(file, campaign_json());
  store.add_study("a", spec("a"));
  EXPECT_EQ(query(file, "SELECT status FROM studies WHERE id = 'a'"), "pending");
  store.mark_running("a");
  EXPECT_EQ(query(file, "SELECT status FROM studies WHERE id = 'a'"), "running");
  StudyRecord r;
  r.id = "a";
  for (const auto& [status, name] : {std::pair{StudyStatus::done, "done"}, std::pair{StudyStatus::failed, "failed"},
                                     std::pair{StudyStatus::pending, "pending"}}) {
    r.status = status;
    store.finish_study(r);
    EXPECT_EQ(query(file, "SELECT status FROM studies WHERE id = 'a'"), name);
  }
  // A file another program wrote, with each text by hand, reads back as the statuses they spell.
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open_v2(file.c_str(), &db, SQLITE_OPEN_READWRITE, nullptr), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(db,
                         "INSERT INTO studies (id, spec, status) VALUES ('b', '{}', 'done'), ('c', '{}', 'running'), "
                         "('d', '{}', 'failed')",
                         nullptr, nullptr, nullptr),
            SQLITE_OK)
      << sqlite3_errmsg(db);
  sqlite3_close(db);
  EXPECT_EQ(store.study("b")->status, StudyStatus::done);
  EXPECT_EQ(store.study("c")->status, StudyStatus::running);
  EXPECT_EQ(store.study("d")->status, StudyStatus::failed);
}

TEST(CampaignStore, AStatusTextItDoesNotKnowIsAnErrorNamingTheFileAndTheStudy) {
  TempDir dir;
  const auto file = dir.path() / "c.sqlite";
  CampaignStore store = CampaignStore::create(file, campaign_json());
  store.add_study("a", spec("a"));
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open_v2(file.c_str(), &db, SQLITE_OPEN_READWRITE, nullptr), SQLITE_OK);
  // The schema's CHECK refuses it; a file edited without it is what this guards against.
  ASSERT_EQ(sqlite3_exec(db, "PRAGMA ignore_check_constraints = ON; UPDATE studies SET status = 'finished'", nullptr,
                         nullptr, nullptr),
            SQLITE_OK)
      << sqlite3_errmsg(db);
  sqlite3_close(db);
  const std::string e = store_error([&] { (void)store.study("a"); });
  EXPECT_THAT(e, HasSubstr(file.string()));
  EXPECT_THAT(e, HasSubstr("study 'a'"));
  EXPECT_THAT(e, HasSubstr("status: expected pending | running | done | failed, got 'finished'"));
}

TEST(CampaignStore, CountsFailuresAndTheBestSuccessfulEvaluation) {
  TempDir dir;
  CampaignStore store = CampaignStore::create(dir.path() / "c.sqlite", campaign_json());
  store.add_study("a", spec("a"));
  store.add_study("b", spec("b"));
  EXPECT_FALSE(store.best_evaluation("a").has_value());
  // A failed evaluation's penalty never counts as the best, even when it is the lowest value.
  ASSERT_TRUE(store.record_evaluation(evaluation("a", 0, 1e-9, true)));
  EXPECT_FALSE(store.best_evaluation("a").has_value());
  for (const auto& [id, f] : std::vector<std::pair<int, double>>{{3, 2e-4}, {1, 5e-4}, {2, 2e-4}, {4, 1e6}}) {
    ASSERT_TRUE(store.record_evaluation(evaluation("a", id, f, id == 4)));
  }
  ASSERT_TRUE(store.record_evaluation(evaluation("b", 0, 1e-12)));
  EXPECT_EQ(store.evaluation_count("a"), 5);
  EXPECT_EQ(store.failure_count("a"), 2);
  EXPECT_EQ(store.evaluation_count("missing"), 0);
  EXPECT_EQ(store.evaluation_count(), 6);
  const auto best = store.best_evaluation("a");
  ASSERT_TRUE(best.has_value());
  EXPECT_EQ(best->id, 2);  // the lowest id of the two equal values
  EXPECT_EQ(best->f, 2e-4);
  const std::vector<StoredEvaluation> all = store.evaluations("a");
  ASSERT_EQ(all.size(), 5u);
  for (std::size_t i = 0; i < all.size(); ++i) EXPECT_EQ(all[i].id, static_cast<std::int64_t>(i));
  EXPECT_TRUE(store.evaluations("missing").empty());
}

TEST(CampaignStore, MovesKeepTheConnection) {
  TempDir dir;
  CampaignStore a = CampaignStore::create(dir.path() / "a.sqlite", campaign_json());
  CampaignStore b = CampaignStore::create(dir.path() / "b.sqlite", campaign_json());
  a.add_study("s", spec("s"));
  b = std::move(a);
  EXPECT_EQ(b.file(), dir.path() / "a.sqlite");
  EXPECT_TRUE(b.record_evaluation(evaluation("s", 0)));
  CampaignStore c(std::move(b));
  EXPECT_EQ(c.evaluation_count("s"), 1);
}

// A child process records N evaluations and ends with _exit, never closing the store (no checkpoint, the WAL file
// left as it is): every evaluation is in the file for the next process.
TEST(CampaignStore, EveryRecordedEvaluationSurvivesAWriterThatNeverClosesTheStore) {
  TempDir dir;
  const auto file = dir.path() / "c.sqlite";
  { CampaignStore::create(file, campaign_json()).add_study("a", spec("a")); }
  constexpr int kCount = 200;
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    try {
      auto* store = new CampaignStore(CampaignStore::open(file));  // never destroyed
      for (int i = 0; i < kCount; ++i) {
        if (!store->record_evaluation(evaluation("a", i, 1.0 / (i + 1)))) ::_exit(3);
      }
    } catch (...) {
      ::_exit(2);
    }
    ::_exit(0);
  }
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFEXITED(status));
  ASSERT_EQ(WEXITSTATUS(status), 0);
  const CampaignStore store = CampaignStore::open(file);
  const std::vector<StoredEvaluation> got = store.evaluations("a");
  ASSERT_EQ(got.size(), static_cast<std::size_t>(kCount));
  for (int i = 0; i < kCount; ++i) {
    EXPECT_EQ(got[static_cast<std::size_t>(i)], [&] {
      StoredEvaluation e = evaluation("a", i, 1.0 / (i + 1));
      e.finished_unix = got[static_cast<std::size_t>(i)].finished_unix;
      return e;
    }());
  }
}

// kill -9 at an arbitrary moment: the child reports each evaluation on a pipe once record_evaluation returned; the
// parent kills it mid-stream. Every reported evaluation is stored, the stored ones are 0..n-1 without a gap, and the
// file is intact.
TEST(CampaignStore, EveryReturnedEvaluationSurvivesKillMinus9) {
  TempDir dir;
  const auto file = dir.path() / "c.sqlite";
  { CampaignStore::create(file, campaign_json()).add_study("a", spec("a")); }
  int fds[2];
  ASSERT_EQ(::pipe(fds), 0);
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    ::close(fds[0]);
    try {
      CampaignStore store = CampaignStore::open(file);
      for (std::int64_t i = 0;; ++i) {
        store.record_evaluation(evaluation("a", i));
        if (::write(fds[1], &i, sizeof i) != static_cast<ssize_t>(sizeof i)) ::_exit(2);
      }
    } catch (...) {
      ::_exit(2);
    }
  }
  ::close(fds[1]);
  std::int64_t acknowledged = -1;
  std::int64_t id = 0;
  while (acknowledged < 300 && ::read(fds[0], &id, sizeof id) == static_cast<ssize_t>(sizeof id)) acknowledged = id;
  ::kill(child, SIGKILL);
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  ::close(fds[0]);
  ASSERT_TRUE(WIFSIGNALED(status));
  ASSERT_GE(acknowledged, 300);

  const CampaignStore store = CampaignStore::open(file);
  const std::vector<StoredEvaluation> got = store.evaluations("a");
  ASSERT_GT(static_cast<std::int64_t>(got.size()), acknowledged);
  for (std::size_t i = 0; i < got.size(); ++i) {
    ASSERT_EQ(got[i].id, static_cast<std::int64_t>(i));
    ASSERT_EQ(got[i].x, evaluation("a", got[i].id).x);
  }
  EXPECT_EQ(query(file, "PRAGMA integrity_check"), "ok");
}

// Four threads record into one store at once, their id ranges overlapping: every (study, id) is stored exactly once,
// exactly one record_evaluation returns true for it, and a reader on its own connection never fails a writer.
TEST(CampaignStore, ConcurrentWritersStoreEveryRowExactlyOnce) {
  TempDir dir;
  const auto file = dir.path() / "c.sqlite";
  CampaignStore store = CampaignStore::create(file, campaign_json());
  store.add_study("shared", spec("shared"));
  for (int t = 0; t < 4; ++t) store.add_study("own" + std::to_string(t), spec("own"));
  constexpr int kPerThread = 150;
  std::atomic<int> inserted{0};
  std::atomic<bool> writing{true};
  std::atomic<int> reads{0};
  std::vector<std::string> errors(5);
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back([&, t] {
      try {
        for (int i = 0; i < kPerThread; ++i) {
          // Every thread offers every id of the shared study (starting at different places) and its own ones.
          const int shared_id = (i + t * 37) % kPerThread;
          if (store.record_evaluation(evaluation("shared", shared_id, shared_id))) ++inserted;
          if (store.record_evaluation(evaluation("own" + std::to_string(t), i))) ++inserted;
        }
      } catch (const std::exception& e) {
        errors[static_cast<std::size_t>(t)] = e.what();
      }
    });
  }
  threads.emplace_back([&] {
    try {
      const CampaignStore reader = CampaignStore::open(file);
      while (writing) {
        (void)reader.evaluation_count();
        (void)reader.evaluations("shared");
        ++reads;
      }
    } catch (const std::exception& e) {
      errors[4] = e.what();
    }
  });
  for (int t = 0; t < 4; ++t) threads[static_cast<std::size_t>(t)].join();
  writing = false;
  threads.back().join();
  for (const std::string& e : errors) EXPECT_EQ(e, "");
  EXPECT_GT(reads.load(), 0);
  EXPECT_EQ(inserted.load(), kPerThread + 4 * kPerThread);
  EXPECT_EQ(store.evaluation_count(), kPerThread + 4 * kPerThread);
  const std::vector<StoredEvaluation> shared = store.evaluations("shared");
  ASSERT_EQ(shared.size(), static_cast<std::size_t>(kPerThread));
  for (int i = 0; i < kPerThread; ++i) {
    EXPECT_EQ(shared[static_cast<std::size_t>(i)].id, i);
    EXPECT_EQ(shared[static_cast<std::size_t>(i)].f, static_cast<double>(i));
  }
  for (int t = 0; t < 4; ++t) EXPECT_EQ(store.evaluation_count("own" + std::to_string(t)), kPerThread);
  EXPECT_EQ(query(file, "SELECT count(*) FROM (SELECT DISTINCT study, id FROM evaluations)"),
            std::to_string(5 * kPerThread));
}

}  // namespace
}  // namespace pma::optimizer
