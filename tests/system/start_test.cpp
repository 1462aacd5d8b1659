// `pma start`: runs on plant, controller and monitor services started as separate processes, and the refusals when
// the services on the domain cannot serve a run safely (docs/dds.md, "Runs on running services").
#include <gtest/gtest.h>

#include <csignal>

#include "system_support.hpp"

namespace pma::system_test {
namespace {

// Domain ids: 40..49 for this file; every test has its own.

fs::path reference_scenario() { return source_dir() / "scenarios" / "03_pma_reference_1.yaml"; }

/// `pma <role> --domain <domain> extra...`, its log in `dir`/<log>.
std::unique_ptr<ChildProcess> service(const TestDir& dir, const std::string& role, int domain, const std::string& log,
                                      std::vector<std::string> extra = {}) {
  std::vector<std::string> args{role, "--domain", std::to_string(domain)};
  args.insert(args.end(), extra.begin(), extra.end());
  return start_pma(args, dir.path() / log);
}

/// `pma start` of the reference scenario on `domain` (bounded); its exit code.
int start_run(const TestDir& dir, int domain, const std::string& log, std::vector<std::string> extra = {}) {
  std::vector<std::string> args{"start", reference_scenario().string(), "--domain", std::to_string(domain)};
  args.insert(args.end(), extra.begin(), extra.end());
  return run_pma(args, dir.path() / log, 90s);
}

TEST(Start, LockstepRunsOnRunningServicesAreBitIdenticalToSimulateTwice) {
  TestDir dir;
  const fs::path out = dir.path() / "svc";
  auto plant = service(dir, "plant", 40, "plant.log");
  auto controller = service(dir, "controller", 40, "controller.log");
  auto monitor = service(dir, "monitor", 40, "monitor.log", {"--out", out.string(), "--no-plots", "--no-status"});
  ASSERT_EQ(
      run_pma({"simulate", reference_scenario().string(), "--no-plots", "-q", "--out", (dir.path() / "sim").string()},
              dir.path() / "sim.log"),
      0);
  const std::string sim_csv = slurp(dir.path() / "sim" / "03_pma_reference_1" / "trajectory.csv");
  const double sim_ise = read_json(dir.path() / "sim" / "03_pma_reference_1" / "summary.json")["metrics"]["ise"];
  ASSERT_FALSE(sim_csv.empty());
  // Two runs one after the other on the same services; the discovery window covers their start-up.
  for (const std::string id : {"start_a", "start_b"}) {
    ASSERT_EQ(start_run(dir, 40, id + ".log", {"--run-id", id, "--discovery", "4"}), 0)
        << slurp(dir.path() / (id + ".log"));
    const std::string log = slurp(dir.path() / (id + ".log"));
    EXPECT_NE(log.find("plant=plant-"), std::string::npos) << log;
    EXPECT_NE(log.find("(pid " + std::to_string(plant->pid()) + ")"), std::string::npos) << log;
    EXPECT_NE(log.find(id + " "), std::string::npos) << log;  // the result table's row
    EXPECT_TRUE(slurp(out / id / "trajectory.csv") == sim_csv) << id << ": differs from the in-process run";
    const auto summary = read_json(out / id / "summary.json");
    EXPECT_EQ(summary["metrics"]["ise"].get<double>(), sim_ise) << id;
    EXPECT_EQ(summary["plant_summary"]["ise"].get<double>(), sim_ise) << id;
    EXPECT_EQ(summary["plant_summary"]["status"], "ok") << id;
  }
  // The services served both and are still up.
  EXPECT_TRUE(plant->running());
  EXPECT_TRUE(controller->running());
  EXPECT_TRUE(monitor->running());
  EXPECT_TRUE(monitor->stop(2s));
  EXPECT_TRUE(controller->stop(2s));
  EXPECT_TRUE(plant->stop(2s));
}

TEST(Start, WithNoControllerOnTheDomainExits2NamingTheMissingRole) {
  TestDir dir;
  auto plant = service(dir, "plant", 41, "plant.log");
  const int code = start_run(dir, 41, "start.log", {"--discovery", "2"});
  const std::string log = slurp(dir.path() / "start.log");
  EXPECT_EQ(code, 2) << log;
  EXPECT_NE(log.find("no controller on domain 41 within 2 s serves this run"), std::string::npos) << log;
  EXPECT_NE(log.find("plant plant-"), std::string::npos) << log;  // what it heard instead
  EXPECT_TRUE(plant->running());
  EXPECT_EQ(slurp(plant->log()).find("03_pma_reference_1"), std::string::npos) << "the plant got a START";
  EXPECT_TRUE(plant->stop(2s));
}

TEST(Start, WithTwoPlantsServingTheRunExits2NamingBoth) {
  TestDir dir;
  auto first = service(dir, "plant", 42, "plant1.log");
  auto second = service(dir, "plant", 42, "plant2.log");
  auto controller = service(dir, "controller", 42, "controller.log");
  const int code = start_run(dir, 42, "start.log", {"--discovery", "4"});
  const std::string log = slurp(dir.path() / "start.log");
  EXPECT_EQ(code, 2) << log;
  EXPECT_NE(log.find("2 plants on domain 42"), std::string::npos) << log;
  EXPECT_NE(log.find("(pid " + std::to_string(first->pid()) + ","), std::string::npos) << log;
  EXPECT_NE(log.find("(pid " + std::to_string(second->pid()) + ","), std::string::npos) << log;
  for (ChildProcess* p : {first.get(), second.get()}) {
    EXPECT_EQ(slurp(p->log()).find("03_pma_reference_1"), std::string::npos) << "a plant got a START";
  }
  EXPECT_TRUE(controller->stop(2s));
  EXPECT_TRUE(second->stop(2s));
  EXPECT_TRUE(first->stop(2s));
}

TEST(Start, ARunFilterOnThePlantLeavesOnlyTheOneThatServesTheRun) {
  TestDir dir;
  // The second plant serves only runs of another prefix: it does not count, and START reaches only the first.
  auto first = service(dir, "plant", 44, "plant1.log", {"--run", "filtered"});
  auto second = service(dir, "plant", 44, "plant2.log", {"--run-prefix", "other-"});
  auto controller = service(dir, "controller", 44, "controller.log");
  const int code = start_run(dir, 44, "start.log", {"--run-id", "filtered", "--discovery", "4"});
  const std::string log = slurp(dir.path() / "start.log");
  EXPECT_EQ(code, 0) << log;
  EXPECT_NE(log.find("(pid " + std::to_string(first->pid()) + ")"), std::string::npos) << log;
  EXPECT_NE(slurp(first->log()).find("run filtered: ok after 300 steps"), std::string::npos);
  EXPECT_EQ(slurp(second->log()).find("filtered"), std::string::npos);
  EXPECT_TRUE(controller->stop(2s));
  EXPECT_TRUE(second->stop(2s));
  EXPECT_TRUE(first->stop(2s));
}

TEST(Start, RunBesideARunningPlantServingEveryRunRefusesAndLeavesItUntouched) {
  TestDir dir;
  auto plant = service(dir, "plant", 43, "plant.log");
  // Its health must be on the domain before the run's children come up: wait for it with a short `pma start`,
  // which hears it (and refuses for want of a controller).
  ASSERT_EQ(start_run(dir, 43, "probe.log", {"--discovery", "2"}), 2);
  ASSERT_NE(slurp(dir.path() / "probe.log").find("plant plant-"), std::string::npos);
  const int code = run_pma(
      {"run", reference_scenario().string(), "--domain", "43", "--no-plots", "--out", (dir.path() / "out").string()},
      dir.path() / "run.log", 90s);
  const std::string log = slurp(dir.path() / "run.log");
  EXPECT_EQ(code, 2) << log;
  EXPECT_NE(log.find("refused: already on the domain and serving this run too: plant plant-"), std::string::npos)
      << log;
  EXPECT_NE(log.find("(pid " + std::to_string(plant->pid()) + ", serves '*')"), std::string::npos) << log;
  EXPECT_FALSE(fs::exists(dir.path() / "out" / "03_pma_reference_1" / "summary.json"));
  EXPECT_TRUE(plant->running());
  EXPECT_EQ(slurp(plant->log()).find("03_pma_reference_1"), std::string::npos) << "the other plant got a START";
  EXPECT_TRUE(plant->stop(2s));
}

}  // namespace
}  // namespace pma::system_test
