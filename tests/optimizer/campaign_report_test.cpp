// The campaign report from a hand-made store (values computed by hand), and `pma campaign report`: in-process as
// app/main.cpp registers it, and the built program's exit code.
#include "optimizer/output/campaign_report.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <fstream>
#include <sstream>
#include <tuple>

#include "app/campaign_command.hpp"
#include "config/config_error.hpp"
#include "tests/support/test_files.hpp"

namespace pma::optimizer {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;
using testing_support::TempDir;

nlohmann::json spec(const std::string& id, const std::string& algorithm, int seed, const std::string& backend,
                    const std::vector<std::string>& parameters) {
  nlohmann::json params = nlohmann::json::array();
  for (const std::string& p : parameters) params.push_back({{"name", p}, {"min", 0.01}, {"max", 100.0}, {"log", true}});
  return {{"id", id},
          {"scenario_file", "scenarios/03_pma_reference_1.yaml"},
          {"scenario", {{"name", "03_pma_reference_1"}}},
          {"backend", backend},
          {"optimizer", {{"algorithm", algorithm}, {"seed", seed}, {"max_evaluations", 5}, {"parameters", params}}}};
}

void record(CampaignStore& store, const std::string& study, std::int64_t id, double f, bool failed,
            std::vector<double> x) {
  StoredEvaluation e;
  e.study = study;
  e.id = id;
  e.x = std::move(x);
  e.f = f;
  e.failed = failed;
  ASSERT_TRUE(store.record_evaluation(e));
}

/// Four studies, two algorithms: sbplx-1 done, sbplx-2 running, bfo-1 done over DDS, bfo-2 pending.
void fill(CampaignStore& store) {
  store.add_study("sbplx-1", spec("sbplx-1", "LN_SBPLX", 1, "inproc", {"kp", "ki"}));
  store.add_study("sbplx-2", spec("sbplx-2", "LN_SBPLX", 2, "inproc", {"kp", "ki"}));
  store.add_study("bfo-1", spec("bfo-1", "multistart_bfo", 1, "dds", {"k_alpha", "k_beta"}));
  store.add_study("bfo-2", spec("bfo-2", "multistart_bfo", 2, "dds", {"k_alpha", "k_beta"}));

  record(store, "sbplx-1", 0, 3e-4, false, {1.0, 20.0});
  record(store, "sbplx-1", 1, 1e6, true, {50.0, 20.0});
  record(store, "sbplx-1", 2, 2e-4, false, {1.2, 20.0});
  record(store, "sbplx-1", 3, 2.5e-4, false, {1.4, 20.0});
  record(store, "sbplx-1", 4, 1.5e-4, false, {1.5, 20.0});
  StudyRecord done;
  done.id = "sbplx-1";
  done.status = StudyStatus::done;
  done.evaluations = 5;
  done.failures = 1;
  done.best_f = 1.5e-4;
  done.best_x = {1.5, 20.0};
  done.wall_time_s = 0.25;
  done.stop_reason = "max_evaluations";
  store.finish_study(done);

  store.mark_running("sbplx-2");
  record(store, "sbplx-2", 0, 1e6, true, {90.0, 1.0});
  record(store, "sbplx-2", 1, 5e-4, false, {0.5, 10.0});
  record(store, "sbplx-2", 2, 1e6, true, {0.01, 10.0});

  record(store, "bfo-1", 0, 1e-4, false, {100.0, 0.1});
  record(store, "bfo-1", 1, 3.0321e-5, false, {285.3, 0.1234});
  StudyRecord bfo;
  bfo.id = "bfo-1";
  bfo.status = StudyStatus::done;
  bfo.evaluations = 2;
  bfo.best_f = 3.0321e-5;
  bfo.best_x = {285.3, 0.1234};
  bfo.wall_time_s = 1.5;
  bfo.stop_reason = "converged";
  store.finish_study(bfo);
}

std::string read(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::vector<std::string> split(const std::string& text, char sep) {
  std::vector<std::string> out;
  std::string cell;
  std::istringstream in(text);
  while (std::getline(in, cell, sep)) out.push_back(cell);
  if (!text.empty() && text.back() == sep) out.emplace_back();
  return out;
}

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines = split(text, '\n');
  if (!lines.empty() && lines.back().empty()) lines.pop_back();
  return lines;
}

std::string line_starting(const std::string& text, const std::string& start) {
  for (const std::string& line : lines_of(text)) {
    if (line.rfind(start, 0) == 0) return line;
  }
  return "";
}

std::string table(const CampaignStore& store) {
  std::ostringstream out;
  print_campaign_table(out, store);
  return out.str();
}

TEST(CampaignReport, TableShowsEachStudysBestValueAndGainsAndTheAlgorithmsSideBySide) {
  TempDir dir;
  CampaignStore store = CampaignStore::create(dir.path() / "campaign.sqlite", {{"name", "demo"}, {"studies", {}}});
  fill(store);
  const std::string text = table(store);

  EXPECT_THAT(text, HasSubstr("campaign demo"));
  EXPECT_THAT(text, HasSubstr("4 studies (2 done, 1 running, 1 pending), 10 evaluations stored"));
  const std::string s1 = line_starting(text, "sbplx-1 ");
  EXPECT_THAT(s1, HasSubstr("03_pma_reference_1"));
  EXPECT_THAT(s1, HasSubstr("LN_SBPLX"));
  EXPECT_THAT(s1, HasSubstr("inproc"));
  EXPECT_THAT(s1, HasSubstr("done"));
  EXPECT_THAT(s1, HasSubstr("1.5000e-04"));
  EXPECT_THAT(s1, HasSubstr("kp=1.5 ki=20"));
  EXPECT_THAT(s1, HasSubstr("0.250"));
  // Running: what its evaluations say so far (3 stored, 2 failed, the best successful one).
  const std::string s2 = line_starting(text, "sbplx-2 ");
  EXPECT_THAT(s2, HasSubstr("running"));
  EXPECT_THAT(s2, HasSubstr("    3       2  5.0000e-04  kp=0.5 ki=10"));
  const std::string b1 = line_starting(text, "bfo-1 ");
  EXPECT_THAT(b1, HasSubstr("dds"));
  EXPECT_THAT(b1, HasSubstr("3.0321e-05"));
  EXPECT_THAT(b1, HasSubstr("k_alpha=285.3 k_beta=0.1234"));
  const std::string b2 = line_starting(text, "bfo-2 ");
  EXPECT_THAT(b2, HasSubstr("pending"));
  EXPECT_THAT(b2, HasSubstr("0       0           -  -"));
  EXPECT_EQ(b2.back(), '-');  // no wall time yet

  // Aligned: the header and the four rows end at the same column (the last column is right-aligned).
  const std::string header = line_starting(text, "study ");
  ASSERT_FALSE(header.empty());
  for (const std::string& row : {s1, s2, b1, b2}) EXPECT_EQ(row.size(), header.size()) << row;
  EXPECT_EQ(header.find("status"), s1.find("done"));
  EXPECT_EQ(header.find("status"), b2.find("pending"));

  // LN_SBPLX: median of 1.5e-4 and 5e-4 = 3.25e-4; multistart_bfo: one result of two studies.
  const std::string sbplx = line_starting(text, "LN_SBPLX ");
  EXPECT_THAT(sbplx, HasSubstr("2            2       3.2500e-04  1.5000e-04"));
  const std::string bfo = line_starting(text, "multistart_bfo ");
  EXPECT_THAT(bfo, HasSubstr("2            1       3.0321e-05  3.0321e-05"));
}

TEST(CampaignReport, SummariesTakeTheMedianOverStudiesWithAResult) {
  std::vector<CampaignRow> rows(5);
  const std::vector<std::optional<double>> best{4.0, 1.0, std::nullopt, 3.0, 2.0};
  for (std::size_t i = 0; i < rows.size(); ++i) {
    rows[i].algorithm = i < 3 ? "A" : "B";
    rows[i].best_f = best[i];
  }
  const std::vector<AlgorithmSummary> s = summarize_algorithms(rows);
  ASSERT_EQ(s.size(), 2u);
  EXPECT_EQ(s[0].algorithm, "A");
  EXPECT_EQ(s[0].studies, 3);
  EXPECT_EQ(s[0].with_result, 2);
  EXPECT_EQ(s[0].median_best, 2.5);
  EXPECT_EQ(s[0].best, 1.0);
  EXPECT_EQ(s[1].median_best, 2.5);
  EXPECT_EQ(s[1].best, 2.0);
}

TEST(CampaignReport, WritesTheCsvFilesTheTableAndTheComparisonPlot) {
  TempDir dir;
  const auto db = dir.path() / "campaign.sqlite";
  CampaignStore store = CampaignStore::create(db, {{"name", "demo"}, {"studies", {}}});
  fill(store);
  const auto out = dir.path() / "report";
  write_campaign_report(store, out, true);

  // best_so_far.csv: the running minimum over successful evaluations, by hand; a failed one repeats the value before
  // it, and sbplx-2 starts at its first success.
  const std::vector<std::tuple<std::string, std::string, std::int64_t, double>> expected{
      {"sbplx-1", "LN_SBPLX", 0, 3e-4},         {"sbplx-1", "LN_SBPLX", 1, 3e-4},
      {"sbplx-1", "LN_SBPLX", 2, 2e-4},         {"sbplx-1", "LN_SBPLX", 3, 2e-4},
      {"sbplx-1", "LN_SBPLX", 4, 1.5e-4},       {"sbplx-2", "LN_SBPLX", 1, 5e-4},
      {"sbplx-2", "LN_SBPLX", 2, 5e-4},         {"bfo-1", "multistart_bfo", 0, 1e-4},
      {"bfo-1", "multistart_bfo", 1, 3.0321e-5}};
  std::vector<std::string> best = lines_of(read(out / "best_so_far.csv"));
  ASSERT_FALSE(best.empty());
  EXPECT_EQ(best[0], "study,algorithm,evaluation,best");
  ASSERT_EQ(best.size(), expected.size() + 1);
  for (std::size_t i = 0; i < expected.size(); ++i) {
    const std::vector<std::string> cells = split(best[i + 1], ',');
    ASSERT_EQ(cells.size(), 4u) << best[i + 1];
    EXPECT_EQ(std::make_tuple(cells[0], cells[1], std::stoll(cells[2]), std::strtod(cells[3].c_str(), nullptr)),
              expected[i]);
  }

  const std::vector<std::string> studies = lines_of(read(out / "studies.csv"));
  ASSERT_EQ(studies.size(), 5u);
  EXPECT_EQ(studies[0],
            "study,scenario,algorithm,seed,backend,status,evaluations,failures,best_ise,best_kp,best_ki,best_k_alpha,"
            "best_k_beta,wall_time_s,stop_reason,message");
  const std::vector<std::string> s1 = split(studies[1], ',');
  ASSERT_EQ(s1.size(), 16u);
  EXPECT_EQ(s1[0], "sbplx-1");
  EXPECT_EQ(s1[3], "1");
  EXPECT_EQ(s1[6], "5");
  EXPECT_EQ(s1[7], "1");
  EXPECT_EQ(std::strtod(s1[8].c_str(), nullptr), 1.5e-4);
  EXPECT_EQ(std::strtod(s1[9].c_str(), nullptr), 1.5);
  EXPECT_EQ(std::strtod(s1[10].c_str(), nullptr), 20.0);
  EXPECT_EQ(s1[11], "");
  EXPECT_EQ(s1[13], "0.25");
  EXPECT_EQ(s1[14], "max_evaluations");
  const std::vector<std::string> b1 = split(studies[3], ',');
  EXPECT_EQ(std::strtod(b1[8].c_str(), nullptr), 3.0321e-5);  // shortest round-trip form reads back exactly
  EXPECT_EQ(std::strtod(b1[11].c_str(), nullptr), 285.3);
  EXPECT_EQ(std::strtod(b1[12].c_str(), nullptr), 0.1234);
  EXPECT_EQ(studies[4], "bfo-2,03_pma_reference_1,multistart_bfo,2,dds,pending,0,0,,,,,,,,");

  EXPECT_EQ(read(out / "report.txt"), table(store));
  EXPECT_EQ(read(out / "comparison.png").substr(0, 8), "\x89PNG\r\n\x1a\n");
  // Nothing left behind: no gnuplot log, no staging folder.
  for (const auto& entry : std::filesystem::directory_iterator(out)) {
    EXPECT_THAT(entry.path().filename().string(), Not(HasSubstr(".gnuplot")));
  }
  for (const auto& entry : std::filesystem::directory_iterator(dir.path())) {
    EXPECT_THAT(entry.path().filename().string(), Not(HasSubstr("staging")));
  }
}

TEST(CampaignReport, PlotHasOneColourPerAlgorithmAndAKeyOfAlgorithms) {
  TempDir dir;
  CampaignStore store = CampaignStore::create(dir.path() / "campaign.sqlite", {{"name", "demo"}, {"studies", {}}});
  fill(store);
  const std::string script = comparison_plot_script(best_so_far_curves(store), dir.path() / "c.png", "demo");
  EXPECT_THAT(script, HasSubstr("set logscale y"));
  EXPECT_THAT(script, HasSubstr("keyentry with lines lw 3 lc rgb '#1f77b4' title 'LN_SBPLX (2 studies)'"));
  EXPECT_THAT(script, HasSubstr("keyentry with lines lw 3 lc rgb '#d62728' title 'multistart_bfo (2 studies)'"));
  // One line per study with points (bfo-2 has none), in its algorithm's colour, outside the key.
  EXPECT_THAT(script, HasSubstr("$s0 using 1:2 with steps lw 1.5 lc rgb '#501f77b4' notitle"));
  EXPECT_THAT(script, HasSubstr("$s1 using 1:2 with steps lw 1.5 lc rgb '#501f77b4' notitle"));
  EXPECT_THAT(script, HasSubstr("$s2 using 1:2 with steps lw 1.5 lc rgb '#50d62728' notitle"));
  EXPECT_THAT(script, Not(HasSubstr("$s3")));
  // Failed evaluations are not drawn: their penalty never shows.
  EXPECT_THAT(script, Not(HasSubstr("1000000")));
}

TEST(CampaignReport, APlotWithoutAnySuccessfulEvaluationIsStillDrawn) {
  TempDir dir;
  CampaignStore store = CampaignStore::create(dir.path() / "campaign.sqlite", {{"name", "empty"}, {"studies", {}}});
  store.add_study("a", spec("a", "LN_SBPLX", 1, "inproc", {"kp"}));
  record(store, "a", 0, 1e6, true, {1.0});
  write_campaign_report(store, dir.path(), true);
  EXPECT_EQ(read(dir.path() / "comparison.png").substr(0, 4), "\x89PNG");
  EXPECT_EQ(read(dir.path() / "best_so_far.csv"), "study,algorithm,evaluation,best\n");
  EXPECT_THAT(read(dir.path() / "report.txt"), HasSubstr("1 study (1 pending), 1 evaluation stored"));
}

TEST(CampaignReport, AGnuplotFailureThrowsAndLeavesThePreviousReportInPlace) {
  TempDir dir;
  CampaignStore store = CampaignStore::create(dir.path() / "campaign.sqlite", {{"name", "demo"}, {"studies", {}}});
  fill(store);
  // A script larger than a pipe's buffer, so that gnuplot's absence shows while the script is still being written
  // (a SIGPIPE that must not kill the process).
  store.add_study("long", spec("long", "GN_DIRECT_L", 1, "inproc", {"kp"}));
  for (int i = 0; i < 6000; ++i) record(store, "long", i, 1.0 + 1.0 / (i + 1), false, {1.0});
  const auto out = dir.path() / "report";
  std::filesystem::create_directories(out);
  std::ofstream(out / "studies.csv") << "previous\n";
  const std::string path = std::getenv("PATH") != nullptr ? std::getenv("PATH") : "";
  ::setenv("PATH", dir.path().c_str(), 1);  // no gnuplot there
  std::string error;
  try {
    write_campaign_report(store, out, true);
  } catch (const std::runtime_error& e) {
    error = e.what();
  }
  ::setenv("PATH", path.c_str(), 1);
  EXPECT_THAT(error, HasSubstr("gnuplot"));
  EXPECT_EQ(read(out / "studies.csv"), "previous\n");
  EXPECT_FALSE(std::filesystem::exists(out / "best_so_far.csv"));
}

// --- `pma campaign report` ---

void run(std::vector<std::string> args) {
  CLI::App app{"pma"};
  app.require_subcommand(1);
  add_campaign_command(app);
  args.insert(args.begin(), {"campaign", "report"});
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

TEST(CampaignCommand, MissingFilesAndForeignFilesAreConfigErrorsNamingThem) {
  TempDir dir;
  const auto missing = dir.path() / "nope.sqlite";
  EXPECT_THAT(config_error({missing.string()}), HasSubstr(missing.string() + ": no such file"));
  // A folder without campaign.sqlite names the file it looked for.
  EXPECT_THAT(config_error({dir.path().string()}), HasSubstr((dir.path() / "campaign.sqlite").string()));
  const auto text = dir.write("notes.sqlite", std::string(1000, 'n'));
  EXPECT_THAT(config_error({text.string()}), HasSubstr(text.string() + ": not an SQLite database"));
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir.path()), std::filesystem::directory_iterator()),
            1);  // nothing written
}

