// Bad input over the real topics (docs/dds.md, "Claims and command authorisation", "Runtime disturbances and
// gains"): the test sends bad commands, disturbance injections, gains updates, states and STARTs to real `pma plant`
// and `pma controller` processes during lockstep runs. Each bad sample is rejected with a logged reason, counted
// where its receiver keeps its record (the plant's summary, the controller's `done` health), and the run's
// trajectory is the in-process simulation's of the same scenario, bit for bit. The rest of the command matrix
// (another token or participant, NaN, wrong dimension, beyond u_max, old, duplicate and future steps, an unknown
// run) is Safety.RogueCommandsLeaveALockstepRunBitIdenticalAndAreCountedByKind in safety_test.cpp.
#include <gtest/gtest.h>

#include <charconv>
#include <limits>
#include <map>
#include <mutex>
#include <optional>

#include "dds_support.hpp"
#include "episode/episode.hpp"
#include "idl/pmaPubSubTypes.h"
#include "scenario/scenario.hpp"
#include "system_support.hpp"
#include "transport/dds_node.hpp"

namespace pma::system_test {
namespace {

// Domain ids: 230..239 for this file; every test has its own.
const fs::path kPma1 = source_dir() / "scenarios" / "03_pma_reference_1.yaml";
constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

/// The shortest text of x, as the participants write numbers in their reasons.
std::string shortest(double x) {
  char text[32];
  const auto [end, error] = std::to_chars(text, text + sizeof text, x);
  return error == std::errc{} ? std::string(text, end) : std::string("?");
}

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

msg::Command command(const std::string& run, std::int64_t k, std::vector<double> u, std::uint64_t token) {
  msg::Command c;
  c.run_id(run);
  c.step(static_cast<std::uint64_t>(k));
  c.u(std::move(u));
  c.claim_token(token);
  return c;
}

/// The in-process twin of the scenario (run_episode, as `pma simulate`).
EpisodeResult twin_of(const Scenario& s) {
  DsPlant plant = make_plant(s);
  auto controller = make_controller(s);
  EpisodeOptions options;
  options.divergence_bound = s.plant.divergence_bound;
  return run_episode(plant, *controller, s.reference_samples, *s.schedule, s.target, options);
}

/// Every state the plant published for steps 0..last is the twin's, bit for bit: xi, and the u and d that reached it.
void expect_twin_trajectory(Observer& o, const EpisodeResult& twin, std::int64_t last) {
  std::lock_guard lock(o.mutex);
  ASSERT_EQ(o.states.size(), static_cast<std::size_t>(last + 1));
  for (std::int64_t k = 0; k <= last; ++k) {
    const msg::PlantState& st = o.states[k];
    ASSERT_EQ(st.xi().size(), 2u) << k;
    for (Eigen::Index i = 0; i < 2; ++i) {
      const auto j = static_cast<std::size_t>(i);
      EXPECT_EQ(st.xi()[j], twin.trajectory.xi(i, k)) << "xi, step " << k;
      if (k > 0) {
        EXPECT_EQ(st.u_applied()[j], twin.trajectory.u(i, k - 1)) << "u, step " << k;
        EXPECT_EQ(st.d_applied()[j], twin.trajectory.d(i, k - 1)) << "d, step " << k;
      }
    }
  }
}

/// The controller's `done` report of a run: its detail is the run's bad-input record (runtime/state_intake.hpp).
class ControllerRecord {
 public:
  explicit ControllerRecord(net::DdsNode& node) {
    node.make_reader(net::topics::kHealth, [this](const msg::ParticipantHealth& h) {
      if (h.role() != msg::ROLE_CONTROLLER || h.state() != msg::PARTICIPANT_DONE) return;
      std::lock_guard lock(mutex_);
      done_[h.run_id().to_string()] = h.detail().to_string();
      changed_.notify_all();
    });
  }
  std::string wait(const std::string& run, std::chrono::milliseconds timeout = 20s) {
    std::unique_lock lock(mutex_);
    changed_.wait_for(lock, timeout, [&] { return done_.count(run) == 1; });
    return done_.count(run) == 1 ? done_[run] : "(no done report of run " + run + ")";
  }

