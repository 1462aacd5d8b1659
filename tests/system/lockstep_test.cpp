// Lockstep runs across separate plant, controller and monitor processes are bit-identical to `pma simulate`.
#include <gtest/gtest.h>

#include "system_support.hpp"

namespace pma::system_test {
namespace {

// Domain ids: 120..129 for this file; every test has its own.
TEST(Lockstep, EveryShippedScenarioIsBitIdenticalToSimulate) {
  TestDir dir;
  const auto scenarios = shipped_scenarios();
  ASSERT_EQ(scenarios.size(), 8u);
  for (const fs::path& scenario : scenarios) {
    const std::string name = scenario.stem().string();
    ASSERT_EQ(run_pma({"simulate", scenario.string(), "--no-plots", "-q", "--out", (dir.path() / "sim").string()},
                      dir.path() / ("sim_" + name + ".log")),
              0)
        << name;
    ASSERT_EQ(
        run_pma({"run", scenario.string(), "--domain", "120", "--no-plots", "--out", (dir.path() / "dds").string()},
                dir.path() / ("run_" + name + ".log")),
        0)
        << name << ":\n"
        << slurp(dir.path() / ("run_" + name + ".log"));
    const std::string sim_csv = slurp(dir.path() / "sim" / name / "trajectory.csv");
    const std::string dds_csv = slurp(dir.path() / "dds" / name / "trajectory.csv");
    ASSERT_FALSE(sim_csv.empty()) << name;
    EXPECT_TRUE(sim_csv == dds_csv) << name << ": the lockstep CSV differs from the in-process one";
    const auto sim = read_json(dir.path() / "sim" / name / "summary.json");
    const auto dds = read_json(dir.path() / "dds" / name / "summary.json");
    EXPECT_EQ(sim["metrics"]["ise"].get<double>(), dds["metrics"]["ise"].get<double>()) << name;
    EXPECT_EQ(sim["metrics"]["ise"].get<double>(), dds["plant_summary"]["ise"].get<double>()) << name;
    EXPECT_EQ(dds["plant_summary"]["status"], "ok") << name;
  }
}

TEST(Lockstep, NoArgumentRunsThePaperPmaExperiment) {
  TestDir dir;
  ASSERT_EQ(
      run_pma({"run", "--domain", "121", "--no-plots", "--out", (dir.path() / "out").string()}, dir.path() / "run.log"),
      0)
      << slurp(dir.path() / "run.log");
  const auto summary = read_json(dir.path() / "out" / "03_pma_reference_1" / "summary.json");
  EXPECT_NEAR(summary["metrics"]["ise"].get<double>(), 3.1e-4, 0.05e-4);  // docs/math.md §2 sanity figure
  EXPECT_NE(slurp(dir.path() / "run.log").find("03_pma_reference_1"), std::string::npos);
}

TEST(Lockstep, FourConcurrentRunsOnOneDomainDoNotCrossTalk) {
  TestDir dir;
  const std::vector<std::string> names{"03_pma_reference_1", "04_pma_reference_2", "06_disturbance_linear",
                                       "07_disturbance_log"};
  std::vector<std::unique_ptr<ChildProcess>> runs;
  for (const auto& name : names) {
    runs.push_back(start_pma({"run", (source_dir() / "scenarios" / (name + ".yaml")).string(), "--domain", "122",
                              "--run-id", "concurrent_" + name, "--no-plots", "--out", (dir.path() / "dds").string()},
                             dir.path() / ("run_" + name + ".log")));
  }
  for (std::size_t i = 0; i < runs.size(); ++i) {
    const int code = wait_exit(*runs[i], 180s);
    std::string logs;
    if (code != 0) {
      for (const auto& e : fs::recursive_directory_iterator(dir.path() / "dds")) {
        if (e.path().extension() == ".log") logs += "== " + e.path().string() + "\n" + slurp(e.path());
      }
    }
    EXPECT_EQ(code, 0) << names[i] << ":\n" << slurp(dir.path() / ("run_" + names[i] + ".log")) << logs;
  }
  for (const auto& name : names) {
    ASSERT_EQ(run_pma({"simulate", (source_dir() / "scenarios" / (name + ".yaml")).string(), "--no-plots", "-q",
                       "--out", (dir.path() / "sim").string()},
                      dir.path() / ("sim_" + name + ".log")),
              0);
    EXPECT_TRUE(slurp(dir.path() / "sim" / name / "trajectory.csv") ==
                slurp(dir.path() / "dds" / ("concurrent_" + name) / "trajectory.csv"))
        << name << " differs from its in-process twin";
  }
}

// --pace: the plant's thread takes each command and sleeps to the pace (unpaced runs step in the command callback).
TEST(Lockstep, PacedRunKeepsThePaceAndTheNumbers) {
  TestDir dir;
  const std::string scenario = (source_dir() / "scenarios" / "03_pma_reference_1.yaml").string();
  auto run = [&](const std::string& tag, std::vector<std::string> extra) {
    std::vector<std::string> args{"run",
                                  scenario,
                                  "--domain",
                                  "123",
                                  "--set",
                                  "t_final=0.5",
                                  "--no-plots",
                                  "--run-id",
                                  tag,
                                  "--out",
                                  (dir.path() / "out").string()};
    args.insert(args.end(), extra.begin(), extra.end());
    EXPECT_EQ(run_pma(args, dir.path() / (tag + ".log")), 0) << slurp(dir.path() / (tag + ".log"));
    return read_json(dir.path() / "out" / tag / "summary.json")["plant_summary"];
  };
  const auto fast = run("fast", {});
  const auto paced = run("paced", {"--pace", "200"});
  ASSERT_EQ(paced["status"], "ok");
  EXPECT_EQ(paced["steps"].get<int>(), 50);
  EXPECT_EQ(fast["ise"].get<double>(), paced["ise"].get<double>());
  EXPECT_GE(paced["wall_time_s"].get<double>(), 49 / 200.0);        // step k + 1 not before k / 200 s
  EXPECT_GE(paced["loop"]["period_p50_us"].get<double>(), 4000.0);  // 5 ms a step, less the time a step takes
}

}  // namespace
}  // namespace pma::system_test
