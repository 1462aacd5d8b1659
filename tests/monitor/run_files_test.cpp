// Where the monitor's files of a run go: recorded in a staging folder, placed into OUT/<run>/ only when the run ran
// to its end, else kept whole in OUT/<run>.failed-<time>-<pid>/, never touching an earlier run's files.
#include "monitor/node/run_files.hpp"

#include <gtest/gtest.h>
#include <unistd.h>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "scenario/scenario.hpp"

namespace pma {
namespace {

namespace fs = std::filesystem;

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

void write(const fs::path& p, const std::string& text) {
  fs::create_directories(p.parent_path());
  std::ofstream(p, std::ios::binary) << text;
}

class RunFilesTest : public ::testing::Test {
 protected:
  void SetUp() override {
    out = fs::temp_directory_path() / ("pma_run_files_" + std::to_string(::getpid()));
    fs::remove_all(out);
    fs::create_directories(out);
    // A good earlier run of the same id, with `pma run`'s logs.
    for (const char* f : {"trajectory.csv", "summary.json", "time.png", "phase.png"}) write(out / "r1" / f, "old");
    write(out / "r1" / "logs" / "plant.log", "old log");
  }
  void TearDown() override { fs::remove_all(out); }

  /// A recording by process `pid` with the given files.
  fs::path recording(pid_t pid, std::vector<std::string> files) {
    const fs::path dir = recording_dir(out, "r1", pid);
    for (const auto& f : files) write(dir / f, "new " + f);
    return dir;
  }

  void expect_earlier_run_untouched() {
    for (const char* f : {"trajectory.csv", "summary.json", "time.png", "phase.png"}) {
      EXPECT_EQ(slurp(out / "r1" / f), "old") << f;
    }
    EXPECT_EQ(slurp(out / "r1" / "logs" / "plant.log"), "old log");
  }