 private:
  std::mutex mutex_;
  std::condition_variable changed_;
  std::map<std::string, std::string> done_;
};

/// Acks keyed by their id, of one topic (pma/disturbance_ack, pma/gains_ack).
template <class Ack>
class Acks {
 public:
  Acks(net::DdsNode& node, const auto& topic) {
    reader_ = &node.make_reader(topic, [this](const Ack& a) {
      std::lock_guard lock(mutex_);
      acks_[id_of(a)] = a;
      changed_.notify_all();
    });
  }
  /// Waits until `n` acks arrived (bounded); returns them by id.
  std::map<std::uint32_t, Ack> wait(std::size_t n, std::chrono::milliseconds timeout = 10s) {
    std::unique_lock lock(mutex_);
    changed_.wait_for(lock, timeout, [&] { return acks_.size() >= n; });
    return acks_;
  }
  net::Reader<Ack>* reader_ = nullptr;

 private:
  static std::uint32_t id_of(const msg::DisturbanceAck& a) { return a.injection_id(); }
  static std::uint32_t id_of(const msg::GainsAck& a) { return a.request_id(); }
  std::mutex mutex_;
  std::condition_variable changed_;
  std::map<std::uint32_t, Ack> acks_;
};

// Commands of the authorised source: +Inf and -Inf are rejected as not finite, and 1e308 as beyond u_max (refuse).
// Each is counted, and the run is the clean one.
// (Then) without plant.safety.u_max, 1e308 is what happens to a finite command within no bound: see the second run.
TEST(BadInput, InfiniteAndHugeCommandsAreRejectedCountedAndNeverApplied) {
  TestDir dir;
  const std::string id = "inf_commands";
  auto plant = start_pma({"plant", "--domain", "230", "--run", id, "--run", "huge_command"}, dir.path() / "plant.log");
  Scenario s = load_scenario(kPma1, {"t_final=0.1"});  // N = 10
  s.plant.safety.u_max = Eigen::VectorXd::Constant(1, 1e6);
  s.plant.safety.u_limit = runtime::CommandLimit::refuse;
  const std::int64_t n = s.steps;
  Observer o(230);
  auto& claims = o.node.make_writer(net::topics::kRunClaim);
  auto& commands = o.node.make_writer(net::topics::kCommand);
  ASSERT_TRUE(o.episode->matches().wait_for(1, 20s) && commands.matches().wait_for(1, 20s));
  ASSERT_TRUE(o.summary_reader->matches().wait_for(1, 20s));
  constexpr std::uint64_t kToken = 0xbad;
  ASSERT_TRUE(o.episode->write(start_message(id, s)));  // unpaced: the valid command steps at once
  ASSERT_TRUE(claim_as_controller(o.node, claims, id, kToken));
  auto controller = make_controller(s);
  std::vector<double> u(2);
  for (std::int64_t k = 0; k < n; ++k) {
    ASSERT_EQ(o.wait_state(k), k) << slurp(dir.path() / "plant.log");
    std::vector<double> xi;
    {
      std::lock_guard lock(o.mutex);
      xi = o.states[k].xi();
    }
    controller->update(k, {s.reference_samples.col(k).data(), 2}, xi, u);
    // One writer, reliable: they reach the plant in this order, while it waits at step k.
    ASSERT_TRUE(commands.write(command(id, k, {kInf, 0.0}, kToken)));
    ASSERT_TRUE(commands.write(command(id, k, {0.0, -kInf}, kToken)));
    ASSERT_TRUE(commands.write(command(id, k, {0.0, 1e308}, kToken)));
    ASSERT_TRUE(commands.write(command(id, k, u, kToken)));
  }
  const auto summary = o.wait_summary_of(id);
  ASSERT_TRUE(summary.has_value()) << slurp(dir.path() / "plant.log");
  EXPECT_EQ(std::string(net::to_string(summary->status())), "ok") << summary->message().to_string();
  EXPECT_EQ(summary->rejected().not_finite(), static_cast<std::uint64_t>(2 * n));
  EXPECT_EQ(summary->rejected().beyond_u_max(), static_cast<std::uint64_t>(n));
  EXPECT_EQ(summary->rejected_samples(), static_cast<std::uint64_t>(3 * n));
  const EpisodeResult twin = twin_of(s);
  EXPECT_EQ(summary->ise(), twin.metrics.ise);
  expect_twin_trajectory(o, twin, n);
  const std::string log = slurp(dir.path() / "plant.log");
  EXPECT_TRUE(contains(log, "command for step 0 rejected (not finite): command u[0] is not finite (inf)")) << log;
  EXPECT_TRUE(contains(log, "command for step 0 rejected (beyond u_max): u[1] = 1e+308 is beyond u_max 1e+06")) << log;

  // Without plant.safety.u_max, 1e308 is a finite command within no bound: it is no bad sample but the command,
  // and the plant applies it. The state it reaches is beyond the divergence bound, so the run ends diverged at that
  // step (as run_episode would), never ok; the states before it are the clean run's.
  const std::string huge = "huge_command";
  s = load_scenario(kPma1, {"t_final=0.1"});
  ASSERT_EQ(s.plant.safety.u_max.size(), 0);
  {
    std::lock_guard lock(o.mutex);
    o.states.clear();
  }
  ASSERT_TRUE(o.episode->write(start_message(huge, s)));
  ASSERT_TRUE(claim_as_controller(o.node, claims, huge, kToken));
  controller = make_controller(s);
  for (std::int64_t k = 0; k <= 2; ++k) {
    ASSERT_EQ(o.wait_state(k), k) << slurp(dir.path() / "plant.log");
    std::vector<double> xi;
    {
      std::lock_guard lock(o.mutex);
      xi = o.states[k].xi();
    }
    controller->update(k, {s.reference_samples.col(k).data(), 2}, xi, u);
    ASSERT_TRUE(commands.write(command(huge, k, k == 2 ? std::vector<double>{1e308, 0.0} : u, kToken)));
  }
  const auto diverged = o.wait_summary_of(huge);
  ASSERT_TRUE(diverged.has_value()) << slurp(dir.path() / "plant.log");
  plant->stop(5s);
  EXPECT_EQ(std::string(net::to_string(diverged->status())), "diverged");
  EXPECT_EQ(diverged->message().to_string(), "state diverged at step 3");
  EXPECT_EQ(diverged->steps(), 2u);
  EXPECT_EQ(diverged->rejected_samples(), 0u);
  expect_twin_trajectory(o, twin_of(s), 2);
}

// One run of the real plant and controller, and bad samples of both runtime inputs:
// - injections on pma/disturbance: each bad one is refused with its reason in the ack and the plant's log, counted in
//   rejected_injections (one for a run the plant serves but never started), and never applied;
// - gains updates on pma/gains: each bad one is refused with its reason in the ack and the controller's log, counted
//   in its record (the detail of its `done` report), and the run keeps its gains. No gain's range has an upper bound
//   (docs/parameters.md: each is "> 0"), so 1e308 is a valid gain, not sent here.
// The trajectory is the clean run's.
TEST(BadInput, BadInjectionsAndGainsAreRefusedWithTheirReasonCountedAndNeverApplied) {
  TestDir dir;
  const std::string id = "bad_inputs";
  auto plant = start_pma({"plant", "--domain", "231", "--run", id, "--run", "ghost"}, dir.path() / "plant.log");
  auto controller =
      start_pma({"controller", "--domain", "231", "--run", id, "--run", "ghost"}, dir.path() / "controller.log");
  const Scenario s = load_scenario(kPma1, {"t_final=0.3"});  // N = 30
  const std::int64_t n = s.steps;
  Observer o(231);
  ControllerRecord record(o.node);
  auto& injections = o.node.make_writer(net::topics::kDisturbance);
  Acks<msg::DisturbanceAck> acks(o.node, net::topics::kDisturbanceAck);
  auto& gains = o.node.make_writer(net::topics::kGains);
  Acks<msg::GainsAck> gains_acks(o.node, net::topics::kGainsAck);
  ASSERT_TRUE(o.episode->matches().wait_for(2, 20s) && injections.matches().wait_for(1, 20s));
  ASSERT_TRUE(gains.matches().wait_for(1, 20s) && gains_acks.reader_->matches().wait_for(1, 20s));
  ASSERT_TRUE(o.summary_reader->matches().wait_for(1, 20s) && acks.reader_->matches().wait_for(1, 20s));
  ASSERT_TRUE(o.episode->write(start_message(id, s, 20.0)));         // 1.5 s: every ack comes well before step 25
  ASSERT_GE(o.wait_state(2), 2) << slurp(dir.path() / "plant.log");  // the controller answered steps 0 and 1

  struct Bad {
    std::string run;
    std::int64_t first, last;
    std::uint32_t dim;
    std::vector<double> values;
    std::string reason;  // the ack's; empty: checked apart
  };
  const std::string largest = shortest(s.plant.divergence_bound / s.h);
  const std::vector<Bad> bad = {
      {id, 28, 28, 2, {kNan, 0.0}, "value for step 28, axis 0 is not finite"},
      {id, 28, 28, 2, {0.0, kInf}, "value for step 28, axis 1 is not finite"},
      {id, 27, 28, 2, {0.0, 0.0, -kInf, 0.0}, "value for step 28, axis 0 is not finite"},
      {id, 28, 28, 2, {1e308, 0.0}, "value for step 28, axis 0 is 1e+308, beyond divergence_bound / h = " + largest},
      {id, 28, 28, 3, {0.0, 0.0, 0.0}, "dimension 3, the run has 2"},
      {id, 28, 28, 2, {0.0, 0.0, 0.0}, "expected 2 values for steps 28..28, got 3"},  // not a multiple of d
      {id, 27, 28, 2, {0.0, 0.0}, "expected 4 values for steps 27..28, got 2"},       // a row short
      {id, 1, 1, 2, {1.0, 1.0}, ""},                                                  // in the past
      {id, n + 1, n + 1, 2, {1.0, 1.0}, "window starts at step 31, after the run's last step 30"},
      {"ghost", 28, 28, 2, {1.0, 1.0}, "unknown run 'ghost'"},
  };
  for (std::size_t i = 0; i < bad.size(); ++i) {
    msg::DisturbanceInjection in;
    in.run_id(bad[i].run);
    in.injection_id(static_cast<std::uint32_t>(i + 1));
    in.profile("constant");
    in.first_step(bad[i].first);
    in.last_step(bad[i].last);
    in.dim(bad[i].dim);
    in.values(bad[i].values);
    ASSERT_TRUE(injections.write(in));
  }
  const auto got = acks.wait(bad.size());
  const std::string log = slurp(dir.path() / "plant.log");
  ASSERT_EQ(got.size(), bad.size()) << log;
  for (std::size_t i = 0; i < bad.size(); ++i) {
    const auto ack_id = static_cast<std::uint32_t>(i + 1);
    const msg::DisturbanceAck& ack = got.at(ack_id);
    EXPECT_FALSE(ack.accepted()) << ack_id;
    EXPECT_EQ(ack.run_id().to_string(), bad[i].run);
    const std::string reason = ack.reason().to_string();
    if (bad[i].reason.empty()) {
      EXPECT_TRUE(contains(reason, "window starts at step 1 but the run is already at step ")) << reason;
    } else {
      EXPECT_EQ(reason, bad[i].reason) << ack_id;
    }
    EXPECT_TRUE(contains(log, "run " + bad[i].run + ": disturbance " + std::to_string(ack_id) + " rejected: " + reason))
        << ack_id << "\n"
        << log;
  }

  struct BadGains {
    std::string run;
    std::int64_t from;
    std::vector<msg::PmaGainSet> sets;
    std::string reason;  // a part of the ack's reason
  };
  const auto set = [](double kp, double ki, double k_alpha, double k_beta) {
    msg::PmaGainSet g;
    g.kp(kp);
    g.ki(ki);
    g.k_alpha(k_alpha);
    g.k_beta(k_beta);
    return g;
  };
  const msg::PmaGainSet clean = set(1.0, 20.0, 100.0, 0.1);
  const std::string kFinite = "PMA: every gain (kp, ki, k_alpha, k_beta) must be finite";
  const std::vector<BadGains> bad_gains = {
      {id, 25, {set(kNan, 20.0, 100.0, 0.1)}, kFinite},
      {id, 25, {set(1.0, kInf, 100.0, 0.1)}, kFinite},
      {id, 25, {set(1.0, 20.0, -kInf, 0.1)}, kFinite},
      {id, 25, {set(1.0, 20.0, 100.0, -0.1)}, "controller.k_beta: expected a number > 0, got -0.1"},
      {id, 25, {set(0.0, 20.0, 100.0, 0.1)}, "controller.kp: expected a number > 0, got 0"},
      {id, 25, {clean, clean, clean}, "3"},  // neither 1 nor d = 2 sets
      {id, 0, {clean}, "step 0 has passed"},
      {id, n + 5, {clean}, "step 35 is after the run's last step 30"},
      {"ghost", 25, {clean}, "unknown run 'ghost'"},
  };
  for (std::size_t i = 0; i < bad_gains.size(); ++i) {
    msg::GainsUpdate g;
    g.run_id(bad_gains[i].run);
    g.request_id(static_cast<std::uint32_t>(i + 1));
    g.apply_from_step(bad_gains[i].from);
    g.gains(bad_gains[i].sets);
    ASSERT_TRUE(gains.write(g));
  }
  const auto got_gains = gains_acks.wait(bad_gains.size());
  const auto summary = o.wait_summary_of(id);
  ASSERT_TRUE(summary.has_value()) << slurp(dir.path() / "plant.log");
  const std::string detail = record.wait(id);
  plant->stop(5s);
  controller->stop(5s);

  const std::string controller_log = slurp(dir.path() / "controller.log");
  ASSERT_EQ(got_gains.size(), bad_gains.size()) << controller_log;
  for (std::size_t i = 0; i < bad_gains.size(); ++i) {
    const auto request = static_cast<std::uint32_t>(i + 1);
    const msg::GainsAck& ack = got_gains.at(request);
    EXPECT_FALSE(ack.accepted()) << request;
    const std::string reason = ack.reason().to_string();
    EXPECT_TRUE(contains(reason, bad_gains[i].reason)) << request << ": " << reason;
    EXPECT_TRUE(contains(controller_log, "run " + bad_gains[i].run + ": gains request " + std::to_string(request) +
                                             " refused: " + reason))
        << request << "\n"
        << controller_log;
  }
  EXPECT_EQ(detail,
            "rejected states 0 (not_finite 0, wrong_dimension 0, not_from_plant 0, overflow 0, unknown_run 0); "
            "refused gains 9");
  EXPECT_TRUE(contains(controller_log, "run " + id + ": ended here; " + detail)) << controller_log;
  EXPECT_FALSE(contains(controller_log, "gains of request")) << "no gains applied\n" << controller_log;
  EXPECT_EQ(std::string(net::to_string(summary->status())), "ok") << summary->message().to_string();
  EXPECT_EQ(summary->rejected_injections(), bad.size());
  EXPECT_EQ(summary->rejected_samples(), 0u);
  const EpisodeResult twin = twin_of(s);
  EXPECT_EQ(summary->ise(), twin.metrics.ise);
  expect_twin_trajectory(o, twin, n);
}

// STARTs with an invalid scenario: the plant refuses each run with the reason, in the summary it publishes for it
// (status failed, before any step) and its log; then it serves the next valid run normally. In that run a rogue
// participant publishes states, each step ahead of the plant: a state of its own (finite), NaN and Inf ones, one of
// the wrong dimension, and one for a run the controller serves but never started. The controller answers only the
// plant's states (the writer of its claim's ack), counts the rest by kind and logs the first of each; the plant's
// trajectory is the clean run's. Without the check the controller would answer the rogue's state k+1, which comes
// ~200 ms before the plant's at this pace, and the plant would take that command.
TEST(BadInput, InvalidStartsAreRefusedThenRogueStatesOfTheNextRunAreNeverAnswered) {
  TestDir dir;
  const std::string id = "rogue_states";
  auto plant =
      start_pma({"plant", "--domain", "232", "--run", "bad_gain", "--run", "bad_key", "--run", "bad_dim", "--run", id},
                dir.path() / "plant.log");
  auto controller =
      start_pma({"controller", "--domain", "232", "--run", id, "--run", "ghost"}, dir.path() / "controller.log");
  auto monitor = start_pma(
      {"monitor", "--domain", "232", "--run", id, "--out", (dir.path() / "out").string(), "--no-plots", "--no-status"},
      dir.path() / "monitor.log");
  const Scenario s = load_scenario(kPma1, {"t_final=0.1"});  // N = 10
  const std::int64_t n = s.steps;
  Observer o(232);
  ControllerRecord record(o.node);
  net::DdsNode rogue_node(232, "test-rogue", net::Transport::shm);
  auto& rogue = rogue_node.make_writer(net::topics::kState);
  o.ignore_states_of(rogue_node.guid());
  ASSERT_TRUE(o.episode->matches().wait_for(3, 20s) && rogue.matches().wait_for(3, 20s));
  ASSERT_TRUE(o.summary_reader->matches().wait_for(1, 20s));
  const auto start = [&](const std::string& run, nlohmann::json scenario) {
    return o.episode->write(net::episode_start(run, scenario.dump(), true));
  };
  nlohmann::json bad_gain = scenario_to_json(s);
  bad_gain["controller"]["k_beta"] = -0.1;
  nlohmann::json bad_key = scenario_to_json(s);
  bad_key["plant"]["bogus_key"] = 1.0;
  nlohmann::json bad_dim = scenario_to_json(s);
  bad_dim["xi0"] = {0.0, 0.0, 0.0};
  const std::vector<std::pair<std::string, nlohmann::json>> bad = {
      {"bad_gain", bad_gain}, {"bad_key", bad_key}, {"bad_dim", bad_dim}};
  const std::vector<std::string> names = {"controller.k_beta", "plant.bogus_key", "xi0"};
  for (std::size_t i = 0; i < bad.size(); ++i) {
    ASSERT_TRUE(start(bad[i].first, bad[i].second));
    const auto summary = o.wait_summary_of(bad[i].first);
    ASSERT_TRUE(summary.has_value()) << slurp(dir.path() / "plant.log");
    EXPECT_EQ(std::string(net::to_string(summary->status())), "failed");
    const std::string message = summary->message().to_string();
    EXPECT_TRUE(contains(message, "invalid scenario: ")) << message;
    EXPECT_TRUE(contains(message, names[i])) << message;
    EXPECT_EQ(summary->steps(), 0u);
    EXPECT_TRUE(contains(slurp(dir.path() / "plant.log"), "run " + bad[i].first + ": " + message));
  }
  {
    std::lock_guard lock(o.mutex);
    EXPECT_TRUE(contains(o.summaries.at("bad_gain").message().to_string(),
                         "controller.k_beta: expected a number > 0, got '-0.1'"))
        << o.summaries.at("bad_gain").message().to_string();
  }
  ASSERT_TRUE(o.episode->write(start_message(id, s, 2.0)));  // 500 ms a step: the rogue has ample time, even under load
  const auto state = [](const std::string& run, std::int64_t k, std::vector<double> xi) {
    msg::PlantState st;
    st.run_id(run);
    st.step(static_cast<std::uint64_t>(k));
    st.time(static_cast<double>(k) * 0.01);
    st.xi(std::move(xi));
    return st;
  };
  // Each step whose state k is the latest one the test has seen gets the rogue's four states k+1 (a loaded machine
  // may let the plant get ahead of the test: such a step is not attacked, and the counts below follow).
  std::int64_t attacked = 0;
  std::optional<std::int64_t> first_attacked;
  for (std::int64_t k = 0; k < n; ++k) {
    const std::int64_t latest = o.wait_state(k);
    ASSERT_GE(latest, k) << slurp(dir.path() / "plant.log");
    if (latest != k) continue;
    ASSERT_TRUE(rogue.write(state(id, k + 1, {5.0, -5.0})));
    ASSERT_TRUE(rogue.write(state(id, k + 1, {kNan, 0.0})));
    ASSERT_TRUE(rogue.write(state(id, k + 1, {0.0, kInf})));
    ASSERT_TRUE(rogue.write(state(id, k + 1, {1.0, 2.0, 3.0})));
    ++attacked;
    if (!first_attacked) {
      first_attacked = k + 1;
      ASSERT_TRUE(rogue.write(state("ghost", 0, {0.0, 0.0})));  // the run is live at the controller by now
    }
  }
  ASSERT_GE(attacked, n / 2) << "the test lagged behind the plant at most steps";
  const std::string first = std::to_string(*first_attacked);
  const auto summary = o.wait_summary_of(id);
  ASSERT_TRUE(summary.has_value()) << slurp(dir.path() / "plant.log");
  const std::string detail = record.wait(id);
  // The monitor records the plant's states only (the writer of its claim's ack): every rogue state of the run is
  // counted, none is a row, so its ISE is the plant's to the bit.
  const fs::path recorded = dir.path() / "out" / id / "summary.json";
  ASSERT_TRUE(eventually([&] { return fs::exists(recorded); }, 20s)) << slurp(dir.path() / "monitor.log");
  plant->stop(5s);
  controller->stop(5s);
  monitor->stop(5s);
  const auto kept = read_json(recorded);
  EXPECT_EQ(kept["status"], "ok");
  EXPECT_EQ(kept["monitor"]["states_not_from_plant"].get<std::int64_t>(), 4 * attacked) << kept["monitor"].dump();
  EXPECT_EQ(kept["monitor"]["rejected_samples"].get<std::int64_t>(), 0);
  EXPECT_EQ(kept["monitor"]["rows"].get<std::int64_t>(), n + 1);
  EXPECT_EQ(kept["monitor"]["ise_matches_plant"], true);
  EXPECT_TRUE(
      contains(slurp(dir.path() / "monitor.log"), "written by " + rogue_node.guid() + ", not by the run's plant"));

  EXPECT_EQ(std::string(net::to_string(summary->status())), "ok") << summary->message().to_string();
  EXPECT_EQ(detail, "rejected states " + std::to_string(4 * attacked + 1) + " (not_finite " +
                        std::to_string(2 * attacked) + ", wrong_dimension " + std::to_string(attacked) +
                        ", not_from_plant " + std::to_string(attacked) +
                        ", overflow 0, unknown_run 1); refused gains 0");
  const std::string log = slurp(dir.path() / "controller.log");
  EXPECT_TRUE(contains(
      log, "state " + first + " rejected: written by participant " + rogue_node.guid() + ", not by the run's plant"))
      << log;
  EXPECT_TRUE(contains(log, "state " + first + " rejected: state xi[0] is not finite (nan)")) << log;
  EXPECT_TRUE(contains(log, "state " + first + " rejected: state xi has dimension 3, expected 2")) << log;
  EXPECT_TRUE(contains(log, "state for unknown run 'ghost' (step 0, from participant " + rogue_node.guid())) << log;
  EXPECT_FALSE(contains(log, "state " + std::to_string(*first_attacked + 1) + " rejected")) << "each kind logged once\n"
                                                                                            << log;
  const EpisodeResult twin = twin_of(s);
  EXPECT_EQ(summary->ise(), twin.metrics.ise);
  EXPECT_EQ(summary->rejected_samples(), 0u);  // the controller sent no command the plant had to reject
  expect_twin_trajectory(o, twin, n);
}

}  // namespace
}  // namespace pma::system_test
