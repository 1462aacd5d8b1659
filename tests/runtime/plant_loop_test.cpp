#include "runtime/plant_loop.hpp"

#include <gtest/gtest.h>

#include <bit>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "episode/episode.hpp"
#include "plant/core/linear_ds.hpp"
#include "scenario/scenario.hpp"

namespace pma {
namespace {

using namespace std::chrono_literals;
using TimePoint = PlantLoop::TimePoint;

/// A clock that moves only when the test says so.
struct FakeClock {
  TimePoint t{};  // steady_clock's epoch: any origin will do
  PlantLoop::Now now() {
    return [this] { return t; };
  }
};

struct State {
  std::int64_t step;
  double time;
  std::vector<double> xi, u_applied, d_applied;
};

/// Records everything the loop publishes.
struct Recorder final : PlantLoopOutput {
  std::vector<State> states;
  std::vector<std::int64_t> references;
  std::vector<InjectionAck> acks;
  std::vector<RunSummary> summaries;
  std::vector<std::pair<std::int64_t, std::string>> rejected;
  std::optional<std::int64_t> refuse_state;  // publish_state answers false for this step

  bool publish_state(const PlantStateView& s) override {
    if (refuse_state == s.step) return false;
    states.push_back(State{s.step,
                           s.time,
                           {s.xi.begin(), s.xi.end()},
                           {s.u_applied.begin(), s.u_applied.end()},
                           {s.d_applied.begin(), s.d_applied.end()}});
    return true;
  }
  void publish_reference(std::int64_t step, std::span<const double>) override { references.push_back(step); }
  void publish_ack(const InjectionAck& ack) override { acks.push_back(ack); }
  void publish_summary(const RunSummary& s) override { summaries.push_back(s); }
  void command_rejected(std::int64_t step, const std::string& reason) override { rejected.emplace_back(step, reason); }
};

bool same_bits(double a, double b) { return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b); }

PlantLoopConfig config_of(const Scenario& s, LoopMode mode = LoopMode::lockstep) {
  PlantLoopConfig c;
  c.run_id = s.name;
  c.mode = mode;
  c.h = s.h;
  c.steps = s.steps;
  c.divergence_bound = s.plant.divergence_bound;
  return c;
}

PlantLoopParts parts_of(const Scenario& s) {
  return PlantLoopParts{make_plant(s), s.reference_samples, s.schedule, s.target};
}

/// A 2-D plant xi_dot = -(xi - 0) + u + d with h = 0.01, N steps, reference 0, no scheduled disturbance.
struct Small {
  explicit Small(std::int64_t n = 10) : steps(n) {}
  std::int64_t steps;
  std::shared_ptr<const LinearDs> model =
      std::make_shared<const LinearDs>(-Eigen::MatrixXd::Identity(2, 2), Eigen::Vector2d::Zero());
  PlantLoopParts parts() const {
    return PlantLoopParts{DsPlant(model, 0.01, 1.0, Eigen::Vector2d::Zero()), Eigen::MatrixXd::Zero(2, steps + 1),
                          std::make_shared<const DisturbanceSchedule>(2, 0.01), Eigen::Vector2d(1.0, 0.5)};
  }
  PlantLoopConfig config(LoopMode mode = LoopMode::lockstep) const {
    PlantLoopConfig c;
    c.run_id = "small";
    c.mode = mode;
    c.h = 0.01;
    c.steps = steps;
    return c;
  }
  /// The state after stepping from xi by hand: xi + h (-xi + u + d) per axis (DsPlant's Euler step, mu = 1).
  static std::vector<double> step(const std::vector<double>& xi, const std::vector<double>& u,
                                  const std::vector<double>& d) {
    std::vector<double> next(2);
    for (std::size_t i = 0; i < 2; ++i) next[i] = 1.0 * xi[i] + 0.01 * ((-1.0 * (xi[i] - 0.0) + 0.0) + u[i] + d[i]);
    return next;
  }
};

PlantCommand command(std::int64_t k, const std::vector<double>& u, double exec_us = 0.0, bool held = false) {
  return PlantCommand{k, u, exec_us, held};
}

// The lockstep loop, driven as a plant participant drives it, against the scenario's controller: every published
// state, applied command and disturbance, and the metrics, equal run_episode's to the bit, for every shipped
// scenario (open loop, CLF, PMA, both disturbance profiles).
TEST(PlantLoop, LockstepIsBitIdenticalToRunEpisode) {
  std::vector<std::filesystem::path> files;
  for (const auto& e : std::filesystem::directory_iterator(std::filesystem::path(PMA_SOURCE_DIR) / "scenarios")) {
    if (e.path().extension() == ".yaml") files.push_back(e.path());
  }
  ASSERT_EQ(files.size(), 8u);
  for (const auto& file : files) {
    const Scenario s = load_scenario(file);
    DsPlant twin_plant = make_plant(s);
    auto twin_controller = make_controller(s);
    EpisodeOptions options;
    options.divergence_bound = s.plant.divergence_bound;
    const EpisodeResult twin =
        run_episode(twin_plant, *twin_controller, s.reference_samples, *s.schedule, s.target, options);

    for (const bool in_callback : {true, false}) {  // stepped in on_command, or queued and stepped by poll
      FakeClock clock;
      Recorder out;
      PlantLoop loop(parts_of(s), config_of(s), out, clock.now());
      auto controller = make_controller(s);
      std::vector<double> u(s.dim());
      loop.begin();
      for (std::int64_t k = 0; k < s.steps; ++k) {
        ASSERT_EQ(out.states.size(), static_cast<std::size_t>(k + 1)) << file << " step " << k;
        const UpdateStatus st =
            controller->update(k, {s.reference_samples.col(k).data(), s.dim()}, out.states.back().xi, u);
        clock.t += 100us;
        const CommandUse use = loop.on_command(command(k, u, 1.0, st == UpdateStatus::held_non_finite), in_callback);
        ASSERT_EQ(use, in_callback ? CommandUse::stepped : CommandUse::queued);
        if (!in_callback) {
          EXPECT_EQ(loop.wake_at(), TimePoint::min());
          loop.poll();
        }
      }
      ASSERT_TRUE(loop.over());
      // The last step taken in on_command ends the run, but its summary goes out from poll only.
      if (in_callback) {
        EXPECT_TRUE(out.summaries.empty());
      }
      loop.poll();
      ASSERT_TRUE(loop.finished());
      ASSERT_EQ(out.summaries.size(), 1u);
      const RunSummary& r = out.summaries[0];
      const std::string name = file.stem().string() + (in_callback ? " (callback)" : " (poll)");
      ASSERT_FALSE(twin.diverged) << name;
      EXPECT_EQ(r.status, RunStatus::ok) << name << ": " << r.message;
      EXPECT_EQ(r.steps, s.steps) << name;
      ASSERT_EQ(out.states.size(), static_cast<std::size_t>(s.steps + 1)) << name;
      for (std::int64_t k = 0; k <= s.steps; ++k) {
        const State& st = out.states[static_cast<std::size_t>(k)];
        ASSERT_EQ(st.step, k);
        ASSERT_TRUE(same_bits(st.time, static_cast<double>(k) * s.h));
        for (std::size_t i = 0; i < s.dim(); ++i) {
          const auto row = static_cast<Eigen::Index>(i);
          ASSERT_TRUE(same_bits(st.xi[i], twin.trajectory.xi(row, k))) << name << " xi step " << k;
          if (k == 0) continue;
          ASSERT_TRUE(same_bits(st.u_applied[i], twin.trajectory.u(row, k - 1))) << name << " u step " << k;
          ASSERT_TRUE(same_bits(st.d_applied[i], twin.trajectory.d(row, k - 1))) << name << " d step " << k;
        }
        if (k == 0) {
          EXPECT_TRUE(st.u_applied.empty());
          EXPECT_TRUE(st.d_applied.empty());
        }
      }
      EXPECT_TRUE(same_bits(r.metrics.ise, twin.metrics.ise)) << name;
      ASSERT_EQ(r.metrics.ise_axis.size(), twin.metrics.ise_axis.size());
      for (std::size_t i = 0; i < r.metrics.ise_axis.size(); ++i) {
        EXPECT_TRUE(same_bits(r.metrics.ise_axis[i], twin.metrics.ise_axis[i])) << name;
      }
      EXPECT_TRUE(same_bits(r.metrics.iae, twin.metrics.iae)) << name;
      EXPECT_TRUE(same_bits(r.metrics.itae, twin.metrics.itae)) << name;
      EXPECT_TRUE(same_bits(r.metrics.final_error, twin.metrics.final_error)) << name;
      EXPECT_TRUE(same_bits(r.metrics.max_error, twin.metrics.max_error)) << name;
      EXPECT_EQ(r.metrics.samples, s.steps + 1);
      EXPECT_EQ(r.controller_faults, static_cast<std::uint64_t>(twin.controller_faults));
      // The fake clock moved 100 us before each command: every lockstep step took exactly that.
      EXPECT_EQ(r.period.count, static_cast<std::size_t>(s.steps));
      EXPECT_DOUBLE_EQ(r.period.mean, 100.0);
      EXPECT_DOUBLE_EQ(r.period.max, 100.0);
      EXPECT_DOUBLE_EQ(r.exec.mean, 1.0);
      EXPECT_EQ(r.jitter.count, 0u);
      EXPECT_DOUBLE_EQ(r.wall_time_s, 1e-4 * static_cast<double>(s.steps));
      EXPECT_TRUE(out.references.empty()) << "lockstep publishes no reference";
      EXPECT_TRUE(out.rejected.empty());
    }
  }
}

TEST(PlantLoop, LockstepTimesOutCommandTimeoutAfterTheLastStep) {
  Small small;
  FakeClock clock;
  Recorder out;
  PlantLoopConfig config = small.config();
  config.command_timeout = 400ms;
  PlantLoop loop(small.parts(), config, out, clock.now());
  loop.begin();
  EXPECT_EQ(loop.wake_at(), clock.t + 400ms);
  clock.t += 50ms;
  ASSERT_EQ(loop.on_command(command(0, {0.0, 0.0}), true), CommandUse::stepped);
  EXPECT_EQ(loop.wake_at(), clock.t + 400ms);  // counted from the step, not from the start
  const TimePoint due = loop.wake_at();
  clock.t = due - 1ns;
  loop.poll();
  EXPECT_FALSE(loop.over());
  clock.t = due;
  loop.poll();
  ASSERT_EQ(out.summaries.size(), 1u);
  EXPECT_EQ(out.summaries[0].status, RunStatus::failed);
  EXPECT_EQ(out.summaries[0].message, "no command for step 1 within 400 ms");
  EXPECT_EQ(out.summaries[0].steps, 1);
  EXPECT_EQ(to_string(out.summaries[0].status), std::string("failed"));
}

TEST(PlantLoop, PacedLockstepStepsNoEarlierThanThePace) {
  Small small;
  FakeClock clock;
  Recorder out;
  PlantLoopConfig config = small.config();
  config.pace_steps_per_s = 100.0;  // step k + 1 not before t0 + k * 10 ms
  PlantLoop loop(small.parts(), config, out, clock.now());
  const TimePoint t0 = clock.t;
  loop.begin();
  clock.t += 1ms;
  // Paced, the command always waits for poll, even when the caller could step.
  ASSERT_EQ(loop.on_command(command(0, {1.0, 1.0}), true), CommandUse::queued);
  EXPECT_EQ(loop.wake_at(), t0);  // the pace of step 0 has come
  loop.poll();
  ASSERT_EQ(out.states.size(), 2u);
  clock.t += 1ms;
  ASSERT_EQ(loop.on_command(command(1, {1.0, 1.0}), true), CommandUse::queued);
  EXPECT_EQ(loop.wake_at(), t0 + 10ms);
  loop.poll();
  EXPECT_EQ(out.states.size(), 2u) << "stepped before the pace";
  clock.t = t0 + 10ms;
  loop.poll();
  EXPECT_EQ(out.states.size(), 3u);
  // The wait for the next command starts at the pace, not at the step.
  EXPECT_EQ(loop.wake_at(), t0 + 20ms + config.command_timeout);
}

// Real time with a fake clock: tick k at t0 + k * 10 ms; deadline 0.5: a command more than 5 ms after its state is
// late (but still applied at the tick); a command absent at the tick is missing and the last one is held.
TEST(PlantLoop, RealTimeCountsLateAndMissingCommandsAndHoldsTheLast) {
  Small small;
  FakeClock clock;
  Recorder out;
  PlantLoopConfig config = small.config(LoopMode::realtime);
  config.deadline_fraction = 0.5;
  PlantLoop loop(small.parts(), config, out, clock.now());
  const TimePoint t0 = clock.t;
  loop.begin();
  ASSERT_EQ(out.references, (std::vector<std::int64_t>{0}));
  EXPECT_EQ(loop.wake_at(), t0 + 10ms);
  const std::vector<double> u0{1.0, -1.0}, u1{2.0, 0.5}, u3{-3.0, 4.0};

  clock.t = t0 + 1ms;  // on time
  EXPECT_EQ(loop.on_command(command(0, u0, 10.0), true), CommandUse::queued);
  clock.t = t0 + 10ms;
  loop.poll();          // tick 1: u0
  clock.t = t0 + 16ms;  // 6 ms after state 1: late, applied at tick 2
  EXPECT_EQ(loop.on_command(command(1, u1, 20.0), true), CommandUse::queued);
  clock.t = t0 + 20ms;
  loop.poll();  // tick 2: u1, late
  clock.t = t0 + 30ms;
  loop.poll();  // tick 3: nothing for step 2: missing, u1 held
  clock.t = t0 + 31ms;
  EXPECT_EQ(loop.on_command(command(2, {9.0, 9.0}), true), CommandUse::late);  // after its tick: late, dropped
  EXPECT_EQ(loop.on_command(command(3, u3, 30.0), true), CommandUse::queued);
  clock.t = t0 + 40ms + 250us;  // tick 4, 250 us behind its schedule
  loop.poll();
  loop.request_stop();
  EXPECT_EQ(loop.wake_at(), TimePoint::min());
  loop.poll();

  ASSERT_EQ(out.states.size(), 5u);
  EXPECT_EQ(out.references, (std::vector<std::int64_t>{0, 1, 2, 3, 4}));
  const std::vector<double> zero{0.0, 0.0};
  std::vector<double> xi = zero;
  const std::vector<std::vector<double>> applied{u0, u1, u1, u3};
  for (std::size_t k = 0; k < applied.size(); ++k) {
    xi = Small::step(xi, applied[k], zero);
    EXPECT_EQ(out.states[k + 1].u_applied, applied[k]) << "state " << k + 1;
    EXPECT_EQ(out.states[k + 1].xi, xi) << "state " << k + 1;
  }
  ASSERT_EQ(out.summaries.size(), 1u);
  const RunSummary& r = out.summaries[0];
  EXPECT_EQ(r.status, RunStatus::stopped);
  EXPECT_EQ(r.message, "stopped at step 4");
  EXPECT_EQ(r.steps, 4);
  EXPECT_EQ(r.late_commands, 2u);     // command 1 past the deadline, command 2 after its tick
  EXPECT_EQ(r.missing_commands, 1u);  // tick 3
  EXPECT_EQ(r.period.count, 4u);
  EXPECT_DOUBLE_EQ(r.period.mean, (10000.0 * 3 + 10250.0) / 4.0);
  EXPECT_DOUBLE_EQ(r.period.max, 10250.0);
  EXPECT_DOUBLE_EQ(r.jitter.max, 250.0);
  EXPECT_DOUBLE_EQ(r.jitter.mean, 250.0 / 4.0);
  EXPECT_EQ(r.exec.count, 3u);  // the commands taken at a tick
  EXPECT_DOUBLE_EQ(r.exec.mean, 20.0);
}

TEST(PlantLoop, RejectedCommandsAreCountedAndTheLastValidOneHeld) {
  Small small(3);
  FakeClock clock;
  Recorder out;
  PlantLoop loop(small.parts(), small.config(), out, clock.now());
  loop.begin();
  const std::vector<double> zero{0.0, 0.0}, good{0.5, 0.25};
  loop.on_command(command(0, {1.0, 2.0, 3.0}), true);
  loop.on_command(command(1, good), true);
  loop.on_command(command(2, {std::numeric_limits<double>::infinity(), 0.0}, 0.0, true), true);
  loop.poll();
  ASSERT_EQ(out.states.size(), 4u);
  EXPECT_EQ(out.states[1].u_applied, zero);  // nothing valid yet: u = 0
  EXPECT_EQ(out.states[2].u_applied, good);
  EXPECT_EQ(out.states[3].u_applied, good);  // held
  EXPECT_EQ(out.states[3].xi, Small::step(Small::step(zero, good, zero), good, zero));
  ASSERT_EQ(out.rejected.size(), 2u);
  EXPECT_EQ(out.rejected[0], (std::pair<std::int64_t, std::string>{0, "command u has dimension 3, expected 2"}));
  EXPECT_EQ(out.rejected[1], (std::pair<std::int64_t, std::string>{2, "command u[0] is not finite (inf)"}));
  ASSERT_EQ(out.summaries.size(), 1u);
  EXPECT_EQ(out.summaries[0].status, RunStatus::ok);
  EXPECT_EQ(out.summaries[0].rejected_samples, 2u);
  EXPECT_EQ(out.summaries[0].controller_faults, 1u);
}

TEST(PlantLoop, InjectionsAreValidatedCountedAndAppliedAtExactlyTheirSteps) {
  Small small;
  FakeClock clock;
  Recorder out;
  PlantLoop loop(small.parts(), small.config(), out, clock.now());
  const double nan = std::numeric_limits<double>::quiet_NaN();
  // Before begin (no state published yet), a window from step 0 is in the future.
  EXPECT_TRUE(loop.inject(PlantInjection{1, 0, 0, 2, std::vector<double>{0.5, 0.0}}).accepted);
  loop.begin();
  const std::vector<double> zero{0.0, 0.0};
  loop.on_command(command(0, zero), true);
  loop.on_command(command(1, zero), true);               // state 2 published
  const std::vector<double> values{1.0, 2.0, 3.0, 4.0};  // steps 3 and 4
  const InjectionAck past = loop.inject(PlantInjection{2, 2, 3, 2, values});
  const InjectionAck not_finite = loop.inject(PlantInjection{3, 3, 4, 2, std::vector<double>{1.0, 2.0, nan, 4.0}});
  const InjectionAck wrong_dim = loop.inject(PlantInjection{4, 3, 4, 3, std::vector<double>(6, 1.0)});
  const InjectionAck wrong_count = loop.inject(PlantInjection{5, 3, 4, 2, std::vector<double>{1.0, 2.0}});
  const InjectionAck empty = loop.inject(PlantInjection{6, 4, 3, 2, {}});
  const InjectionAck good = loop.inject(PlantInjection{7, 3, 4, 2, values});
  EXPECT_FALSE(past.accepted);
  EXPECT_EQ(past.reason, "window starts at step 2 but the run is already at step 2");
  EXPECT_FALSE(not_finite.accepted);
  EXPECT_EQ(not_finite.reason, "value for step 4, axis 0 is not finite");
  EXPECT_FALSE(wrong_dim.accepted);
  EXPECT_EQ(wrong_dim.reason, "dimension 3, the run has 2");
  EXPECT_FALSE(wrong_count.accepted);
  EXPECT_EQ(wrong_count.reason, "expected 4 values for steps 3..4, got 2");
  EXPECT_FALSE(empty.accepted);
  EXPECT_EQ(empty.reason, "expected 0 values for steps 4..3, got 0");
  EXPECT_TRUE(good.accepted);
  EXPECT_TRUE(good.reason.empty());
  ASSERT_EQ(out.acks.size(), 7u);  // every injection is answered, in order
  EXPECT_EQ(out.acks[1].injection_id, 2u);
  EXPECT_EQ(out.acks[6].injection_id, 7u);
  for (std::int64_t k = 2; k < 10; ++k) loop.on_command(command(k, zero), true);
  loop.poll();
  ASSERT_EQ(out.states.size(), 11u);
  // d_k is applied to reach state k + 1: the first injection at step 0, the accepted one at steps 3 and 4 only.
  EXPECT_EQ(out.states[1].d_applied, (std::vector<double>{0.5, 0.0}));
  EXPECT_EQ(out.states[2].d_applied, zero);
  EXPECT_EQ(out.states[3].d_applied, zero);
  EXPECT_EQ(out.states[4].d_applied, (std::vector<double>{1.0, 2.0}));
  EXPECT_EQ(out.states[5].d_applied, (std::vector<double>{3.0, 4.0}));
  EXPECT_EQ(out.states[6].d_applied, zero);
  std::vector<double> xi = zero;
  for (std::size_t k = 0; k < 10; ++k) xi = Small::step(xi, zero, out.states[k + 1].d_applied);
  EXPECT_EQ(out.states[10].xi, xi);
  ASSERT_EQ(out.summaries.size(), 1u);
  EXPECT_EQ(out.summaries[0].rejected_injections, 5u);
  // Once the run is over, an injection is refused as such.
  const InjectionAck late = loop.inject(PlantInjection{8, 20, 20, 2, std::vector<double>{1.0, 1.0}});
  EXPECT_FALSE(late.accepted);
  EXPECT_EQ(late.reason, "run 'small' has ended");
}

// xi_{k+1} = xi_k + h (-xi_k + u_k) with u = 1000 and h = 0.01: 10, 19.9, 29.701, ...; bound 25: step 3 diverges.
TEST(PlantLoop, DivergenceEndsTheRunDiverged) {
  Small small;
  FakeClock clock;
  Recorder out;
  PlantLoopConfig config = small.config();
  config.divergence_bound = 25.0;
  PlantLoop loop(small.parts(), config, out, clock.now());
  loop.begin();
  const std::vector<double> big{1000.0, 0.0};
  EXPECT_EQ(loop.on_command(command(0, big), true), CommandUse::stepped);
  EXPECT_EQ(loop.on_command(command(1, big), true), CommandUse::stepped);
  EXPECT_FALSE(loop.over());
  EXPECT_EQ(loop.on_command(command(2, big), true), CommandUse::stepped);
  EXPECT_TRUE(loop.over());
  EXPECT_EQ(loop.on_command(command(3, big), true), CommandUse::ignored);
  loop.poll();
  ASSERT_EQ(out.states.size(), 3u);  // 0, 1, 2: the diverged state is not published
  EXPECT_EQ(out.states[1].xi[0], 10.0);
  EXPECT_DOUBLE_EQ(out.states[2].xi[0], 19.9);
  ASSERT_EQ(out.summaries.size(), 1u);
  EXPECT_EQ(out.summaries[0].status, RunStatus::diverged);
  EXPECT_EQ(out.summaries[0].message, "state diverged at step 3");
  EXPECT_EQ(out.summaries[0].steps, 2);
  EXPECT_EQ(out.summaries[0].metrics.samples, 3);
}

TEST(PlantLoop, StopRequestEndsTheRunStopped) {
  Small small;
  FakeClock clock;
  Recorder out;
  PlantLoop loop(small.parts(), small.config(), out, clock.now());
  loop.begin();
  for (std::int64_t k = 0; k < 3; ++k) loop.on_command(command(k, {0.0, 0.0}), true);
  loop.request_stop();
  EXPECT_EQ(loop.on_command(command(3, {0.0, 0.0}), true), CommandUse::ignored);
  EXPECT_TRUE(out.summaries.empty());
  EXPECT_EQ(loop.wake_at(), TimePoint::min());
  loop.poll();
  ASSERT_EQ(out.summaries.size(), 1u);
  EXPECT_EQ(out.summaries[0].status, RunStatus::stopped);
  EXPECT_EQ(out.summaries[0].message, "stopped at step 3");
  EXPECT_EQ(out.summaries[0].steps, 3);
  EXPECT_EQ(out.states.size(), 4u);
  loop.poll();
  EXPECT_EQ(out.summaries.size(), 1u) << "one summary per run";
}

TEST(PlantLoop, AStateNotPublishedFailsTheRun) {
  Small small;
  FakeClock clock;
  Recorder out;
  out.refuse_state = 2;
  PlantLoop loop(small.parts(), small.config(), out, clock.now());
  loop.begin();
  loop.on_command(command(0, {0.0, 0.0}), true);
  loop.on_command(command(1, {0.0, 0.0}), true);
  loop.poll();
  ASSERT_EQ(out.summaries.size(), 1u);
  EXPECT_EQ(out.summaries[0].status, RunStatus::failed);
  EXPECT_EQ(out.summaries[0].message, "state 2 not written");
  EXPECT_EQ(out.summaries[0].steps, 1);
}

TEST(PlantLoop, CommandsBeforeBeginWaitForIt) {
  Small small(2);
  FakeClock clock;
  Recorder out;
  PlantLoop loop(small.parts(), small.config(), out, clock.now());
  EXPECT_EQ(loop.on_command(command(0, {1.0, 1.0}), true), CommandUse::queued);
  loop.poll();  // nothing before begin
  EXPECT_TRUE(out.states.empty());
  loop.begin();
  EXPECT_EQ(loop.wake_at(), TimePoint::min());
  loop.poll();
  ASSERT_EQ(out.states.size(), 2u);
  EXPECT_EQ(out.states[1].u_applied, (std::vector<double>{1.0, 1.0}));
  EXPECT_THROW(loop.begin(), std::logic_error);
}

TEST(PlantLoop, RejectsInconsistentParts) {
  Small small;
  Recorder out;
  FakeClock clock;
  PlantLoopConfig wrong_n = small.config();
  wrong_n.steps = 11;  // the reference has 11 columns: N = 10
  EXPECT_THROW(PlantLoop(small.parts(), wrong_n, out, clock.now()), std::invalid_argument);
  PlantLoopConfig wrong_h = small.config();
  wrong_h.h = 0.02;
  EXPECT_THROW(PlantLoop(small.parts(), wrong_h, out, clock.now()), std::invalid_argument);
  PlantLoopParts wrong_schedule = small.parts();
  wrong_schedule.disturbances = std::make_shared<const DisturbanceSchedule>(3, 0.01);
  EXPECT_THROW(PlantLoop(std::move(wrong_schedule), small.config(), out, clock.now()), std::invalid_argument);
  PlantLoopConfig bad_scale = small.config(LoopMode::realtime);
  bad_scale.time_scale = 0.0;
  EXPECT_THROW(PlantLoop(small.parts(), bad_scale, out, clock.now()), std::invalid_argument);
  PlantLoopConfig lockstep_scale = small.config();
  lockstep_scale.time_scale = 0.0;  // unused in lockstep
  EXPECT_NO_THROW(PlantLoop(small.parts(), lockstep_scale, out, clock.now()));
}

TEST(PlantLoop, StopOfAnInterruptedOrchestratorEndsTheRunInterruptedAndNoOtherStatusIsTakenFromAStop) {
  for (const auto& [asked, ended] :
       std::vector<std::pair<RunStatus, RunStatus>>{{RunStatus::interrupted, RunStatus::interrupted},
                                                    {RunStatus::ok, RunStatus::stopped},
                                                    {RunStatus::aborted, RunStatus::stopped}}) {
    Small small;
    FakeClock clock;
    Recorder out;
    PlantLoop loop(small.parts(), small.config(), out, clock.now());
    loop.begin();
    loop.on_command(command(0, {0.0, 0.0}), true);
    loop.request_stop(asked);
    loop.poll();
    ASSERT_EQ(out.summaries.size(), 1u);
    EXPECT_EQ(out.summaries[0].status, ended) << runtime::to_string(asked);
    EXPECT_EQ(out.summaries[0].message, std::string(runtime::to_string(ended)) + " at step 1");
  }
}

}  // namespace
}  // namespace pma
