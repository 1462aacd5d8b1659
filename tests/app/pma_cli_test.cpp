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
#include <utility>
#include <vector>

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

  /// A path as one word of a shell command line, whatever it holds.
  static std::string quoted(const fs::path& p) {
    std::string out = "'";
    for (const char c : p.string()) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
    return out + "'";
  }

  static std::string slurp(const fs::path& p) {
    std::ifstream in(p);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  }

  // Every run is bounded by `timeout`, so a hang fails the test instead of stalling CI. `cwd`: the folder it runs in.
  Result pma(const std::string& args, const std::string& env = "", const fs::path& cwd = {}) {
    const std::string cmd = (cwd.empty() ? std::string() : "cd " + quoted(cwd) + " && ") + "timeout 120 env " + env +
                            " " + std::string(PMA_BINARY) + " " + args + " > " + (dir_ / "stdout").string() + " 2> " +
                            (dir_ / "stderr").string();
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

// A command-line error, like a bad file, is one line on stderr and exit status 2.
TEST_F(PmaCli, CommandLineErrorsAreOneLineWithExitStatus2) {
  const auto scenario = write("s.yaml", "name: s\n");
  const std::vector<std::pair<std::string, std::string>> cases{
      {"run --time-scale 0", "error: --time-scale: expected a number > 0, got '0'\n"},
      {"run --deadline 1e-3", "error: --deadline: expected a number in [0.01, 1], got '1e-3'\n"},
      {"worker --capacity 17", "error: --capacity: expected an integer in [1, 16], got '17'\n"},
      {"worker --cpu -1", "error: --cpu: expected an integer >= 0, got '-1'\n"},
      {"plant --domain 233", "error: --domain: expected an integer in [0, 232], got '233'\n"},
      {"simulate " + (dir_ / "none.yaml").string(),
       "error: scenario: File does not exist: " + (dir_ / "none.yaml").string() + "\n"},
      {"simulate " + scenario.string() + " --no-such-option",
       "error: The following argument was not expected: "
       "--no-such-option\n"},
      {"", "error: A subcommand is required\n"},
  };
  for (const auto& [args, message] : cases) {
    const Result r = pma(args);
    EXPECT_EQ(r.code, 2) << args;
    EXPECT_EQ(r.err, message) << args;
  }
  EXPECT_EQ(pma("--version").code, 0);
}

TEST_F(PmaCli, AnOutputFolderThatIsAFileIsOneLineAndExitStatus2) {
  const auto scenario = write("s.yaml", "name: s\n");
  const auto file = write("taken", "");
  const std::string is_a_file = "error: --out: expected a folder, got '" + file.string() + "', which is a file\n";
  for (const std::string& command : {"simulate " + scenario.string() + " --no-plots", "optimize " + scenario.string(),
                                     std::string("monitor --domain 3"), "campaign report " + file.string(),
                                     "run " + scenario.string() + " --domain 3"}) {
    const Result r = pma(command + " --out " + file.string());
    EXPECT_EQ(r.code, 2) << command;
    EXPECT_EQ(r.err, is_a_file) << command;
  }
  const Result below = pma("simulate " + scenario.string() + " --out " + (file / "x").string());
  EXPECT_EQ(below.code, 2);
  EXPECT_EQ(below.err, "error: --out: expected a folder, got '" + (file / "x").string() + "', below '" + file.string() +
                           "', which is a file\n");
  // The default folder `out` is checked too.
  fs::create_directories(dir_ / "cwd");
  std::ofstream(dir_ / "cwd" / "out") << "a file";
  const Result by_default = pma("simulate " + scenario.string(), "", dir_ / "cwd");
  EXPECT_EQ(by_default.code, 2);
  EXPECT_EQ(by_default.err, "error: --out: expected a folder, got 'out', which is a file\n");
}

// The plots are drawn by gnuplot started without a shell: a folder name is never a command line.
TEST_F(PmaCli, PlotsInAFolderWithAnApostropheASpaceAndADollarSign) {
  const auto scenario = write("s.yaml", "name: sanity\n");
  const fs::path out = dir_ / "it's a $HOME dir";
  const Result r = pma("simulate " + scenario.string() + " -q --out " + quoted(out));
  ASSERT_EQ(r.code, 0) << r.err;
  for (const char* png : {"time.png", "phase.png"}) {
    ASSERT_TRUE(fs::is_regular_file(out / "sanity" / png)) << png;
    EXPECT_GT(fs::file_size(out / "sanity" / png), 1000u) << png;
  }
}

}  // namespace
