// End-to-end tests of the `pma simulate` program: outputs, exit codes, and that bad input loses nothing.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>
#include <nlohmann/json.hpp>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

struct Result {
  int code;
  std::string out, err;
};

class PmaCli : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() / ("pma_cli_" + std::string(info->name()) + "_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  fs::path write(const std::string& name, const std::string& text) {
    std::ofstream(dir_ / name) << text;
    return dir_ / name;
  }

  static std::string slurp(const fs::path& p) {
    std::ifstream in(p);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  }

  // Every run is bounded by `timeout`, so a hang fails the test instead of stalling CI.
  Result pma(const std::string& args, const std::string& env = "") {
    const std::string cmd = "timeout 120 env " + env + " " + std::string(PMA_BINARY) + " " + args + " > " +
                            (dir_ / "stdout").string() + " 2> " + (dir_ / "stderr").string();
    const int status = std::system(cmd.c_str());
    return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, slurp(dir_ / "stdout"), slurp(dir_ / "stderr")};
  }

  fs::path dir_;
};

TEST_F(PmaCli, SimulateWritesCsvSummaryAndPlots) {
  const auto scenario = write("s.yaml", "name: sanity\n");
  const Result r = pma("simulate " + scenario.string() + " --out " + (dir_ / "out").string());
  ASSERT_EQ(r.code, 0) << r.err;
  const fs::path run = dir_ / "out" / "sanity";
  for (const char* f : {"trajectory.csv", "summary.json", "time.png", "phase.png"}) {
    EXPECT_TRUE(fs::is_regular_file(run / f)) << f;
    EXPECT_GT(fs::file_size(run / f), 0u) << f;
  }
  std::ifstream csv(run / "trajectory.csv");
  std::string header;
  std::getline(csv, header);
  EXPECT_EQ(header, "k,t,xi_0,xi_1,ref_0,ref_1,u_0,u_1,d_0,d_1");
  std::size_t rows = 0;
  for (std::string line; std::getline(csv, line);) ++rows;
  EXPECT_EQ(rows, 301u);
  const auto summary = nlohmann::json::parse(slurp(run / "summary.json"));
  EXPECT_EQ(summary["status"], "ok");
  EXPECT_NEAR(summary["metrics"]["ise"].get<double>(), 3.1e-4, 0.05e-4);  // docs/math.md §2 sanity figure
  EXPECT_EQ(summary["config"]["controller"]["k_alpha"], 100.0);           // the resolved config, defaults included
  EXPECT_THAT(r.out, HasSubstr("sanity"));
  // no staging folder is left behind
  for (const auto& e : fs::directory_iterator(dir_ / "out")) EXPECT_EQ(e.path().filename().string()[0] != '.', true);
}

TEST_F(PmaCli, SetOverridesAreApplied) {
  const auto scenario = write("s.yaml", "name: open\n");
  const Result r = pma("simulate " + scenario.string() + " --no-plots --out " + (dir_ / "out").string() +
                       " --set controller.type=open_loop");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto summary = nlohmann::json::parse(slurp(dir_ / "out" / "open" / "summary.json"));
  EXPECT_NEAR(summary["metrics"]["ise"].get<double>(), 0.725, 5e-4);
  EXPECT_FALSE(fs::exists(dir_ / "out" / "open" / "time.png"));
}

TEST_F(PmaCli, BadConfigNamesFileAndKeyAndWritesNothing) {
  const auto good = write("a_good.yaml", "name: good\n");
  const auto bad = write("b_bad.yaml", "name: bad\ncontroller:\n  type: pma\n  kp: [1, 2]\n");
  const Result r = pma("simulate " + good.string() + " " + bad.string() + " --out " + (dir_ / "out").string());
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.err, HasSubstr("b_bad.yaml:4: controller.kp: expected a number, got a list of 2"));
  EXPECT_FALSE(fs::exists(dir_ / "out"));  // not even the good scenario's output: everything is validated first
}

TEST_F(PmaCli, FailedRunKeepsThePreviousOutputIntact) {
  const auto scenario = write("s.yaml", "name: keep\n");
  ASSERT_EQ(pma("simulate " + scenario.string() + " --out " + (dir_ / "out").string()).code, 0);
  const std::string before = slurp(dir_ / "out" / "keep" / "summary.json");
  // gnuplot cannot be found: the run fails after the CSV was staged, and nothing of it reaches the destination
  const Result r = pma("simulate " + scenario.string() + " --set controller.kp=2 --out " + (dir_ / "out").string(),
                       "PATH=/nonexistent");
  EXPECT_EQ(r.code, 1);
  EXPECT_THAT(r.err, HasSubstr("gnuplot"));
  EXPECT_EQ(slurp(dir_ / "out" / "keep" / "summary.json"), before);
  std::size_t entries = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir_ / "out")) ++entries;
  EXPECT_EQ(entries, 1u);  // the staging folder was removed
}

TEST_F(PmaCli, MissingScenarioFileAndHelp) {
  EXPECT_NE(pma("simulate " + (dir_ / "none.yaml").string()).code, 0);
  const Result help = pma("--help");
  EXPECT_EQ(help.code, 0);
  EXPECT_THAT(help.out, HasSubstr("simulate"));
  const Result sim_help = pma("simulate --help");
  EXPECT_THAT(sim_help.out, HasSubstr("--set"));
  EXPECT_NE(pma("simulate").code, 0);  // nothing to run
}

TEST_F(PmaCli, AllRunsEveryShippedScenario) {
  const Result r = pma(std::string("simulate --all --no-plots -q --scenario-dir ") + PMA_SOURCE_DIR +
                       "/scenarios --out " + (dir_ / "out").string());
  ASSERT_EQ(r.code, 0) << r.err;
  std::size_t shipped = 0;
  for (const auto& e : fs::directory_iterator(fs::path(PMA_SOURCE_DIR) / "scenarios")) {
    if (e.path().extension() == ".yaml") ++shipped;
  }
  EXPECT_EQ(shipped, 8u);
  for (const char* name : {"01_open_loop", "02_clf", "07_disturbance_log"}) {
    EXPECT_TRUE(fs::exists(dir_ / "out" / name / "summary.json")) << name;
    EXPECT_THAT(r.out, HasSubstr(name));
  }
}

}  // namespace