TEST(CampaignCommand, ReportsAFolderIntoItselfOrIntoOut) {
  TempDir dir;
  const auto folder = dir.path() / "camp";
  {
    CampaignStore store = CampaignStore::create(folder / "campaign.sqlite", {{"name", "demo"}, {"studies", {}}});
    fill(store);
  }
  run({folder.string(), "--no-plots"});
  EXPECT_TRUE(std::filesystem::exists(folder / "studies.csv"));
  EXPECT_TRUE(std::filesystem::exists(folder / "best_so_far.csv"));
  EXPECT_THAT(read(folder / "report.txt"), HasSubstr("3.0321e-05"));
  EXPECT_FALSE(std::filesystem::exists(folder / "comparison.png"));

  run({(folder / "campaign.sqlite").string(), "--out", (dir.path() / "elsewhere").string()});
  EXPECT_TRUE(std::filesystem::exists(dir.path() / "elsewhere" / "comparison.png"));
  EXPECT_TRUE(std::filesystem::exists(dir.path() / "elsewhere" / "studies.csv"));
}

TEST(CampaignCommand, TheProgramExitsWith2ForAMissingOrForeignFile) {
  TempDir dir;
  const auto text = dir.write("notes.txt", std::string(1000, 'n'));
  for (const std::string& arg : {(dir.path() / "nope.sqlite").string(), text.string()}) {
    const std::string cmd = std::string("timeout 60 ") + PMA_BINARY + " campaign report '" + arg + "' > " +
                            (dir.path() / "out.txt").string() + " 2> " + (dir.path() / "err.txt").string();
    const int status = std::system(cmd.c_str());
    ASSERT_TRUE(WIFEXITED(status));
    EXPECT_EQ(WEXITSTATUS(status), 2) << read(dir.path() / "err.txt");
    EXPECT_THAT(read(dir.path() / "err.txt"), HasSubstr("error: " + arg + ": "));
  }
}

}  // namespace
}  // namespace pma::optimizer
