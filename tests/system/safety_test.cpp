// Loop integrity over the real topics (docs/dds.md, "Claims and command authorisation", "Watchdog and safe
// command"): a controller killed with SIGKILL in a real-time and in a lockstep run, a rogue writer against a
// lockstep run, and the take-over of a real-time run by a second controller. The test plays the orchestrator (and,
// for the rogue, the controller) against real `pma plant` and `pma controller` processes.
#include <gtest/gtest.h>

#include <charconv>
#include <condition_variable>
#include <limits>
#include <map>
#include <mutex>
#include <optional>

#include "dds_support.hpp"
#include "episode/episode.hpp"
#include "idl/pmaPubSubTypes.h"
#include "runtime/peer_gone.hpp"
#include "scenario/scenario.hpp"
#include "system_support.hpp"
#include "transport/dds_node.hpp"

namespace pma::system_test {
namespace {

// Domain ids: 190..199 for this file; every test has its own.
const fs::path kPma1 = source_dir() / "scenarios" / "03_pma_reference_1.yaml";

// Real time: the controller dies mid-run. Three ticks later the plant applies the safe command (zero), publishes
// the state it reaches, and ends the run aborted there; before, it held the dead controller's last command.
TEST(Safety, RealTimeRunWhoseControllerIsKilledEndsAbortedWithTheSafeCommand) {
  TestDir dir;
  const std::string id = "rt_kill";
  auto plant = start_pma({"plant", "--domain", "190", "--run", id}, dir.path() / "plant.log");
  auto controller = start_pma({"controller", "--domain", "190", "--run", id}, dir.path() / "controller.log");
  Observer o(190);
  ASSERT_TRUE(o.episode->matches().wait_for(2, 20s));
  ASSERT_TRUE(o.summary_reader->matches().wait_for(1, 20s));
  const Scenario s = load_scenario(kPma1);  // 300 ticks of 10 ms
  ASSERT_TRUE(o.episode->write(net::episode_start(id, scenario_to_json(s).dump(), false)));
  const std::int64_t at_kill = o.wait_state(60);
  ASSERT_GE(at_kill, 60) << slurp(dir.path() / "plant.log");
  controller->kill();
  const auto summary = o.wait_summary();
  ASSERT_TRUE(summary.has_value()) << slurp(dir.path() / "plant.log");
  plant->stop(5s);

  EXPECT_EQ(std::string(net::to_string(summary->status())), "aborted") << summary->message().to_string();
  const std::int64_t abort = summary->abort_step();
  EXPECT_EQ(abort, static_cast<std::int64_t>(summary->steps()));
  EXPECT_EQ(summary->message().to_string(), "aborted at step " + std::to_string(abort) +
                                                " (t = " + shortest(static_cast<double>(abort) * s.h) +
                                                " s): no command for 3 periods; safe command zero applied");
  EXPECT_EQ(summary->abort_time_s(), static_cast<double>(abort) * s.h);
  // Within a few ticks of the kill; the slack covers this process's own lag in seeing the states.
  EXPECT_GT(abort, at_kill);
  EXPECT_LE(abort, at_kill + 50);
  EXPECT_GE(summary->loop().missing_commands(), 3u);
  EXPECT_LT(abort, s.steps) << "the run would have gone on";
  std::lock_guard lock(o.mutex);
  ASSERT_EQ(o.states.rbegin()->first, abort) << "no state after the abort";
  ASSERT_TRUE(o.states.count(abort) == 1 && o.states.count(abort - 3) == 1);
  // The last state was reached under the safe command; the three before it under the dead controller's last one.
  EXPECT_EQ(o.states[abort].u_applied(), (std::vector<double>{0.0, 0.0}));
  EXPECT_NE(o.states[abort - 1].u_applied(), (std::vector<double>{0.0, 0.0}));
  EXPECT_EQ(o.states[abort - 1].u_applied(), o.states[abort - 2].u_applied());
  EXPECT_EQ(o.states[abort - 2].u_applied(), o.states[abort - 3].u_applied());
  EXPECT_NE(slurp(dir.path() / "plant.log").find("aborted at step " + std::to_string(abort)), std::string::npos);
}

// Lockstep: the controller dies mid-run; the command timeout ends the run aborted at the step it stood at.
TEST(Safety, LockstepRunWhoseControllerIsKilledEndsAbortedAtItsStep) {
  TestDir dir;
  const std::string id = "ls_kill";
  auto plant =
      start_pma({"plant", "--domain", "191", "--run", id, "--command-timeout-ms", "1000"}, dir.path() / "plant.log");
  auto controller = start_pma({"controller", "--domain", "191", "--run", id}, dir.path() / "controller.log");
  Observer o(191);
  ASSERT_TRUE(o.episode->matches().wait_for(2, 20s));
  ASSERT_TRUE(o.summary_reader->matches().wait_for(1, 20s));
  const Scenario s = load_scenario(kPma1);
  ASSERT_TRUE(o.episode->write(start_message(id, s, 100.0)));  // 300 steps at 100 steps/s: 3 s
  const std::int64_t at_kill = o.wait_state(60);
  ASSERT_GE(at_kill, 60) << slurp(dir.path() / "plant.log");
  controller->kill();
  const auto summary = o.wait_summary();
  ASSERT_TRUE(summary.has_value()) << slurp(dir.path() / "plant.log");
  plant->stop(5s);

  EXPECT_EQ(std::string(net::to_string(summary->status())), "aborted") << summary->message().to_string();
  const std::int64_t k = summary->abort_step();
  EXPECT_EQ(k, static_cast<std::int64_t>(summary->steps()));
  EXPECT_GE(k, at_kill);
  EXPECT_LT(k, s.steps);
  // Whichever comes first ends the run, both at the step it stood at: the 1 s command timeout, or the report that
  // the controller's writers are gone (seen here to come sooner than the timeout now and then: the killed process's
  // shared-memory port can be found dead before its liveliness lease lapses).
  const std::string head =
      "aborted at step " + std::to_string(k) + " (t = " + shortest(static_cast<double>(k) * s.h) + " s): ";
  const std::string tail = "; the plant stays at state " + std::to_string(k);
  const std::string timeout = "no command for step " + std::to_string(k) + " within 1000 ms";
  const std::string message = summary->message().to_string();
  ASSERT_TRUE(message.starts_with(head) && message.ends_with(tail)) << message;
  const std::string why = message.substr(head.size(), message.size() - head.size() - tail.size());
  EXPECT_TRUE(why == timeout || (why.starts_with("its controller ") && why.ends_with(std::string(runtime::kPeerGone))))
      << why;
  std::lock_guard lock(o.mutex);
  EXPECT_EQ(o.states.rbegin()->first, k);
}

// The test is the run's controller (its law in-process, claimed as its own participant) and sends, before each
// valid command, every kind of bad one, a duplicate after it; a second participant sends commands with the right
// token; a command goes to a run the plant serves but never started. The trajectory is the clean run's bit for
// bit, and every kind is counted exactly. Paced at 10 steps/s, a duplicate arrives well within its step's 100 ms.
TEST(Safety, RogueCommandsLeaveALockstepRunBitIdenticalAndAreCountedByKind) {
  TestDir dir;
  const std::string id = "rogue";
  auto plant = start_pma({"plant", "--domain", "192", "--run", id, "--run", "ghost"}, dir.path() / "plant.log");
  Scenario s = load_scenario(kPma1, {"t_final=0.1"});  // N = 10
  s.plant.safety.u_max = Eigen::VectorXd::Constant(1, 1e6);
  s.plant.safety.u_limit = runtime::CommandLimit::refuse;
  const std::int64_t n = s.steps;
  ASSERT_EQ(n, 10);

  Observer o(192);
  auto& claims = o.node.make_writer(net::topics::kRunClaim);
  auto& commands = o.node.make_writer(net::topics::kCommand);
  net::DdsNode rogue_node(192, "test-rogue", net::Transport::shm);
  auto& rogue = rogue_node.make_writer(net::topics::kCommand);
  ASSERT_TRUE(o.episode->matches().wait_for(1, 20s));
  ASSERT_TRUE(commands.matches().wait_for(1, 20s) && rogue.matches().wait_for(1, 20s));
  ASSERT_TRUE(o.summary_reader->matches().wait_for(1, 20s));
  constexpr std::uint64_t kToken = 0x5eed;
  ASSERT_TRUE(o.episode->write(start_message(id, s, 10.0)));
  ASSERT_TRUE(claim_as_controller(o.node, claims, id, kToken));

  auto controller = make_controller(s);
  std::vector<double> u(2);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  auto send = [&](net::Writer<msg::Command>& w, const std::string& run, std::int64_t k, std::vector<double> values,
                  std::uint64_t token) {
    msg::Command c;
    c.run_id(run);
    c.step(static_cast<std::uint64_t>(k));
    c.u(std::move(values));
    c.claim_token(token);
    return w.write(c);
  };
  for (std::int64_t k = 0; k < n; ++k) {
    ASSERT_EQ(o.wait_state(k), k) << slurp(dir.path() / "plant.log");
    std::vector<double> xi;
    {
      std::lock_guard lock(o.mutex);
      xi = o.states[k].xi();
    }
    controller->update(k, {s.reference_samples.col(k).data(), 2}, xi, u);
    // Sent before the valid command by the same writer, so they reach the plant while it waits at step k.
    ASSERT_TRUE(send(commands, id, k, u, kToken + 1));            // a token other than the claim's
    ASSERT_TRUE(send(commands, id, k, {nan, 0.0}, kToken));       // not finite
    ASSERT_TRUE(send(commands, id, k, {1.0, 2.0, 3.0}, kToken));  // wrong dimension
    ASSERT_TRUE(send(commands, id, k, {1e308, 0.0}, kToken));     // beyond u_max
    ASSERT_TRUE(send(commands, id, k + 1, u, kToken));            // a future step
    if (k > 0) {                                                  // an old step
      ASSERT_TRUE(send(commands, id, k - 1, u, kToken));
    }
    if (k + 2 < n) {  // another participant, the right token
      ASSERT_TRUE(send(rogue, id, k, u, kToken));
    }
    if (k == 0) {  // a run the plant never started
      ASSERT_TRUE(send(rogue, "ghost", 0, u, kToken));
    }
    ASSERT_TRUE(send(commands, id, k, u, kToken));
    // A duplicate, while the valid command waits for its pace (step 0's pace has come: it is taken at once).
    if (k > 0) {
      ASSERT_TRUE(send(commands, id, k, {0.0, 0.0}, kToken));
    }
  }
  const auto summary = o.wait_summary();
  ASSERT_TRUE(summary.has_value()) << slurp(dir.path() / "plant.log");
  plant->stop(5s);

  EXPECT_EQ(std::string(net::to_string(summary->status())), "ok") << summary->message().to_string();
  const msg::RejectedCommands& r = summary->rejected();
  EXPECT_EQ(r.unauthorised(), static_cast<std::uint64_t>(n + n - 2));
  EXPECT_EQ(r.not_finite(), static_cast<std::uint64_t>(n));
  EXPECT_EQ(r.wrong_dimension(), static_cast<std::uint64_t>(n));
  EXPECT_EQ(r.beyond_u_max(), static_cast<std::uint64_t>(n));
  EXPECT_EQ(r.future_step(), static_cast<std::uint64_t>(n));
  EXPECT_EQ(r.old_step(), static_cast<std::uint64_t>(n - 1));
  EXPECT_EQ(r.duplicate(), static_cast<std::uint64_t>(n - 1));
  EXPECT_EQ(r.unknown_run(), 1u);
  EXPECT_EQ(summary->rejected_samples(), static_cast<std::uint64_t>(8 * n - 3));

  // The in-process twin of the same scenario: the same states, commands and ISE, to the bit.
  DsPlant twin_plant = make_plant(s);
  auto twin_controller = make_controller(s);
  EpisodeOptions options;
  options.divergence_bound = s.plant.divergence_bound;
  const EpisodeResult twin =
      run_episode(twin_plant, *twin_controller, s.reference_samples, *s.schedule, s.target, options);
  EXPECT_EQ(summary->ise(), twin.metrics.ise);
  std::lock_guard lock(o.mutex);
  ASSERT_EQ(o.states.size(), static_cast<std::size_t>(n + 1));
  for (std::int64_t k = 0; k <= n; ++k) {
    const msg::PlantState& st = o.states[k];
    for (Eigen::Index i = 0; i < 2; ++i) {
      EXPECT_EQ(st.xi()[static_cast<std::size_t>(i)], twin.trajectory.xi(i, k)) << "xi, step " << k;
      if (k > 0) {
        EXPECT_EQ(st.u_applied()[static_cast<std::size_t>(i)], twin.trajectory.u(i, k - 1)) << k;
      }
    }
  }
  const std::string log = slurp(dir.path() / "plant.log");
  EXPECT_NE(log.find("command for unknown run 'ghost'"), std::string::npos) << log;
  // Each kind once per run: the first unauthorised command was the foreign token, ahead of the rogue's.
  EXPECT_NE(log.find("command for step 0 rejected (unauthorised source): its token is not the one of the "
                     "controller's claim; further unauthorised source commands of this run are only counted"),
            std::string::npos)
      << log;
  EXPECT_EQ(log.find("command for step 1 rejected (unauthorised"), std::string::npos) << log;
}

// A second controller takes over a live real-time run: the plant switches to it at a tick, the first one stops,
// the run completes, and the summary counts one handover. A take-over of the run once it ended is refused.
TEST(Safety, TakeOverOfARealTimeRunCompletesItWithOneHandover) {
  TestDir dir;
  const std::string id = "handover";
  auto plant = start_pma({"plant", "--domain", "193", "--run", id}, dir.path() / "plant.log");
  auto first = start_pma({"controller", "--domain", "193", "--run", id}, dir.path() / "first.log");
  Observer o(193);
  ASSERT_TRUE(o.episode->matches().wait_for(2, 20s));
  ASSERT_TRUE(o.summary_reader->matches().wait_for(1, 20s));
  // 300 ticks of 30 ms (time scale 3) and a generous watchdog: this test is about the handover, not about a loaded
  // machine's ticks (at 10 ms, late and missing commands on 2 loaded cores made the PMA run diverge once in four).
  Scenario s = load_scenario(kPma1);
  s.plant.safety.command_timeout_periods = 30;
  ASSERT_TRUE(o.episode->write(net::episode_start(id, scenario_to_json(s).dump(), false, 3.0)));
  ASSERT_GE(o.wait_state(30), 30) << slurp(dir.path() / "plant.log");
  auto second = start_pma({"controller", "--domain", "193", "--take-over", id}, dir.path() / "second.log");
  const auto summary = o.wait_summary();
  ASSERT_TRUE(summary.has_value()) << slurp(dir.path() / "plant.log");
  EXPECT_EQ(wait_exit(*second, 20s), 0) << slurp(dir.path() / "second.log");  // it leaves once its run ended

  EXPECT_EQ(std::string(net::to_string(summary->status())), "ok") << summary->message().to_string();
  EXPECT_EQ(summary->handovers(), 1u);
  EXPECT_EQ(summary->steps(), static_cast<std::uint64_t>(s.steps));
  const std::string plant_log = slurp(dir.path() / "plant.log");
  const auto at = plant_log.find("handover at step ");
  ASSERT_NE(at, std::string::npos) << plant_log;
  const std::int64_t step = std::stoll(plant_log.substr(at + 17));
  EXPECT_GT(step, 30);
  EXPECT_NE(slurp(dir.path() / "second.log").find("taken over at step " + std::to_string(step)), std::string::npos)
      << slurp(dir.path() / "second.log");
  EXPECT_NE(slurp(dir.path() / "first.log").find("no longer served here: taken over by"), std::string::npos)
      << slurp(dir.path() / "first.log");

  // The run has ended: a take-over is refused with the reason, and the controller exits 1.
  EXPECT_EQ(run_pma({"controller", "--domain", "193", "--take-over", id}, dir.path() / "late.log", 30s), 1);
  EXPECT_NE(slurp(dir.path() / "late.log").find("take-over of run handover refused: run 'handover' has ended"),
            std::string::npos)
      << slurp(dir.path() / "late.log");
  plant->stop(5s);
  first->stop(5s);
}

// A lockstep run cannot be taken over: the controller refuses at once, naming why.
TEST(Safety, TakeOverOfALockstepRunIsRefused) {
  TestDir dir;
  const std::string id = "lockstep_run";
  auto plant = start_pma({"plant", "--domain", "194", "--run", id}, dir.path() / "plant.log");
  auto first = start_pma({"controller", "--domain", "194", "--run", id}, dir.path() / "first.log");
  Observer o(194);
  ASSERT_TRUE(o.episode->matches().wait_for(2, 20s));
  ASSERT_TRUE(o.episode->write(start_message(id, load_scenario(kPma1), 100.0)));
  ASSERT_GE(o.wait_state(10), 10);
  EXPECT_EQ(run_pma({"controller", "--domain", "194", "--take-over", id}, dir.path() / "second.log", 30s), 1);
  EXPECT_NE(slurp(dir.path() / "second.log")
                .find("refused: run 'lockstep_run' is a lockstep run: only a real-time run can be taken over"),
            std::string::npos)
      << slurp(dir.path() / "second.log");
  const auto summary = o.wait_summary();
  ASSERT_TRUE(summary.has_value());
  EXPECT_EQ(std::string(net::to_string(summary->status())), "ok");
  EXPECT_EQ(summary->handovers(), 0u);
  plant->stop(5s);
  first->stop(5s);
}

}  // namespace
}  // namespace pma::system_test
