// A self-contained START (docs/dds.md, "START"): services that cannot see a scenario's files serve its run from START
// alone, bit-identical to `pma simulate`; a START above 64 KiB travels; a START that names files is refused.
#include <gtest/gtest.h>

#include <cmath>
#include <sstream>

#include "dds_support.hpp"
#include "scenario/scenario.hpp"
#include "system_support.hpp"
#include "tests/support/demonstrations.hpp"
#include "transport/dds_node.hpp"

namespace pma::system_test {
namespace {

// Domain ids: 86..89 for this file; every test has its own.

using testing_support::write_linear_ds_demonstrations;

/// A GMR plant fitted to the demonstrations, tracking one of them under the PMA law.
fs::path write_gmr_scenario(const fs::path& folder) {
  fs::create_directories(folder);
  write_linear_ds_demonstrations(folder / "demos.csv");
  const fs::path file = folder / "gmr_start.yaml";
  std::ofstream(file) << "name: gmr_start\nt_final: 1\nxi0: [0, 0]\ntarget: [0.6, 0.2]\n"
                         "plant: {model: gmr, demonstrations: demos.csv, components: 3, seed: 2}\n"
                         "reference: {type: demonstration, path: demos.csv, demo: 0}\n"
                         "controller: {type: pma}\n";
  return file;
}

/// `pma args...` in a mount namespace of its own where `hidden` is an empty tmpfs: its files do not exist there.
/// unshare and sh exec into pma, so the child's PID is pma's.
std::unique_ptr<ChildProcess> start_pma_without(const fs::path& hidden, const std::vector<std::string>& args,
                                                const fs::path& log) {
  std::vector<std::string> argv{"--mount",
                                "--",
                                "/bin/sh",
                                "-c",
                                "mount -t tmpfs pma-hidden \"$0\" && exec \"$@\"",
                                hidden.string(),
                                pma_binary().string()};
  argv.insert(argv.end(), args.begin(), args.end());
  return std::make_unique<ChildProcess>("/usr/bin/unshare", argv, log);
}

/// Whether a process can be started with `hidden` out of its sight (unshare, a mount namespace, tmpfs).
bool can_hide(const fs::path& hidden, const fs::path& probe_file, const fs::path& log) {
  if (!fs::exists("/usr/bin/unshare")) return false;
  ChildProcess probe("/usr/bin/unshare",
                     {"--mount", "--", "/bin/sh", "-c", "mount -t tmpfs pma-hidden \"$0\" && test ! -e \"$1\"",
                      hidden.string(), probe_file.string()},
                     log);
  return wait_exit(probe, 10s) == 0;
}

TEST(SelfContainedStart, GmrRunOnServicesThatCannotSeeTheDemonstrationsIsBitIdenticalToSimulate) {
  TestDir dir;
  const fs::path files = dir.path() / "files";
  const fs::path scenario = write_gmr_scenario(files);
  if (!can_hide(files, files / "demos.csv", dir.path() / "probe.log")) {
    GTEST_SKIP() << "cannot hide a folder from a process (unshare --mount and a tmpfs, as root): "
                 << slurp(dir.path() / "probe.log");
  }
  const fs::path out = dir.path() / "svc";
  auto plant = start_pma_without(files, {"plant", "--domain", "86"}, dir.path() / "plant.log");
  auto controller = start_pma_without(files, {"controller", "--domain", "86"}, dir.path() / "controller.log");
  auto monitor =
      start_pma_without(files, {"monitor", "--domain", "86", "--out", out.string(), "--no-plots", "--no-status"},
                        dir.path() / "monitor.log");
  ASSERT_EQ(run_pma({"simulate", scenario.string(), "--no-plots", "-q", "--out", (dir.path() / "sim").string()},
                    dir.path() / "sim.log"),
            0)
      << slurp(dir.path() / "sim.log");
  const int code = run_pma({"start", scenario.string(), "--domain", "86", "--run-id", "gmr_hidden", "--discovery", "4"},
                           dir.path() / "start.log", 90s);
  ASSERT_EQ(code, 0) << slurp(dir.path() / "start.log") << "\n== plant\n"
                     << slurp(dir.path() / "plant.log") << "\n== controller\n"
                     << slurp(dir.path() / "controller.log");
  const std::string sim_csv = slurp(dir.path() / "sim" / "gmr_start" / "trajectory.csv");
  ASSERT_FALSE(sim_csv.empty());
  EXPECT_TRUE(slurp(out / "gmr_hidden" / "trajectory.csv") == sim_csv) << "differs from the in-process run";
  const auto sim = read_json(dir.path() / "sim" / "gmr_start" / "summary.json");
  const auto dds = read_json(out / "gmr_hidden" / "summary.json");
  EXPECT_EQ(dds["metrics"]["ise"].get<double>(), sim["metrics"]["ise"].get<double>());
  EXPECT_EQ(dds["plant_summary"]["ise"].get<double>(), sim["metrics"]["ise"].get<double>());
  EXPECT_EQ(dds["plant_summary"]["status"], "ok");
  // The monitor's record says what the run was built from: the fitted model and the samples, no path.
  EXPECT_TRUE(dds["config"]["plant"].contains("fitted")) << dds["config"].dump();
  EXPECT_TRUE(dds["config"]["reference"].contains("samples"));
  EXPECT_EQ(dds["config"].dump().find(files.string()), std::string::npos);
  EXPECT_TRUE(plant->running());
  EXPECT_TRUE(controller->running());
  EXPECT_TRUE(monitor->running());
  EXPECT_TRUE(monitor->stop(2s));
  EXPECT_TRUE(controller->stop(2s));
  EXPECT_TRUE(plant->stop(2s));
}

TEST(SelfContainedStart, AStartAbove64KiBTravelsAndTheRunIsBitIdenticalToSimulate) {
  TestDir dir;
  // 4 001 reference samples of 2 numbers: the START passes 64 KiB, the old bound of its string.
  std::ofstream(dir.path() / "reference.csv") << "t,x0,x1\n0,0,0\n13,0.9,0.5\n40,1,0.6\n";
  const fs::path scenario = dir.path() / "long_csv.yaml";
  std::ofstream(scenario) << "name: long_csv\nt_final: 40\nreference: {type: csv, path: reference.csv}\n";
  ASSERT_GT(start_scenario_text(load_scenario(scenario)).size(), 65536u);
  ASSERT_EQ(run_pma({"simulate", scenario.string(), "--no-plots", "-q", "--out", (dir.path() / "sim").string()},
                    dir.path() / "sim.log"),
            0);
  ASSERT_EQ(run_pma({"run", scenario.string(), "--domain", "87", "--no-plots", "--out", (dir.path() / "dds").string()},
                    dir.path() / "run.log", 180s),
            0)
      << slurp(dir.path() / "run.log");
  const std::string sim_csv = slurp(dir.path() / "sim" / "long_csv" / "trajectory.csv");
  ASSERT_FALSE(sim_csv.empty());
  EXPECT_TRUE(slurp(dir.path() / "dds" / "long_csv" / "trajectory.csv") == sim_csv);
  const auto dds = read_json(dir.path() / "dds" / "long_csv" / "summary.json");
  EXPECT_EQ(dds["plant_summary"]["status"], "ok");
  EXPECT_EQ(dds["plant_summary"]["steps"], 4000);
}

TEST(SelfContainedStart, APlantRefusesAStartThatNamesFilesWithoutOpeningThem) {
  TestDir dir;
  const Scenario s = load_scenario(write_gmr_scenario(dir.path() / "files"));
  const std::string with_paths = scenario_to_json(s).dump();  // the form of an orchestrator that sends paths
  fs::remove_all(dir.path() / "files");                       // opening the file would now fail with another reason
  auto plant = start_pma({"plant", "--domain", "88", "--run", "old_paths"}, dir.path() / "plant.log");
  Observer o(88);
  ASSERT_TRUE(o.episode->matches().wait_for(1, 20s));
  ASSERT_TRUE(o.summary_reader->matches().wait_for(1, 20s));
  ASSERT_TRUE(o.episode->write(net::episode_start("old_paths", with_paths, true)));
  const auto summary = o.wait_summary_of("old_paths");
  ASSERT_TRUE(summary.has_value()) << slurp(dir.path() / "plant.log");
  EXPECT_EQ(std::string(net::to_string(summary->status())), "failed");
  const std::string message = summary->message().to_string();
  EXPECT_NE(message.find("invalid scenario: "), std::string::npos) << message;
  EXPECT_NE(message.find("plant.demonstrations: expected no file path in a START's scenario but the data itself "
                         "(plant.fitted)"),
            std::string::npos)
      << message;
  EXPECT_EQ(summary->steps(), 0u);
  EXPECT_NE(slurp(dir.path() / "plant.log").find("run old_paths: " + message), std::string::npos);
  EXPECT_TRUE(plant->stop(2s));
}

}  // namespace
}  // namespace pma::system_test
