// Where the monitor's files of a run go: recorded in a staging folder, placed into OUT/<run>/ only when the run ran
// to its end, else kept whole in OUT/<run>.failed-<time>-<pid>/, never touching an earlier run's files.
#include "monitor/node/run_files.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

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

}  // namespace
}  // namespace pma
