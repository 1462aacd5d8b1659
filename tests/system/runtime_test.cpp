// Runtime disturbance injection, runtime gains, the plant's re-validation of every sample, and real-time mode.
#include <gtest/gtest.h>

#include <cmath>
#include <condition_variable>
#include <limits>
#include <map>
#include <mutex>
#include <optional>

#include "controller/core/pma.hpp"
#include "dds_support.hpp"
#include "episode/episode.hpp"
#include "idl/pmaPubSubTypes.h"
#include "scenario/scenario.hpp"
#include "system_support.hpp"
#include "transport/dds_node.hpp"

namespace pma::system_test {
namespace {

// Domain ids: 130..139 for this file.
const fs::path kPma1 = source_dir() / "scenarios" / "03_pma_reference_1.yaml";

/// The plant's log while `pma run` lasts: its logs are staged in OUT/.<run>.logs-<pid>/ until the run ends.
fs::path live_plant_log(const fs::path& out, const ChildProcess& run) {
  return out / (".03_pma_reference_1.logs-" + std::to_string(run.pid())) / "plant.log";
}

/// Waits until the run's plant has published some state (the run is live).
bool run_is_live(const fs::path& plant_log) {
  return eventually([&] { return slurp(plant_log).find("stepping from step 0") != std::string::npos; }, 30s);
}

TEST(Runtime, InjectedDisturbanceIsAppliedAtExactlyItsSteps) {
  TestDir dir;
  // Paced at 50 steps/s, the 300-step run lasts 6 s: time for three `pma disturb`s, each a process that joins the
  // domain, to reach the live run before step 271 on a loaded machine (at 100 steps/s the last came too late).
  auto run = start_pma(
      {"run", kPma1.string(), "--domain", "130", "--pace", "50", "--no-plots", "--out", (dir.path() / "dds").string()},
      dir.path() / "run.log");
  ASSERT_TRUE(run_is_live(live_plant_log(dir.path() / "dds", *run)));
  // Refused by the injector: a strict log of a negative number, naming the step; a window in the past.
  EXPECT_EQ(run_pma({"disturb", "--domain", "130", "--run", "03_pma_reference_1", "--profile", "log", "--window",
                     "2.7:2.8", "--semantics", "strict"},
                    dir.path() / "strict.log", 30s),
            2);
  EXPECT_NE(slurp(dir.path() / "strict.log").find("ln(-2.3506) at step 274 is not real"), std::string::npos)
      << slurp(dir.path() / "strict.log");
  EXPECT_EQ(run_pma({"disturb", "--domain", "130", "--run", "03_pma_reference_1", "--profile", "step", "--window",
                     "0.0:0.05"},
                    dir.path() / "past.log", 30s),
            2);
  EXPECT_NE(slurp(dir.path() / "past.log").find("expected a window in the future"), std::string::npos)
      << slurp(dir.path() / "past.log");
  // Accepted: the paper's log disturbance, later in the run.
  ASSERT_EQ(run_pma({"disturb", "--domain", "130", "--run", "03_pma_reference_1", "--profile", "log", "--window",
                     "2.7:2.8", "--axes", "0,1"},
                    dir.path() / "inject.log", 30s),
            0)
      << slurp(dir.path() / "inject.log");
  ASSERT_EQ(wait_exit(*run, 60s), 0) << slurp(dir.path() / "run.log");

  // The in-process twin has the same disturbance in its scenario.
  ASSERT_EQ(run_pma({"simulate", kPma1.string(), "--no-plots", "-q", "--out", (dir.path() / "sim").string(), "--set",
                     "disturbances=[{profile: log, window: [2.7, 2.8], axes: [0, 1]}]"},
                    dir.path() / "sim.log"),
            0);
  const std::string dds_csv = slurp(dir.path() / "dds" / "03_pma_reference_1" / "trajectory.csv");
  EXPECT_TRUE(dds_csv == slurp(dir.path() / "sim" / "03_pma_reference_1" / "trajectory.csv"));
  EXPECT_NE(dds_csv.find(",1.1,1.1\n"), std::string::npos);  // d_0 = 1.1 on both axes at the first window step
}

TEST(Runtime, GainsAreValidatedAcknowledgedAndAppliedFromTheStatedStep) {
  TestDir dir;
  // Paced at 50 steps/s (6 s): four `pma gains` processes come before step 280, even on a loaded machine.
  auto run = start_pma(
      {"run", kPma1.string(), "--domain", "131", "--pace", "50", "--no-plots", "--out", (dir.path() / "dds").string()},
      dir.path() / "run.log");
  ASSERT_TRUE(run_is_live(live_plant_log(dir.path() / "dds", *run)));
  EXPECT_EQ(run_pma({"gains", "--domain", "131", "--run", "03_pma_reference_1", "--gains", "1", "nan", "100", "0.1"},
                    dir.path() / "nan.log", 30s),
            1);
  EXPECT_NE(slurp(dir.path() / "nan.log").find("REFUSED: PMA: every gain"), std::string::npos)
      << slurp(dir.path() / "nan.log");
  // A gain out of its range is refused live with the words a scenario file gets (the same table).
  EXPECT_EQ(run_pma({"gains", "--domain", "131", "--run", "03_pma_reference_1", "--gains", "1", "20", "100", "-0.1"},
                    dir.path() / "negative.log", 30s),
            1);
  EXPECT_NE(slurp(dir.path() / "negative.log").find("REFUSED: controller.k_beta: expected a number > 0, got -0.1"),
            std::string::npos)
      << slurp(dir.path() / "negative.log");
  EXPECT_EQ(run_pma({"gains", "--domain", "131", "--run", "03_pma_reference_1", "--gains", "1", "20", "100", "0.1",
                     "--from-step", "1"},
                    dir.path() / "past.log", 30s),
            1);
  EXPECT_NE(slurp(dir.path() / "past.log").find("has passed"), std::string::npos) << slurp(dir.path() / "past.log");
  ASSERT_EQ(run_pma({"gains", "--domain", "131", "--run", "03_pma_reference_1", "--gains", "1.5", "25", "100", "0.1",
                     "--from-step", "280"},
                    dir.path() / "gains.log", 30s),
            0)
      << slurp(dir.path() / "gains.log");
  EXPECT_NE(slurp(dir.path() / "gains.log").find("applied from step 280"), std::string::npos);
  ASSERT_EQ(wait_exit(*run, 60s), 0) << slurp(dir.path() / "run.log");

  // Replay in-process with the same switch at step 280: bit-identical states.
  Scenario s = load_scenario(kPma1);
  PmaController controller(2, std::get<PmaParams>(s.controller));
  DsPlant plant = make_plant(s);
  std::vector<double> u(2), d(2, 0.0);
  for (std::int64_t k = 0; k < s.steps; ++k) {
    if (k == 280) controller.set_gains({PmaGains{1.5, 25.0, 100.0, 0.1}});
    controller.update(k, {s.reference_samples.col(k).data(), 2}, plant.state(), u);
    plant.step(u, d);
  }
  // The CSV writes shortest round-trip numbers, so parsing them back gives the exact doubles.
  const std::string csv = slurp(dir.path() / "dds" / "03_pma_reference_1" / "trajectory.csv");
  std::stringstream last_row(csv.substr(csv.rfind("\n300,") + 1));
  std::vector<double> cells;
  for (std::string cell; std::getline(last_row, cell, ',');) cells.push_back(std::stod(cell));
  ASSERT_GE(cells.size(), 4u);
  EXPECT_EQ(cells[2], plant.state()[0]);
  EXPECT_EQ(cells[3], plant.state()[1]);
  // ...and different from the run without the gains change.
  ASSERT_EQ(run_pma({"simulate", kPma1.string(), "--no-plots", "-q", "--out", (dir.path() / "sim").string()},
                    dir.path() / "sim.log"),
            0);
  EXPECT_FALSE(csv == slurp(dir.path() / "sim" / "03_pma_reference_1" / "trajectory.csv"));
}

/// The test itself plays the orchestrator and the controller against a real plant process, to send what no
/// well-behaved participant would: a command of the wrong dimension, a NaN command, a bad injection.
TEST(Runtime, PlantRejectsBadSamplesWithAReasonAndACounter) {
  TestDir dir;
  auto plant = start_pma({"plant", "--domain", "132", "--run", "bad_inputs"}, dir.path() / "plant.log");
  net::DdsNode node(132, "test-controller", net::Transport::shm);
  std::mutex m;
  std::condition_variable cv;
  std::map<std::uint64_t, msg::PlantState> states;
  std::optional<msg::EpisodeSummary> summary;
  std::optional<msg::DisturbanceAck> ack;
  auto& episode = node.make_writer(net::topics::kEpisode);
  auto& command = node.make_writer(net::topics::kCommand);
  auto& claims = node.make_writer(net::topics::kRunClaim);
  auto& inject = node.make_writer(net::topics::kDisturbance);
  node.make_reader(net::topics::kState, [&](const msg::PlantState& s) {
    std::lock_guard lock(m);
    states[s.step()] = s;
    cv.notify_all();
  });
  // A controller reads the reference too; the plant waits for that match before step 0.
  node.make_reader(net::topics::kReference, [](const msg::ReferenceSample&) {});
  node.make_reader(net::topics::kSummary, [&](const msg::EpisodeSummary& s) {
    std::lock_guard lock(m);
    summary = s;
    cv.notify_all();
  });
  node.make_reader(net::topics::kDisturbanceAck, [&](const msg::DisturbanceAck& a) {
    std::lock_guard lock(m);
    ack = a;
    cv.notify_all();
  });
  ASSERT_TRUE(command.matches().wait_for(1, 20s));
  Scenario s = load_scenario_text("name: bad_inputs\nt_final: 0.05\ncontroller: {type: open_loop}\n", "bad_inputs");
  ASSERT_TRUE(episode.write(start_message("bad_inputs", s)));
  ASSERT_TRUE(claim_as_controller(node, claims, "bad_inputs", 7));

  auto wait_state = [&](std::uint64_t k) {
    std::unique_lock lock(m);
    return cv.wait_for(lock, 20s, [&] { return states.count(k) != 0; });
  };
  auto send = [&](std::uint64_t k, std::vector<double> u) {
    msg::Command c;
    c.run_id("bad_inputs");
    c.step(k);
    c.u(std::move(u));
    c.claim_token(7);
    ASSERT_TRUE(command.write(c));
  };
  ASSERT_TRUE(wait_state(0));
  // A bad injection: NaN values, and one of the wrong dimension.
  msg::DisturbanceInjection bad;
  bad.run_id("bad_inputs");
  bad.injection_id(7);
  bad.profile("values");
  bad.first_step(3);
  bad.last_step(3);
  bad.dim(2);
  bad.values({std::numeric_limits<double>::quiet_NaN(), 0.0});
  ASSERT_TRUE(inject.write(bad));
  {
    std::unique_lock lock(m);
    ASSERT_TRUE(cv.wait_for(lock, 20s, [&] { return ack.has_value(); }));
    EXPECT_FALSE(ack->accepted());
    EXPECT_NE(ack->reason().to_string().find("not finite"), std::string::npos) << ack->reason().to_string();
  }
  // Rejected, and neither steps the plant nor replaces the valid command that follows.
  send(0, {1.0, 2.0, 3.0});                                 // wrong dimension
  send(0, {std::numeric_limits<double>::infinity(), 0.0});  // non-finite
  for (std::uint64_t k = 0; k < 5; ++k) {
    send(k, {0.0, 0.0});
    if (k < 4) {
      ASSERT_TRUE(wait_state(k + 1));
    }
  }
  std::unique_lock lock(m);
  ASSERT_TRUE(cv.wait_for(lock, 20s, [&] { return summary.has_value(); }));
  EXPECT_EQ(std::string(net::to_string(summary->status())), "ok");
  EXPECT_EQ(summary->rejected_samples(), 2u);
  EXPECT_EQ(summary->rejected().wrong_dimension(), 1u);
  EXPECT_EQ(summary->rejected().not_finite(), 1u);
  EXPECT_EQ(summary->rejected_injections(), 1u);
  // Nothing bad was applied: with u = 0 the state follows the open loop exactly.
  EXPECT_EQ(states[1].u_applied(), (std::vector<double>{0.0, 0.0}));
  EXPECT_TRUE(std::isfinite(states[4].xi()[0]));
  lock.unlock();
  plant->stop(5s);
  const std::string log = slurp(dir.path() / "plant.log");
  EXPECT_NE(log.find("command for step 0 rejected (wrong dimension): command u has dimension 3, expected 2"),
            std::string::npos)
      << log;
  EXPECT_NE(log.find("command for step 0 rejected (not finite): command u[0] is not finite"), std::string::npos) << log;
}

// Lockstep: a controller that stops answering aborts the run command_timeout after the last command it sent.
TEST(Runtime, LockstepRunAbortsWhenTheControllerFallsSilent) {
  TestDir dir;
  auto plant = start_pma({"plant", "--domain", "134", "--run", "silent", "--command-timeout-ms", "400"},
                         dir.path() / "plant.log");
  net::DdsNode node(134, "test-controller", net::Transport::shm);
  std::mutex m;
  std::condition_variable cv;
  std::map<std::uint64_t, std::chrono::steady_clock::time_point> states;
  std::optional<msg::EpisodeSummary> summary;
  std::chrono::steady_clock::time_point summary_time;
  auto& episode = node.make_writer(net::topics::kEpisode);
  auto& command = node.make_writer(net::topics::kCommand);
  auto& claims = node.make_writer(net::topics::kRunClaim);
  node.make_reader(net::topics::kState, [&](const msg::PlantState& s) {
    std::lock_guard lock(m);
    states[s.step()] = std::chrono::steady_clock::now();
    cv.notify_all();
  });
  node.make_reader(net::topics::kSummary, [&](const msg::EpisodeSummary& s) {
    std::lock_guard lock(m);
    summary = s;
    summary_time = std::chrono::steady_clock::now();
    cv.notify_all();
  });
  ASSERT_TRUE(command.matches().wait_for(1, 20s));
  const Scenario s = load_scenario_text("name: silent\nt_final: 0.1\ncontroller: {type: open_loop}\n", "silent");
  ASSERT_TRUE(episode.write(start_message("silent", s)));
  ASSERT_TRUE(claim_as_controller(node, claims, "silent", 9));
  std::unique_lock lock(m);
  for (std::uint64_t k = 0; k < 3; ++k) {  // answers steps 0, 1 and 2, then nothing
    ASSERT_TRUE(cv.wait_for(lock, 20s, [&] { return states.count(k) != 0; })) << "state " << k;
    msg::Command c;
    c.run_id("silent");
    c.step(k);
    c.u({0.0, 0.0});
    c.claim_token(9);
    ASSERT_TRUE(command.write(c));
  }
  ASSERT_TRUE(cv.wait_for(lock, 20s, [&] { return summary.has_value(); }));
  EXPECT_EQ(std::string(net::to_string(summary->status())), "aborted");
  EXPECT_EQ(summary->message().to_string(),
            "aborted at step 3 (t = 0.03 s): no command for step 3 within 400 ms; the plant stays at state 3");
  EXPECT_EQ(summary->steps(), 3u);
  EXPECT_EQ(summary->abort_step(), 3);
  ASSERT_EQ(states.count(3), 1u);
  EXPECT_EQ(states.count(4), 0u);
  // Counted from the last step: both arrival times are this process's; 100 ms for a late delivery of state 3.
  EXPECT_GE(summary_time - states[3], 300ms);
  lock.unlock();
  plant->stop(5s);
}

TEST(Runtime, RealTimeModeReportsLoopStatistics) {
  TestDir dir;
  // 1 s of wall clock: 100 steps of h = 0.01.
  ASSERT_EQ(run_pma({"run", kPma1.string(), "--domain", "133", "--mode", "realtime", "--set", "t_final=1.0",
                     "--no-plots", "--out", (dir.path() / "dds").string()},
                    dir.path() / "run.log"),
            0)
      << slurp(dir.path() / "run.log");
  const auto summary = read_json(dir.path() / "dds" / "03_pma_reference_1" / "summary.json");
  const auto& loop = summary["plant_summary"]["loop"];
  EXPECT_NEAR(loop["period_mean_us"].get<double>(), 10000.0, 1500.0);
  EXPECT_GE(loop["period_max_us"].get<double>(), loop["period_p99_us"].get<double>());
  EXPECT_GE(loop["period_p99_us"].get<double>(), loop["period_p50_us"].get<double>());
  EXPECT_NEAR(loop["period_p50_us"].get<double>(), 10000.0, 1500.0);
  EXPECT_GE(loop["period_p99_us"].get<double>(), 0.0);
  EXPECT_LT(loop["jitter_mean_us"].get<double>(), 5000.0);
  EXPECT_GT(loop["exec_mean_us"].get<double>(), 0.0);
  // On an idle machine commands come back in ~0.1 ms of a 10 ms period: at most a few are missing.
  EXPECT_LE(loop["missing_commands"].get<double>(), 10.0);
  EXPECT_LT(summary["metrics"]["ise"].get<double>(), 0.07);  // tracking works (open loop: 0.725 over 3 s)
  EXPECT_NE(slurp(dir.path() / "run.log").find("jitter"), std::string::npos);
}

}  // namespace
}  // namespace pma::system_test
