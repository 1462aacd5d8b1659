// `pma optimize` end to end, in-process: the command registered on a CLI::App as app/main.cpp does, so that the
// errors main turns into exit code 2 (ConfigError) can be checked by type, message and the absence of output.
#include "app/optimize_command.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "config/config_error.hpp"
#include "tests/support/test_files.hpp"

namespace pma {
namespace {

using testing_support::TempDir;

void run(std::vector<std::string> args) {
  CLI::App app{"pma"};
  app.require_subcommand(1);
  add_optimize_command(app);
  args.insert(args.begin(), "optimize");
  std::reverse(args.begin(), args.end());  // CLI11 takes the arguments in reverse order
  app.parse(args);
}

std::string config_error(const std::vector<std::string>& args) {
  try {
    run(args);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "no ConfigError";
}

std::string read(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::size_t lines(const std::filesystem::path& p) {
  const std::string text = read(p);
  return static_cast<std::size_t>(std::count(text.begin(), text.end(), '\n'));
}

const std::string kScenario = "scenarios/03_pma_reference_1.yaml";

TEST(OptimizeCommand, WritesHistoryBestAndTheBestRun) {
  TempDir dir;
  const std::string out = (dir.path() / "out").string();
  run({kScenario, "--max-evals", "80", "--seed", "3", "--out", out, "--no-plots", "--quiet"});
  const auto dest = dir.path() / "out" / "03_pma_reference_1_opt";
  ASSERT_TRUE(std::filesystem::is_directory(dest));
  EXPECT_EQ(read(dest / "history.csv").substr(0, 40), "id,kp,ki,k_alpha,k_beta,ise,failed,best\n");
  EXPECT_EQ(lines(dest / "history.csv"), 81u);

  const auto best = nlohmann::json::parse(read(dest / "best.json"));
  EXPECT_EQ(best["scenario"], "03_pma_reference_1");
  EXPECT_EQ(best["algorithm"], "multistart_bfo");
  EXPECT_EQ(best["seed"], 3);
  EXPECT_EQ(best["evaluations"], 80);
  EXPECT_EQ(best["stop_reason"], "max_evaluations");
  EXPECT_TRUE(best["best"].contains("k_alpha"));
  EXPECT_NEAR(best["start"]["ise"].get<double>(), 3.1028e-4, 1e-7);
  EXPECT_LT(best["ise"].get<double>(), best["start"]["ise"].get<double>());
  EXPECT_GT(best["improvement"].get<double>(), 1.0);
  EXPECT_EQ(best["config"]["max_evaluations"], 80);
  EXPECT_EQ(best["config"]["parameters"].size(), 4u);
  EXPECT_TRUE(best.contains("wall_time_s"));
  EXPECT_TRUE(best.contains("failures"));

  // best/ is a normal simulate output of the best gains, whose ISE is the best one.
  const auto summary = nlohmann::json::parse(read(dest / "best" / "summary.json"));
  EXPECT_EQ(summary["status"], "ok");
  EXPECT_EQ(summary["metrics"]["ise"].get<double>(), best["ise"].get<double>());
  EXPECT_EQ(summary["config"]["controller"]["kp"].get<double>(), best["best"]["kp"].get<double>());
  EXPECT_EQ(lines(dest / "best" / "trajectory.csv"), 302u);  // header + k = 0..300
}

TEST(OptimizeCommand, PlotsAndReplacesAnEarlierRun) {
  if (std::system("gnuplot --version > /dev/null 2>&1") != 0) GTEST_SKIP() << "gnuplot is not installed";
  TempDir dir;
  const std::string out = (dir.path() / "out").string();
  run({kScenario, "--max-evals", "30", "--out", out, "--quiet", "--param", "k_alpha:10:1000:log"});
  const auto dest = dir.path() / "out" / "03_pma_reference_1_opt";
  for (const char* f : {"convergence.png", "best/time.png", "best/phase.png"}) {
    EXPECT_GT(std::filesystem::file_size(dest / f), 1000u) << f;
  }
  // Again, with other options: every file is the new one, nothing is left of the staging.
  run({kScenario, "--max-evals", "20", "--algorithm", "LN_BOBYQA", "--out", out, "--quiet", "--param", "kp:0.1:10:log",
       "--param", "ki:1:100:log"});
  const auto best = nlohmann::json::parse(read(dest / "best.json"));
  EXPECT_EQ(best["algorithm"], "LN_BOBYQA");
  EXPECT_EQ(lines(dest / "history.csv"), 21u);
  EXPECT_EQ(read(dest / "history.csv").substr(0, 25), "id,kp,ki,ise,failed,best\n");
  std::size_t entries = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir.path() / "out")) {
    (void)e;
    ++entries;
  }
  EXPECT_EQ(entries, 1u);
}

TEST(OptimizeCommand, ConfigFileAndCommandLine) {
  TempDir dir;
  const auto config = dir.write("opt.yaml", R"(optimizer:
  algorithm: bfo
  max_evaluations: 25
  seed: 5
  parameters:
    - {name: ki, min: 1, max: 100, log: true}
)");
  const std::string out = (dir.path() / "out").string();
  // The command line wins over the file.
  run({kScenario, "--config", config.string(), "--max-evals", "15", "--out", out, "--no-plots", "--quiet", "--set",
       "t_final=2"});
  const auto best = nlohmann::json::parse(read(dir.path() / "out" / "03_pma_reference_1_opt" / "best.json"));
  EXPECT_EQ(best["algorithm"], "bfo");
  EXPECT_EQ(best["evaluations"], 15);
  EXPECT_EQ(best["seed"], 5);
  EXPECT_EQ(best["best"].size(), 1u);
  EXPECT_TRUE(best["best"].contains("ki"));
  EXPECT_EQ(best["scenario_config"]["t_final"], 2.0);
}

TEST(OptimizeCommand, BadInputIsOneClearErrorAndWritesNothing) {
  TempDir dir;
  const std::string out = (dir.path() / "out").string();
  const auto bad_file = dir.write("bad.yaml", "optimizer:\n  parameters:\n    - {name: kp, min: 5, max: 1}\n");
  const std::vector<std::pair<std::vector<std::string>, std::string>> cases{
      {{"--param", "kp:100:0.01:log"}, "--param kp:100:0.01:log: expected MIN < MAX, got 100 >= 0.01"},
      {{"--param", "k_beta:0:10:log"}, "--param k_beta:0:10:log: a log-scaled parameter needs MIN > 0, got 0"},
      {{"--param", "kd:1:2"}, "--param kd:1:2: unknown parameter 'kd'; expected one of kp, ki, k_alpha, k_beta"},
      {{"--param", "kp:1:2", "--param", "kp:1:3"}, "--param kp:1:3: parameter 'kp' given twice"},
      {{"--algorithm", "LN_FOO"},
       "--algorithm LN_FOO: unknown algorithm 'LN_FOO'; expected one of: multistart_bfo, "
       "bfo, LN_SBPLX, LN_BOBYQA, LN_COBYLA, LN_NELDERMEAD, GN_DIRECT_L, GN_CRS2_LM, "
       "G_MLSL_LDS"},
      {{"--local-algorithm", "GN_DIRECT_L"},
       "--local-algorithm GN_DIRECT_L: expected a local NLopt solver (LN_SBPLX, LN_BOBYQA, LN_COBYLA, LN_NELDERMEAD)"},
      {{"--max-evals", "0"}, "--max-evals 0: expected an integer >= 1"},
      {{"--config", bad_file.string()},
       bad_file.string() + ":3: optimizer.parameters.0.max: expected a number > min (5), got '1'"},
  };
  for (const auto& [extra, message] : cases) {
    std::vector<std::string> args{kScenario, "--out", out, "--quiet"};
    args.insert(args.end(), extra.begin(), extra.end());
    EXPECT_EQ(config_error(args), message);
    EXPECT_FALSE(std::filesystem::exists(out)) << message;
  }
  // A scenario whose controller is not the PMA.
  const std::string m = config_error({"scenarios/02_clf.yaml", "--out", out, "--quiet"});
  EXPECT_NE(m.find("scenarios/02_clf.yaml: scenario '02_clf': expected controller.type pma"), std::string::npos) << m;
  EXPECT_FALSE(std::filesystem::exists(out));
}

TEST(OptimizeCommand, CampaignFileRefusesScenarioOptionsAndAResumeWithoutDatabase) {
  TempDir dir;
  const std::string campaign = "scenarios/campaigns/dds_check.yaml";
  const std::string out = (dir.path() / "out").string();
  // Scenario-only options name themselves; nothing is created.
  EXPECT_NE(config_error({campaign, "--algorithm", "bfo", "--out", out}).find("--algorithm"), std::string::npos);
  EXPECT_NE(config_error({campaign, "--param", "kp:0.1:10", "--out", out}).find("--param"), std::string::npos);
  EXPECT_FALSE(std::filesystem::exists(dir.path() / "out"));
  // --resume of a folder that holds no campaign database.
  std::filesystem::create_directories(dir.path() / "empty");
  EXPECT_NE(config_error({(dir.path() / "empty").string(), "--resume"}).find("campaign.sqlite"), std::string::npos);
  // --workers and --no-pin apply to campaigns only.
  EXPECT_EQ(config_error({kScenario, "--workers", "2", "--out", out}),
            "--workers: applies to a campaign file, not a scenario");
  EXPECT_EQ(config_error({kScenario, "--no-pin", "--out", out}),
            "--no-pin: applies to a campaign file, not a scenario");
}

TEST(OptimizeCommand, ADivergingStartIsSaidSoWithoutARatio) {
  TempDir dir;
  // Valid gains (all > 0) that diverge on the sanity plant: the start point's ISE is infinite.
  const auto scenario =
      dir.write("wild.yaml", "controller: {type: pma, kp: 50, ki: 2000, k_alpha: 1000, k_beta: 0.001}\n");
  const std::string out = (dir.path() / "out").string();
  ::testing::internal::CaptureStdout();
  run({scenario.string(), "--max-evals", "30", "--seed", "1", "--out", out, "--no-plots", "--quiet"});
  const std::string printed = ::testing::internal::GetCapturedStdout();
  EXPECT_NE(printed.find("(the scenario's own gains diverged) after 30 evaluations"), std::string::npos) << printed;
  EXPECT_EQ(printed.find("inf"), std::string::npos) << printed;
  const auto best = nlohmann::json::parse(read(dir.path() / "out" / "wild_opt" / "best.json"));
  EXPECT_TRUE(best["start"]["ise"].is_null());
  EXPECT_TRUE(best["improvement"].is_null());
}

TEST(OptimizeCommand, AnOutputFolderThatIsAFileIsOneClearError) {
  TempDir dir;
  const auto file = dir.write("taken", "");
  EXPECT_EQ(config_error({kScenario, "--out", file.string(), "--quiet"}),
            "--out: expected a folder, got '" + file.string() + "', which is a file");
  EXPECT_EQ(config_error({kScenario, "--out", (file / "below").string(), "--quiet"}),
            "--out: expected a folder, got '" + (file / "below").string() + "', below '" + file.string() +
                "', which is a file");
}

}  // namespace
}  // namespace pma