  fs::path out;
};

TEST_F(RunFilesTest, RecordingFolderIsHiddenBesideTheDestinationAndNamesItsProcess) {
  EXPECT_EQ(recording_dir(out, "r1", 4242), out / ".r1.recording-4242");
}

TEST_F(RunFilesTest, OnlyARunThatRanToItsEndReplacesTheRecord) {
  EXPECT_TRUE(completes_record(runtime::RunStatus::ok));
  EXPECT_TRUE(completes_record(runtime::RunStatus::diverged));
  for (const auto s : {runtime::RunStatus::failed, runtime::RunStatus::stopped, runtime::RunStatus::aborted,
                       runtime::RunStatus::interrupted}) {
    EXPECT_FALSE(completes_record(s)) << runtime::to_string(s);
  }
}

TEST_F(RunFilesTest, CompleteRecordReplacesTheEarlierRunsFilesAndRemovesThoseItLacks) {
  const fs::path rec = recording(4242, {"trajectory.csv", "summary.json", "time.png"});  // d = 1: no phase plot
  EXPECT_EQ(place_record(rec, "r1", true), out / "r1");
  EXPECT_FALSE(fs::exists(rec));
  EXPECT_EQ(slurp(out / "r1" / "trajectory.csv"), "new trajectory.csv");
  EXPECT_EQ(slurp(out / "r1" / "summary.json"), "new summary.json");
  EXPECT_EQ(slurp(out / "r1" / "time.png"), "new time.png");
  EXPECT_FALSE(fs::exists(out / "r1" / "phase.png"));              // the earlier run's, of another trajectory
  EXPECT_EQ(slurp(out / "r1" / "logs" / "plant.log"), "old log");  // not a run file: `pma run` replaces it
}

TEST_F(RunFilesTest, FailedRecordIsKeptWholeBesideAndTheEarlierRunIsUntouched) {
  const fs::path rec = recording(4242, {"trajectory.csv", "summary.json"});
  const fs::path failed = place_record(rec, "r1", false);
  EXPECT_FALSE(fs::exists(rec));
  EXPECT_EQ(failed.parent_path(), out);
  EXPECT_TRUE(std::regex_match(failed.filename().string(), std::regex(R"(r1\.failed-\d{8}T\d{6}Z-4242)")))
      << failed.filename();
  EXPECT_EQ(slurp(failed / "trajectory.csv"), "new trajectory.csv");
  EXPECT_EQ(slurp(failed / "summary.json"), "new summary.json");
  expect_earlier_run_untouched();
  EXPECT_EQ(failed_record_of(out, "r1", 4242), failed);
}

TEST_F(RunFilesTest, FailedRecordsOfOneProcessNeverOverwriteEachOtherAndTheNewestIsFound) {
  const fs::path first = place_record(recording(4242, {"trajectory.csv"}), "r1", false);
  write(first / "marker", "first");
  const fs::path second = place_record(recording(4242, {"trajectory.csv"}), "r1", false);
  EXPECT_NE(first, second);
  EXPECT_EQ(slurp(first / "marker"), "first");
  EXPECT_EQ(failed_record_of(out, "r1", 4242), second);
  EXPECT_EQ(failed_record_of(out, "r1", 424), std::nullopt);  // another process (a pid that is a prefix)
  EXPECT_EQ(failed_record_of(out, "r", 4242), std::nullopt);  // another run
  const fs::path mine = new_failed_dir(out, "r1", 99);
  EXPECT_TRUE(fs::is_directory(mine));
  EXPECT_TRUE(fs::is_empty(mine));
  EXPECT_EQ(failed_record_of(out, "r1", 99), mine);
  expect_earlier_run_untouched();
}

TEST_F(RunFilesTest, TrajectoryFileWritesIntoTheRecordingAndLeavesTheEarlierRun) {
  // A recording left by an earlier process with this pid is kept, not overwritten.
  write(recording_dir(out, "r1", ::getpid()) / "trajectory.csv", "left over");
  {
    TrajectoryFile csv(out / "r1", 2, 0.01);
    EXPECT_EQ(csv.path(), recording_dir(out, "r1", ::getpid()) / "trajectory.csv");
    EXPECT_TRUE(csv.close());
  }
  EXPECT_EQ(slurp(recording_dir(out, "r1", ::getpid()) / "trajectory.csv").substr(0, 4), "k,t,");
  const auto kept = failed_record_of(out, "r1", ::getpid());
  ASSERT_TRUE(kept.has_value());
  EXPECT_EQ(slurp(*kept / "trajectory.csv"), "left over");
  expect_earlier_run_untouched();
}

// An ok run whose monitor lost samples: its record says incomplete everywhere it is read, and it never replaces
// the earlier whole record of its id.
TEST_F(RunFilesTest, AnIncompleteRecordSaysSoAndNeverReplacesAWholeOne) {
  FinishedRun run;
  run.id = "r1";
  run.scenario = std::make_shared<const Scenario>(load_scenario_text("name: r1\nt_final: 0.05\n", "r1"));
  run.dir = recording(4242, {"trajectory.csv"});
  run.plant.run_id("r1");
  run.plant.status(msg::RUN_OK);
  run.plant.steps(5);
  run.rows = 3;
  run.last_row = 5;
  run.missing_rows = {1, 2, 3};
  EXPECT_FALSE(run.record_complete());
  write_run_summary(run);
  const nlohmann::json summary = nlohmann::json::parse(slurp(run.dir / "summary.json"));
  EXPECT_EQ(summary["status"], "ok");
  EXPECT_EQ(summary["monitor"]["record"], "incomplete");
  EXPECT_EQ(summary["monitor"]["missing_rows"], 3);
  EXPECT_EQ(summary["monitor"]["missing_row_steps"], "1..3");
  ASSERT_TRUE(append_runs_csv(out / "runs.csv", run));
  const std::string csv = slurp(out / "runs.csv");
  EXPECT_EQ(csv.substr(0, csv.find('\n')).substr(csv.find('\n') - 7), ",record");
  EXPECT_EQ(csv.substr(csv.size() - 12), ",incomplete\n");
  ResultsTable table;
  const std::string text = table.next(run);
  EXPECT_NE(text.find("\nr1                           ok*"), std::string::npos) << text;
  const fs::path placed = place_run_files(run);
  EXPECT_NE(placed, out / "r1");
  EXPECT_TRUE(fs::exists(placed / "summary.json"));
  expect_earlier_run_untouched();
  // The same run whole goes to OUT/r1.
  run.missing_rows.clear();
  run.dir = recording(4243, {"trajectory.csv"});
  write_run_summary(run);
  EXPECT_EQ(nlohmann::json::parse(slurp(run.dir / "summary.json"))["monitor"]["record"], "complete");
  EXPECT_EQ(place_run_files(run), out / "r1");
}

TEST(DescribeSteps, GivesRangesAndStopsAfterFive) {
  EXPECT_EQ(describe_steps({}), "");
  EXPECT_EQ(describe_steps({3}), "3");
  EXPECT_EQ(describe_steps({3, 7, 8, 9, 12}), "3, 7..9, 12");
  EXPECT_EQ(describe_steps({1, 3, 5, 7, 9, 11, 13}), "1, 3, 5, 7, 9, ...");
}

}  // namespace
}  // namespace pma
