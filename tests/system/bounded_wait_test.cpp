// Every participant leaves within 2 s of SIGTERM whatever it waits for (README.md, "Exit status"; docs/dds.md,
// "Bounded waits"): each kind is started alone on a domain of its own, made to wait for a peer that never comes,
// and sent SIGTERM. `pma optimize --workers 0` with no worker gives up after --worker-wait.
#include <gtest/gtest.h>

#include <csignal>
#include <fstream>

#include "dds_support.hpp"
#include "optimizer/output/campaign_store.hpp"
#include "scenario/scenario.hpp"
#include "system_support.hpp"

namespace pma::system_test {
namespace {

// Domain ids: 200..204, 212..214, 227 and 228 for this file; every test has its own.
const fs::path kPma1 = source_dir() / "scenarios" / "03_pma_reference_1.yaml";

/// What the product promises: every process stops within 2 s of SIGTERM.
constexpr auto kPromise = 2s;

/// Starts `pma args...` with SIGTERM ignored, as a container's PID 1 has it (the kernel does not end PID 1 by a
/// signal it has no handler for): only a process that installs its own handler leaves on SIGTERM.
std::unique_ptr<ChildProcess> start_like_pid1(const std::vector<std::string>& args, const fs::path& log) {
  struct sigaction ignore {};
  struct sigaction previous {};
  ignore.sa_handler = SIG_IGN;
  sigemptyset(&ignore.sa_mask);
  ::sigaction(SIGTERM, &ignore, &previous);
  auto p = start_pma(args, log);
  ::sigaction(SIGTERM, &previous, nullptr);
  return p;
}

bool log_has(const ChildProcess& p, const std::string& text) { return slurp(p.log()).find(text) != std::string::npos; }

std::string seconds_text(std::chrono::steady_clock::duration d) {
  return std::to_string(std::chrono::duration<double>(d).count()) + " s";
}

/// A minimal campaign: one study of one evaluation, no local worker.
fs::path write_campaign(const fs::path& dir, const std::string& name) {
  const fs::path file = dir / (name + ".yaml");
  std::ofstream out(file);
  out << "campaign: {name: " << name << ", workers: 0, worker_timeout: 1.0, request_timeout: 20, capacity: 1}\n"
      << "defaults:\n"
      << "  scenario: " << kPma1.string() << "\n"
      << "  backend: inproc\n"
      << "  optimizer: {max_evaluations: 2}\n"
      << "studies:\n"
      << "  - name: sbplx\n"
      << "    algorithm: LN_SBPLX\n";
  return file;
}

// The plant of a started run waits for its controller's claim (the match timeout, 15 s): SIGTERM ends the run
// `stopped` at once, its summary published.
TEST(BoundedWait, PlantWaitingForItsControllerLeavesOnSigterm) {
  TestDir dir;
  const std::string id = "bw_plant";
  auto plant = start_like_pid1({"plant", "--domain", "200", "--run", id}, dir.path() / "plant.log");
  Observer o(200);
  ASSERT_TRUE(o.episode->matches().wait_for(1, 20s));
  ASSERT_TRUE(o.summary_reader->matches().wait_for(1, 20s));
  ASSERT_TRUE(o.episode->write(start_message(id, load_scenario(kPma1))));
  ASSERT_TRUE(eventually([&] { return log_has(*plant, "waiting for its controller's claim"); }, 20s))
      << slurp(plant->log());
  const auto took = time_to_leave(*plant);
  EXPECT_LE(took, kPromise) << seconds_text(took) << "\n" << slurp(plant->log());
  const auto summary = o.wait_summary_of(id, 5s);
  ASSERT_TRUE(summary.has_value()) << slurp(plant->log());
  EXPECT_EQ(std::string(net::to_string(summary->status())), "stopped") << summary->message().to_string();
}

// The controller of a started run whose plant never comes: it waits for the plant's answer to its claim.
TEST(BoundedWait, ControllerWaitingForItsPlantLeavesOnSigterm) {
  TestDir dir;
  const std::string id = "bw_controller";
  auto controller = start_like_pid1({"controller", "--domain", "201", "--run", id}, dir.path() / "controller.log");
  Observer o(201);
  ASSERT_TRUE(o.episode->matches().wait_for(1, 20s));
  ASSERT_TRUE(o.episode->write(start_message(id, load_scenario(kPma1))));
  ASSERT_TRUE(eventually([&] { return log_has(*controller, id); }, 20s)) << slurp(controller->log());
  const auto took = time_to_leave(*controller);
  EXPECT_LE(took, kPromise) << seconds_text(took) << "\n" << slurp(controller->log());
}

// The monitor of a started run whose plant never comes.
TEST(BoundedWait, MonitorWaitingForItsPlantLeavesOnSigterm) {
  TestDir dir;
  const std::string id = "bw_monitor";
  auto monitor = start_like_pid1({"monitor", "--domain", "202", "--out", (dir.path() / "out").string(), "--no-plots"},
                                 dir.path() / "monitor.log");
  Observer o(202);
  ASSERT_TRUE(o.episode->matches().wait_for(1, 20s));
  ASSERT_TRUE(o.episode->write(start_message(id, load_scenario(kPma1))));
  ASSERT_TRUE(eventually([&] { return log_has(*monitor, id); }, 20s)) << slurp(monitor->log());
  const auto took = time_to_leave(*monitor);
  EXPECT_LE(took, kPromise) << seconds_text(took) << "\n" << slurp(monitor->log());

  // --ready-after-plant: still joining the domain, waiting (up to 30 s) for a plant to match.
  auto joining = start_like_pid1(
      {"monitor", "--domain", "228", "--out", (dir.path() / "out228").string(), "--no-plots", "--ready-after-plant"},
      dir.path() / "joining.log");
  std::this_thread::sleep_for(1500ms);
  ASSERT_TRUE(joining->running()) << slurp(joining->log());
  const auto took_joining = time_to_leave(*joining);
  EXPECT_LE(took_joining, kPromise) << seconds_text(took_joining) << "\n" << slurp(joining->log());
}

// A worker with no campaign on the domain, once serving, and one still checking that its name is free.
TEST(BoundedWait, WorkerLeavesOnSigtermWhileIdleAndWhileCheckingItsName) {
  TestDir dir;
  auto idle = start_like_pid1({"worker", "--domain", "203", "--name", "bw-idle"}, dir.path() / "idle.log");
  ASSERT_TRUE(eventually([&] { return log_has(*idle, "worker bw-idle: domain 203"); }, 20s)) << slurp(idle->log());
  const auto took = time_to_leave(*idle);
  EXPECT_LE(took, kPromise) << seconds_text(took) << "\n" << slurp(idle->log());

  auto checking = start_like_pid1({"worker", "--domain", "212", "--name", "bw-checking", "--name-check", "30"},
                                  dir.path() / "checking.log");
  ASSERT_TRUE(eventually([&] { return log_has(*checking, "checking that no live worker is named bw-checking"); }, 20s))
      << slurp(checking->log());
  const auto took_checking = time_to_leave(*checking);
  EXPECT_LE(took_checking, kPromise) << seconds_text(took_checking) << "\n" << slurp(checking->log());
}

// `pma optimize --workers 0` with no worker: SIGTERM while it waits, and, alone, the bound of --worker-wait, after
// which it fails (exit 1) with its database intact, so that --resume continues it.
TEST(BoundedWait, OptimizeWithoutWorkersLeavesOnSigtermAndGivesUpAfterTheWorkerWait) {
  TestDir dir;
  const fs::path out = dir.path() / "out";
  auto waiting = start_like_pid1({"optimize", write_campaign(dir.path(), "bw_sigterm").string(), "--workers", "0",
                                  "--domain", "204", "--out", out.string(), "--no-plots", "-q"},
                                 dir.path() / "sigterm.log");
  ASSERT_TRUE(eventually([&] { return log_has(*waiting, "waiting for workers"); }, 20s)) << slurp(waiting->log());
  const auto took = time_to_leave(*waiting);
  EXPECT_LE(took, kPromise) << seconds_text(took) << "\n" << slurp(waiting->log());

  const fs::path log = dir.path() / "gives_up.log";
  const auto started = std::chrono::steady_clock::now();
  const int code = run_pma({"optimize", write_campaign(dir.path(), "bw_wait").string(), "--workers", "0", "--domain",
                            "204", "--out", out.string(), "--no-plots", "-q", "--worker-wait", "2"},
                           log, 60s);
  const auto took_waiting = std::chrono::steady_clock::now() - started;
  EXPECT_EQ(code, 1) << slurp(log);
  EXPECT_NE(slurp(log).find("no worker joined domain 204 within 2 s"), std::string::npos) << slurp(log);
  EXPECT_GE(took_waiting, 2s);
  const fs::path db = out / "bw_wait_campaign" / "campaign.sqlite";
  ASSERT_TRUE(fs::exists(db)) << slurp(log);
  EXPECT_EQ(optimizer::CampaignStore::open(db).evaluation_count(), 0);
  EXPECT_NE(slurp(log).find("pma optimize --resume " + (out / "bw_wait_campaign").string()), std::string::npos)
      << slurp(log);
}

// `pma disturb` and `pma gains` for a run nobody serves: each waits for its run (its START, its controller).
TEST(BoundedWait, DisturbAndGainsWaitingForTheirRunLeaveOnSigterm) {
  TestDir dir;
  auto disturb = start_like_pid1({"disturb", "--domain", "213", "--run", "bw_nobody", "--profile", "step", "--window",
                                  "1.0:1.1", "--amplitude", "1", "--timeout-ms", "30000"},
                                 dir.path() / "disturb.log");
  auto gains = start_like_pid1(
      {"gains", "--domain", "214", "--run", "bw_nobody", "--gains", "1", "1", "1", "1", "--timeout-ms", "30000"},
      dir.path() / "gains.log");
  // Nothing to wait for in their logs: each has joined its domain once it is past its start-up.
  std::this_thread::sleep_for(1s);
  ASSERT_TRUE(disturb->running()) << slurp(disturb->log());
  ASSERT_TRUE(gains->running()) << slurp(gains->log());
  const auto took_disturb = time_to_leave(*disturb);
  const auto took_gains = time_to_leave(*gains);
  EXPECT_LE(took_disturb, kPromise) << seconds_text(took_disturb) << "\n" << slurp(disturb->log());
  EXPECT_LE(took_gains, kPromise) << seconds_text(took_gains) << "\n" << slurp(gains->log());
}

// `pma run` while its participants start and its run begins (paced: it lasts 6 s).
TEST(BoundedWait, RunLeavesOnSigterm) {
  TestDir dir;
  auto run = start_like_pid1(
      {"run", kPma1.string(), "--domain", "227", "--pace", "50", "--out", (dir.path() / "out").string(), "--no-plots"},
      dir.path() / "run.log");
  std::this_thread::sleep_for(1500ms);
  ASSERT_TRUE(run->running()) << slurp(run->log());
  const auto took = time_to_leave(*run);
  EXPECT_LE(took, kPromise) << seconds_text(took) << "\n" << slurp(run->log());
}

}  // namespace
}  // namespace pma::system_test
