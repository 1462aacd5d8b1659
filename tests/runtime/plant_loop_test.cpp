#include "runtime/plant_loop.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <bit>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <tuple>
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
  std::vector<ClaimAck> claim_acks;
  std::vector<RunSummary> summaries;
  std::vector<LoopNote> notes;
  std::optional<std::int64_t> refuse_state;  // publish_state answers false for this step

  /// The notes that are warnings, as text.
  [[nodiscard]] std::vector<std::string> warnings() const {
    std::vector<std::string> w;
    for (const LoopNote& n : notes) {
      if (n.warning) w.push_back(n.text);
    }
    return w;
  }
  [[nodiscard]] bool noted(const std::string& text) const {
    for (const LoopNote& n : notes) {
      if (n.text == text) return true;
    }
    return false;
  }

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
  void publish_claim_ack(const ClaimAck& ack) override { claim_acks.push_back(ack); }
  void publish_summary(const RunSummary& s) override { summaries.push_back(s); }
  void note(const LoopNote& n) override { notes.push_back(n); }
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

/// A source as the plant node makes one: 12 bytes of a GUID prefix, here all n.
SourceId source(std::uint8_t n) {
  SourceId id;
  id.bytes.fill(0);
  std::fill(id.bytes.begin(), id.bytes.begin() + 12, n);
  id.size = 12;
  return id;
}

const SourceId kController = source(0x0a);
constexpr std::uint64_t kToken = 77;

PlantClaim controller_claim(const SourceId& from = kController, std::uint64_t token = kToken, bool take_over = false) {
  return PlantClaim{ClaimRole::controller, from, from.hex(), token, take_over};
}

/// The run's controller claims it and step 0 goes out.
void serve(PlantLoop& loop) {
  ASSERT_EQ(loop.on_claim(controller_claim()), ClaimUse::taken);
  ASSERT_EQ(loop.wake_at(), TimePoint::min());
  loop.poll();
  ASSERT_TRUE(loop.begun());
}

/// u_k of the run's controller.
PlantCommand command(std::int64_t k, const std::vector<double>& u, double exec_us = 0.0, bool held = false) {
  return PlantCommand{k, u, exec_us, held, kController, kToken};
}

PlantCommand from(const SourceId& who, std::uint64_t token, std::int64_t k, const std::vector<double>& u) {
  return PlantCommand{k, u, 0.0, false, who, token};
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
      serve(loop);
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
      EXPECT_TRUE(out.warnings().empty());
      EXPECT_EQ(r.rejected, RejectedCommands{});
      EXPECT_EQ(r.abort_step, -1);
      EXPECT_EQ(r.abort_time_s, -1.0);
    }
  }
}

// The lockstep command timeout aborts the run where it stands (time stands still between lockstep steps).
TEST(PlantLoop, LockstepCommandTimeoutAbortsTheRunAtItsStep) {
  Small small;
  FakeClock clock;
  Recorder out;
  PlantLoopConfig config = small.config();
  config.command_timeout = 400ms;
  PlantLoop loop(small.parts(), config, out, clock.now());
  serve(loop);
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
  const RunSummary& r = out.summaries[0];
  EXPECT_EQ(r.status, RunStatus::aborted);
  EXPECT_EQ(r.message,
            "aborted at step 1 (t = 0.01 s): no command for step 1 within 400 ms; the plant stays at state 1");
  EXPECT_EQ(r.steps, 1);
  EXPECT_EQ(r.abort_step, 1);
  EXPECT_EQ(r.abort_time_s, 0.01);
  EXPECT_EQ(out.states.size(), 2u);
  EXPECT_EQ(r.run_id, "small");
}

// The lockstep controller is gone after step 1 (liveliness): the run ends aborted there at once, not at the command
// timeout; a lost participant that is not the run's controller changes nothing.
TEST(PlantLoop, ALostLockstepControllerAbortsTheRunAtOnceAtItsStep) {
  Small small;
  FakeClock clock;
  Recorder out;
  PlantLoopConfig config = small.config();
  config.command_timeout = 10s;
  PlantLoop loop(small.parts(), config, out, clock.now());
  serve(loop);
  ASSERT_EQ(loop.on_command(command(0, {0.0, 0.0}), true), CommandUse::stepped);
  loop.on_source_lost(source(0x55));
  loop.poll();
  EXPECT_FALSE(loop.over()) << "not the run's controller";
  clock.t += 999ms;  // its command came less than half the 2 s lease ago: a report of it gone is not believed
  loop.on_source_lost(kController);
  loop.poll();
  EXPECT_FALSE(loop.over());
  EXPECT_TRUE(out.noted("its controller " + kController.hex() +
                        " was reported gone, but was heard from within half its liveliness lease: ignored"));
  clock.t += 1001ms;
  loop.on_source_lost(kController);
  EXPECT_EQ(loop.wake_at(), TimePoint::min());
  loop.poll();
  ASSERT_EQ(out.summaries.size(), 1u);
  const RunSummary& r = out.summaries[0];
  EXPECT_EQ(r.status, RunStatus::aborted);
  EXPECT_EQ(r.message,
            "aborted at step 1 (t = 0.01 s): its controller " + kController.hex() +
                " is gone (it left, or gave no sign of life within its liveliness lease); the plant stays at state 1");
  EXPECT_EQ(r.steps, 1);
  EXPECT_EQ(r.abort_step, 1);
  EXPECT_EQ(out.states.size(), 2u);
}

// In real time the watchdog handles a lost controller (it is faster than the lease): the loss is only noted. A lost
// monitor is noted too, and the run goes on; a controller lost before step 0 aborts the run there.
TEST(PlantLoop, ALostRealTimeControllerOrMonitorIsNotedAndTheWatchdogActs) {
  Small small;
  FakeClock clock;
  Recorder out;
  PlantLoopConfig config = small.config(LoopMode::realtime);
  config.require_monitor = true;
  config.peer_lease = 10ms;  // its last command, 9 ms before the report, is more than half a lease old
  PlantLoop loop(small.parts(), config, out, clock.now());
  const SourceId monitor = source(0x33);
  ASSERT_EQ(loop.on_claim(controller_claim()), ClaimUse::taken);
  ASSERT_EQ(loop.on_claim(PlantClaim{ClaimRole::monitor, monitor, monitor.hex(), 0, false}), ClaimUse::taken);
  const TimePoint t0 = clock.t;
  loop.poll();
  ASSERT_TRUE(loop.begun());
  clock.t = t0 + 1ms;
  ASSERT_EQ(loop.on_command(command(0, {0.5, 0.5}), true), CommandUse::queued);
  clock.t = t0 + 10ms;
  loop.poll();  // tick 1: the first command taken, the watchdog armed
  loop.on_source_lost(monitor);
  loop.on_source_lost(kController);
  loop.poll();
  EXPECT_FALSE(loop.over());
  EXPECT_TRUE(
      out.noted("the monitor is gone (it left, or gave no sign of life within its liveliness lease); the run goes "
                "on without its record"));
  EXPECT_TRUE(
      out.noted("its controller " + kController.hex() +
                " is gone (it left, or gave no sign of life within its liveliness lease); the watchdog keeps the "
                "plant safe"));
  for (int tick = 2; tick <= 4; ++tick) {
    clock.t = t0 + tick * 10ms;
    loop.poll();
  }
  ASSERT_EQ(out.summaries.size(), 1u);
  EXPECT_EQ(out.summaries[0].status, RunStatus::aborted);
  EXPECT_EQ(out.summaries[0].abort_step, 4);

  Recorder early;
  PlantLoop waiting(small.parts(), config, early, clock.now());
  ASSERT_EQ(waiting.on_claim(controller_claim()), ClaimUse::taken);
  clock.t += 5ms;  // half a lease after its claim
  waiting.on_source_lost(kController);
  waiting.poll();
  ASSERT_EQ(early.summaries.size(), 1u);
  EXPECT_EQ(early.summaries[0].status, RunStatus::aborted);
  EXPECT_EQ(early.summaries[0].message, "aborted before step 0: its controller " + kController.hex() +
                                            " is gone (it left, or gave no sign of life within its liveliness lease)");
  EXPECT_EQ(early.summaries[0].abort_step, -1);
  EXPECT_TRUE(early.states.empty());
}

// Real time before the controller's first command (its answer to state 0 may be on its way): the plant applies the
// safe command and counts the ticks missing, without the watchdog; the first command arms it. No first command
// within the claim timeout ends the run there; a controller gone before its first command ends it at once.
TEST(PlantLoop, RealTimeBeforeTheFirstCommandTheSafeCommandHoldsAndTheWatchdogWaits) {
  Small small;
  FakeClock clock;
  Recorder out;
  PlantLoopConfig config = small.config(LoopMode::realtime);  // 3 periods, zero, abort
  config.claim_timeout = 100ms;
  PlantLoop loop(small.parts(), config, out, clock.now());
  serve(loop);
  const TimePoint t0 = clock.t;
  const std::vector<double> zero{0.0, 0.0}, u{1.0, -1.0};
  for (int tick = 1; tick <= 5; ++tick) {  // five ticks without a command: more than the 3 periods
    clock.t = t0 + tick * 10ms;
    loop.poll();
    ASSERT_FALSE(loop.over()) << "tick " << tick;
  }
  ASSERT_EQ(out.states.size(), 6u);
  for (std::size_t k = 1; k < out.states.size(); ++k) EXPECT_EQ(out.states[k].u_applied, zero) << "state " << k;
  clock.t = t0 + 51ms;
  ASSERT_EQ(loop.on_command(command(5, u), true), CommandUse::queued);
  clock.t = t0 + 60ms;
  loop.poll();
  EXPECT_EQ(out.states.back().u_applied, u);
  for (int tick = 7; tick <= 9; ++tick) {  // armed: three missing in a row abort
    clock.t = t0 + tick * 10ms;
    loop.poll();
  }
  ASSERT_EQ(out.summaries.size(), 1u);
  EXPECT_EQ(out.summaries[0].status, RunStatus::aborted);
  EXPECT_EQ(out.summaries[0].abort_step, 9);
  EXPECT_EQ(out.summaries[0].missing_commands, 8u);

  Recorder silent;
  PlantLoop never(small.parts(), config, silent, clock.now());
  serve(never);
  const TimePoint s0 = clock.t;
  for (int tick = 1; tick <= 10 && !never.finished(); ++tick) {
    clock.t = s0 + tick * 10ms;
    never.poll();
  }
  ASSERT_EQ(silent.summaries.size(), 1u);
  EXPECT_EQ(silent.summaries[0].status, RunStatus::aborted);
  EXPECT_EQ(silent.summaries[0].message,
            "aborted at step 10 (t = 0.1 s): no command within 100 ms of step 0; safe command applied until then");

  Recorder gone;
  config.peer_lease = 0ms;  // reported at once after its claim
  PlantLoop lost(small.parts(), config, gone, clock.now());
  serve(lost);
  lost.on_source_lost(kController);
  lost.poll();
  ASSERT_EQ(gone.summaries.size(), 1u);
  EXPECT_EQ(gone.summaries[0].status, RunStatus::aborted);
  EXPECT_EQ(gone.summaries[0].abort_step, 0);
}

TEST(PlantLoop, PacedLockstepStepsNoEarlierThanThePace) {
  Small small;
  FakeClock clock;
  Recorder out;
  PlantLoopConfig config = small.config();
  config.pace_steps_per_s = 100.0;  // step k + 1 not before t0 + k * 10 ms
  PlantLoop loop(small.parts(), config, out, clock.now());
  const TimePoint t0 = clock.t;
  serve(loop);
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
  serve(loop);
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

// Every kind of bad command, into a lockstep run: each is rejected and counted by its kind, noted once per kind,
// and never steps the plant nor replaces the authorised command; the trajectory is the clean run's.
TEST(PlantLoop, RejectedCommandsAreCountedByKindAndNeverReplaceTheAuthorisedOne) {
  Small small(3);
  FakeClock clock;
  Recorder out;
  PlantLoop loop(small.parts(), small.config(), out, clock.now());
  const std::vector<double> zero{0.0, 0.0}, good{0.5, 0.25}, other{-1.0, 2.0};
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(loop.on_command(command(0, good), true), CommandUse::rejected);  // nobody claimed the run yet
  serve(loop);
  const SourceId rogue = source(0x66);
  EXPECT_EQ(loop.on_command(from(rogue, kToken, 0, other), true), CommandUse::rejected);  // the right token, elsewhere
  EXPECT_EQ(loop.on_command(from(rogue, 5, 0, other), true), CommandUse::rejected);
  EXPECT_EQ(loop.on_command(from(kController, 5, 0, other), true), CommandUse::rejected);  // a foreign token
  EXPECT_EQ(loop.on_command(command(1, other), true), CommandUse::rejected);               // future
  EXPECT_EQ(loop.on_command(command(0, {1.0, 2.0, 3.0}), true), CommandUse::rejected);     // dimension
  EXPECT_EQ(loop.on_command(command(0, {nan, 0.0}), true), CommandUse::rejected);
  EXPECT_EQ(loop.on_command(command(0, {std::numeric_limits<double>::infinity(), 0.0}), true), CommandUse::rejected);
  EXPECT_EQ(out.states.size(), 1u) << "no rejected command steps the plant";
  EXPECT_EQ(loop.on_command(command(0, good), true), CommandUse::stepped);
  EXPECT_EQ(loop.on_command(command(0, other), true), CommandUse::rejected);  // old
  // Queued (the caller may not step now): a second one for the step is a duplicate, and the first one is taken.
  EXPECT_EQ(loop.on_command(command(1, good), false), CommandUse::queued);
  EXPECT_EQ(loop.on_command(command(1, other), false), CommandUse::rejected);
  loop.poll();
  EXPECT_EQ(loop.on_command(command(2, good, 0.0, true), true), CommandUse::stepped);
  loop.poll();
  ASSERT_EQ(out.states.size(), 4u);
  for (std::size_t k = 1; k < 4; ++k) EXPECT_EQ(out.states[k].u_applied, good) << "state " << k;
  EXPECT_EQ(out.states[3].xi, Small::step(Small::step(Small::step(zero, good, zero), good, zero), good, zero));
  ASSERT_EQ(out.summaries.size(), 1u);
  const RunSummary& r = out.summaries[0];
  EXPECT_EQ(r.status, RunStatus::ok);
  RejectedCommands expected;
  expected.unauthorised = 4;
  expected.future_step = 1;
  expected.wrong_dimension = 1;
  expected.not_finite = 2;
  expected.old_step = 1;
  expected.duplicate = 1;
  EXPECT_EQ(r.rejected, expected);
  EXPECT_EQ(r.rejected_samples, 10u);
  EXPECT_EQ(r.controller_faults, 1u);
  EXPECT_EQ(out.warnings(),
            (std::vector<std::string>{
                "command for step 0 rejected (unauthorised source): participant 0a0a0a0a0a0a0a0a0a0a0a0a holds no "
                "claim of run 'small', which no controller has claimed yet; further unauthorised source commands of "
                "this run are only counted",
                "command for step 1 rejected (future step): the latest state is step 0; further future step commands "
                "of this run are only counted",
                "command for step 0 rejected (wrong dimension): command u has dimension 3, expected 2; further wrong "
                "dimension commands of this run are only counted",
                "command for step 0 rejected (not finite): command u[0] is not finite (nan); further not finite "
                "commands of this run are only counted",
                "command for step 0 rejected (old step): the plant is at step 1; further old step commands of this "
                "run are only counted",
                "command for step 1 rejected (duplicate): step 1 has its command already; further duplicate commands "
                "of this run are only counted"}));
}

// u_limit clip: a command beyond u_max is applied clipped to it and counted; refuse: it is rejected like any
// invalid command (the run waits for a valid one).
TEST(PlantLoop, CommandsBeyondUMaxAreClippedOrRefused) {
  for (const runtime::CommandLimit limit : {runtime::CommandLimit::clip, runtime::CommandLimit::refuse}) {
    Small small(2);
    FakeClock clock;
    Recorder out;
    PlantLoopConfig config = small.config();
    config.safety.u_max = Eigen::Vector2d(1.0, 2.0);
    config.safety.u_limit = limit;
    PlantLoop loop(small.parts(), config, out, clock.now());
    serve(loop);
    const bool clip = limit == runtime::CommandLimit::clip;
    EXPECT_EQ(loop.on_command(command(0, {1e308, -3.0}), true), clip ? CommandUse::stepped : CommandUse::rejected);
    if (!clip) {
      EXPECT_EQ(loop.on_command(command(0, {0.5, -2.0}), true), CommandUse::stepped);  // at the bound: valid
    }
    EXPECT_EQ(loop.on_command(command(1, {-1.0, 2.0}), true), CommandUse::stepped);
    loop.poll();
    ASSERT_EQ(out.states.size(), 3u);
    EXPECT_EQ(out.states[1].u_applied, clip ? (std::vector<double>{1.0, -2.0}) : (std::vector<double>{0.5, -2.0}));
    EXPECT_EQ(out.states[2].u_applied, (std::vector<double>{-1.0, 2.0}));
    ASSERT_EQ(out.summaries.size(), 1u);
    EXPECT_EQ(out.summaries[0].clipped_commands, clip ? 1u : 0u);
    EXPECT_EQ(out.summaries[0].rejected.beyond_u_max, clip ? 0u : 1u);
    if (!clip) {
      EXPECT_EQ(out.warnings(), (std::vector<std::string>{
                                    "command for step 0 rejected (beyond u_max): u[0] = 1e+308 is beyond u_max 1; "
                                    "further beyond u_max commands of this run are only counted"}));
    }
  }
}

TEST(PlantLoop, InjectionsAreValidatedCountedAndAppliedAtExactlyTheirSteps) {
  Small small;
  FakeClock clock;
  Recorder out;
  PlantLoop loop(small.parts(), small.config(), out, clock.now());
  const double nan = std::numeric_limits<double>::quiet_NaN();
  // Before begin (no state published yet), a window from step 0 is in the future.
  EXPECT_TRUE(loop.inject(PlantInjection{1, 0, 0, 2, std::vector<double>{0.5, 0.0}}).accepted);
  serve(loop);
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

// Values no run can take and windows after the run are refused too, and each is counted; so is an injection the
// caller refused for a run it does not know. None changes the trajectory.
TEST(PlantLoop, InjectionsBeyondTheBoundOrAfterTheRunAreRefusedAndCounted) {
  Small small;
  FakeClock clock;
  Recorder out;
  PlantLoopConfig config = small.config();
  config.divergence_bound = 25.0;  // with h = 0.01: |d| <= 2500
  PlantLoop loop(small.parts(), config, out, clock.now());
  serve(loop);
  const double inf = std::numeric_limits<double>::infinity();
  const InjectionAck huge = loop.inject(PlantInjection{1, 3, 3, 2, std::vector<double>{0.0, 1e308}});
  const InjectionAck just_over = loop.inject(PlantInjection{2, 3, 3, 2, std::vector<double>{-2500.5, 0.0}});
  const InjectionAck minus_inf = loop.inject(PlantInjection{3, 3, 3, 2, std::vector<double>{0.0, -inf}});
  const InjectionAck after = loop.inject(PlantInjection{4, 11, 12, 2, std::vector<double>(4, 1.0)});
  const InjectionAck within = loop.inject(PlantInjection{5, 3, 3, 2, std::vector<double>{1000.0, 0.0}});
  loop.count_injection_for_unknown_run();
  EXPECT_EQ(huge.reason, "value for step 3, axis 1 is 1e+308, beyond divergence_bound / h = 2500");
  EXPECT_EQ(just_over.reason, "value for step 3, axis 0 is -2500.5, beyond divergence_bound / h = 2500");
  EXPECT_EQ(minus_inf.reason, "value for step 3, axis 1 is not finite");
  EXPECT_EQ(after.reason, "window starts at step 11, after the run's last step 10");
  EXPECT_TRUE(within.accepted) << within.reason;
  EXPECT_FALSE(huge.accepted || just_over.accepted || minus_inf.accepted || after.accepted);
  const std::vector<double> zero{0.0, 0.0};
  for (std::int64_t k = 0; k < 10; ++k) loop.on_command(command(k, zero), true);
  loop.poll();
  ASSERT_EQ(out.summaries.size(), 1u);
  EXPECT_EQ(out.summaries[0].rejected_injections, 5u);
  ASSERT_EQ(out.states.size(), 11u);
  EXPECT_EQ(out.states[4].d_applied, (std::vector<double>{1000.0, 0.0}));  // only the accepted one
  EXPECT_EQ(out.states[5].d_applied, zero);
}

// A window as long as the int64 steps of a sample allow: its count of values once wrapped (2^62 steps x 4 axes is 0
// in 64 bits, so no values were taken for 2^62 steps, read from then on past their end), and last - first + 1
// overflowed. Each is refused with the count it would need, and the run is unchanged (found by tests/fuzz).
TEST(PlantLoop, InjectionWindowsAsLongAsTheStepsAllowAreRefused) {
  const auto model = std::make_shared<const LinearDs>(-Eigen::MatrixXd::Identity(4, 4), Eigen::Vector4d::Zero());
  PlantLoopParts parts{DsPlant(model, 0.01, 1.0, Eigen::Vector4d::Zero()), Eigen::MatrixXd::Zero(4, 11),
                       std::make_shared<const DisturbanceSchedule>(4, 0.01), Eigen::Vector4d::Zero()};
  Small small;
  FakeClock clock;
  Recorder out;
  PlantLoop loop(std::move(parts), small.config(), out, clock.now());
  serve(loop);
  constexpr std::int64_t kMax = std::numeric_limits<std::int64_t>::max();
  const InjectionAck wrapped = loop.inject(PlantInjection{1, 1, std::int64_t{1} << 62, 4, {}});
  const InjectionAck all_steps = loop.inject(PlantInjection{2, 0, kMax, 4, {}});
  const InjectionAck overflowed =
      loop.inject(PlantInjection{3, std::numeric_limits<std::int64_t>::min(), kMax, 4, std::vector<double>(4, 1.0)});
  EXPECT_FALSE(wrapped.accepted);
  EXPECT_EQ(wrapped.reason, "expected 2^64 or more values for steps 1..4611686018427387904, got 0");
  EXPECT_FALSE(all_steps.accepted);
  EXPECT_EQ(all_steps.reason, "expected 2^64 or more values for steps 0..9223372036854775807, got 0");
  EXPECT_FALSE(overflowed.accepted);
  EXPECT_EQ(overflowed.reason,
            "expected 2^64 or more values for steps -9223372036854775808..9223372036854775807, got 4");
  const std::vector<double> zero(4, 0.0);
  for (std::int64_t k = 0; k < 10; ++k) loop.on_command(command(k, zero), true);
  loop.poll();
  ASSERT_EQ(out.summaries.size(), 1u);
  EXPECT_EQ(out.summaries[0].rejected_injections, 3u);
  ASSERT_EQ(out.states.size(), 11u);
  for (const auto& state : out.states) EXPECT_EQ(state.xi, zero);
}

// xi_{k+1} = xi_k + h (-xi_k + u_k) with u = 1000 and h = 0.01: 10, 19.9, 29.701, ...; bound 25: step 3 diverges.
TEST(PlantLoop, DivergenceEndsTheRunDiverged) {
  Small small;
  FakeClock clock;
  Recorder out;
  PlantLoopConfig config = small.config();
  config.divergence_bound = 25.0;
  PlantLoop loop(small.parts(), config, out, clock.now());
  serve(loop);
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
  serve(loop);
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
  serve(loop);
  loop.on_command(command(0, {0.0, 0.0}), true);
  loop.on_command(command(1, {0.0, 0.0}), true);
  loop.poll();
  ASSERT_EQ(out.summaries.size(), 1u);
  EXPECT_EQ(out.summaries[0].status, RunStatus::failed);
  EXPECT_EQ(out.summaries[0].message, "state 2 not written");
  EXPECT_EQ(out.summaries[0].steps, 1);
}

// A command for step 0 before state 0 went out answers nothing: a future step.
TEST(PlantLoop, CommandsBeforeStepZeroAreFutureSteps) {
  Small small(2);
  FakeClock clock;
  Recorder out;
  PlantLoop loop(small.parts(), small.config(), out, clock.now());
  ASSERT_EQ(loop.on_claim(controller_claim()), ClaimUse::taken);
  EXPECT_EQ(loop.on_command(command(0, {1.0, 1.0}), true), CommandUse::rejected);
  EXPECT_TRUE(out.states.empty());
  loop.poll();
  ASSERT_EQ(out.states.size(), 1u);
  EXPECT_EQ(loop.on_command(command(0, {1.0, 1.0}), true), CommandUse::stepped);
  ASSERT_EQ(out.states.size(), 2u);
  EXPECT_EQ(out.states[1].u_applied, (std::vector<double>{1.0, 1.0}));
  loop.on_command(command(1, {1.0, 1.0}), true);
  loop.poll();
  ASSERT_EQ(out.summaries.size(), 1u);
  EXPECT_EQ(out.summaries[0].rejected.future_step, 1u);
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
  PlantLoopConfig no_periods = small.config();
  no_periods.safety.command_timeout_periods = 0;
  EXPECT_THROW(PlantLoop(small.parts(), no_periods, out, clock.now()), std::invalid_argument);
  PlantLoopConfig three_bounds = small.config();
  three_bounds.safety.u_max = Eigen::Vector3d(1.0, 1.0, 1.0);
  EXPECT_THROW(PlantLoop(small.parts(), three_bounds, out, clock.now()), std::invalid_argument);
  PlantLoopConfig zero_bound = small.config();
  zero_bound.safety.u_max = Eigen::VectorXd::Zero(1);
  EXPECT_THROW(PlantLoop(small.parts(), zero_bound, out, clock.now()), std::invalid_argument);
  PlantLoopConfig safe_beyond = small.config();
  safe_beyond.safety.u_max = Eigen::VectorXd::Constant(1, 1.0);
  safe_beyond.safety.safe_command = runtime::SafeCommandKind::value;
  safe_beyond.safety.safe_value = Eigen::Vector2d(0.5, 1.5);
  EXPECT_THROW(PlantLoop(small.parts(), safe_beyond, out, clock.now()), std::invalid_argument);
  safe_beyond.safety.safe_value = Eigen::Vector2d(0.5, -1.0);
  EXPECT_NO_THROW(PlantLoop(small.parts(), safe_beyond, out, clock.now()));
  PlantLoopConfig no_claim_wait = small.config();
  no_claim_wait.claim_timeout = 0ms;
  EXPECT_THROW(PlantLoop(small.parts(), no_claim_wait, out, clock.now()), std::invalid_argument);
}

// A START whose timing puts an instant of the run outside the clock's range (a time scale of 1e300, a pace of
// 1e-300 steps a second: converting those to the clock's nanoseconds overflowed) is refused, as is a deadline that
// far; the longest run allowed is taken (found by tests/fuzz).
TEST(PlantLoop, RefusesTimingBeyondTheLongestRun) {
  Small small;  // N = 10, h = 0.01
  Recorder out;
  FakeClock clock;
  const auto error_of = [&](const PlantLoopConfig& c) {
    try {
      PlantLoop loop(small.parts(), c, out, clock.now());
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  using ::testing::HasSubstr;
  PlantLoopConfig huge_scale = small.config(LoopMode::realtime);
  huge_scale.time_scale = 1e300;
  EXPECT_THAT(error_of(huge_scale), HasSubstr("PlantLoop: the real-time run must last at most 1e+06 s, N h "
                                              "time_scale = 1e+299 s"));
  PlantLoopConfig far_deadline = small.config(LoopMode::realtime);
  far_deadline.deadline_fraction = 1e9;  // 10 ms ticks, a deadline of 1e7 s
  EXPECT_THAT(error_of(far_deadline), HasSubstr("h time_scale deadline_fraction = 1e+07 s"));
  PlantLoopConfig slow_pace = small.config();
  slow_pace.pace_steps_per_s = 1e-300;
  EXPECT_THAT(error_of(slow_pace),
              HasSubstr("PlantLoop: the paced run must last at most 1e+06 s, N / pace = 9.999999999999999e+300 s"));
  PlantLoopConfig long_run = small.config(LoopMode::realtime);
  long_run.time_scale = 5e6;  // 10 steps of 5e4 s
  EXPECT_EQ(error_of(long_run), "no error");
  PlantLoopConfig slow_run = small.config();
  slow_run.pace_steps_per_s = 2e-5;  // 10 steps in 5e5 s
  EXPECT_EQ(error_of(slow_run), "no error");
}

TEST(PlantLoop, StopEndsTheRunInterruptedOrAbortedWhenAskedAndStoppedForAnyOtherStatus) {
  const std::string lost = " by its orchestrator: a participant of the run was lost";
  for (const auto& [asked, ended, why] : std::vector<std::tuple<RunStatus, RunStatus, std::string>>{
           {RunStatus::interrupted, RunStatus::interrupted, "interrupted at step 1"},
           {RunStatus::aborted, RunStatus::aborted, "aborted at step 1" + lost},
           {RunStatus::ok, RunStatus::stopped, "stopped at step 1"},
           {RunStatus::diverged, RunStatus::stopped, "stopped at step 1"}}) {
    Small small;
    FakeClock clock;
    Recorder out;
    PlantLoop loop(small.parts(), small.config(), out, clock.now());
    serve(loop);
    loop.on_command(command(0, {0.0, 0.0}), true);
    loop.request_stop(asked);
    loop.poll();
    ASSERT_EQ(out.summaries.size(), 1u);
    EXPECT_EQ(out.summaries[0].status, ended) << runtime::to_string(asked);
    EXPECT_EQ(out.summaries[0].message, why);
    EXPECT_EQ(out.summaries[0].abort_step, ended == RunStatus::aborted ? 1 : -1);
  }
}

// Step 0 waits for the run's controller, and for a monitor when the run requires one; the clock starts then.
TEST(PlantLoop, StepZeroWaitsUntilTheRunIsServed) {
  Small small;
  FakeClock clock;
  Recorder out;
  PlantLoopConfig config = small.config(LoopMode::realtime);
  config.require_monitor = true;
  config.peer_lease = 10ms;  // its last command, 9 ms before the report, is more than half a lease old
  config.claim_timeout = 5000ms;
  const TimePoint created = clock.t;
  PlantLoop loop(small.parts(), config, out, clock.now());
  EXPECT_EQ(loop.wake_at(), created + 5000ms);
  clock.t += 1s;
  loop.poll();
  EXPECT_TRUE(out.states.empty());
  EXPECT_EQ(loop.on_claim(controller_claim()), ClaimUse::taken);
  ASSERT_EQ(out.claim_acks.size(), 1u);
  EXPECT_TRUE(out.claim_acks[0].accepted);
  EXPECT_EQ(out.claim_acks[0].from_step, 0);
  EXPECT_EQ(out.claim_acks[0].token, kToken);
  EXPECT_EQ(out.claim_acks[0].participant, "0a0a0a0a0a0a0a0a0a0a0a0a");
  EXPECT_FALSE(loop.served());
  EXPECT_EQ(loop.wake_at(), created + 5000ms);
  loop.poll();
  EXPECT_TRUE(out.states.empty()) << "the monitor has not claimed the run";
  EXPECT_FALSE(out.noted("every claim is in: stepping from step 0"));
  EXPECT_EQ(loop.on_claim(controller_claim()), ClaimUse::repeated);
  const SourceId monitor = source(0x33);
  EXPECT_EQ(loop.on_claim(PlantClaim{ClaimRole::monitor, monitor, monitor.hex(), 0, false}), ClaimUse::taken);
  EXPECT_TRUE(loop.served());
  EXPECT_EQ(loop.wake_at(), TimePoint::min());
  clock.t += 3ms;
  const TimePoint t0 = clock.t;
  loop.poll();
  ASSERT_EQ(out.states.size(), 1u);
  EXPECT_EQ(out.references, (std::vector<std::int64_t>{0}));
  EXPECT_EQ(loop.wake_at(), t0 + 10ms) << "the first tick counts from step 0, not from START";
  EXPECT_TRUE(out.noted("claimed by the controller 0a0a0a0a0a0a0a0a0a0a0a0a"));
  EXPECT_TRUE(out.noted("claimed by the monitor 333333333333333333333333"));
  EXPECT_TRUE(out.noted("every claim is in: stepping from step 0"));
}

// Nobody claims the run: it fails at the claim timeout, before any state (and so before any command is due).
TEST(PlantLoop, NoClaimWithinTheClaimTimeoutFailsTheRunBeforeStepZero) {
  for (const bool controller_came : {false, true}) {
    Small small;
    FakeClock clock;
    Recorder out;
    PlantLoopConfig config = small.config();
    config.require_monitor = true;
    config.claim_timeout = 5000ms;
    PlantLoop loop(small.parts(), config, out, clock.now());
    if (controller_came) loop.on_claim(controller_claim());
    clock.t += 4999ms;
    loop.poll();
    EXPECT_FALSE(loop.over());
    clock.t += 1ms;
    loop.poll();
    ASSERT_EQ(out.summaries.size(), 1u);
    const RunSummary& r = out.summaries[0];
    EXPECT_EQ(r.status, RunStatus::failed);
    EXPECT_EQ(r.message,
              std::string(controller_came ? "no monitor" : "no controller") + " took run 'small' within 5000 ms");
    EXPECT_EQ(r.steps, 0);
    EXPECT_EQ(r.wall_time_s, 0.0);
    EXPECT_TRUE(out.states.empty());
    EXPECT_EQ(loop.on_claim(controller_claim(source(0x44), 1)), ClaimUse::refused);
    EXPECT_EQ(out.claim_acks.back().reason, "run 'small' has ended");
  }
}

TEST(PlantLoop, AStopBeforeStepZeroEndsTheRunThere) {
  Small small;
  FakeClock clock;
  Recorder out;
  PlantLoop loop(small.parts(), small.config(), out, clock.now());
  loop.request_stop();
  EXPECT_EQ(loop.wake_at(), TimePoint::min());
  loop.poll();
  ASSERT_EQ(out.summaries.size(), 1u);
  EXPECT_EQ(out.summaries[0].status, RunStatus::stopped);
  EXPECT_EQ(out.summaries[0].message, "stopped before step 0");
  EXPECT_TRUE(out.states.empty());
}

// A second controller that does not ask to take over is refused; what it sends is unauthorised.
TEST(PlantLoop, ASecondControllerIsRefusedAndItsCommandsAreUnauthorised) {
  Small small(2);
  FakeClock clock;
  Recorder out;
  PlantLoop loop(small.parts(), small.config(), out, clock.now());
  serve(loop);
  const SourceId second = source(0x0b);
  EXPECT_EQ(loop.on_claim(controller_claim(second, 99)), ClaimUse::refused);
  ASSERT_EQ(out.claim_acks.size(), 2u);
  EXPECT_FALSE(out.claim_acks[1].accepted);
  EXPECT_EQ(out.claim_acks[1].participant, second.hex());
  EXPECT_EQ(out.claim_acks[1].reason,
            "run 'small' is served by the controller 0a0a0a0a0a0a0a0a0a0a0a0a; another controller must ask to take it "
            "over");
  EXPECT_EQ(loop.on_command(from(second, 99, 0, {5.0, 5.0}), true), CommandUse::rejected);
  EXPECT_EQ(loop.on_command(command(0, {1.0, 1.0}), true), CommandUse::stepped);
  EXPECT_EQ(loop.on_command(command(1, {1.0, 1.0}), true), CommandUse::stepped);
  loop.poll();
  ASSERT_EQ(out.summaries.size(), 1u);
  EXPECT_EQ(out.summaries[0].rejected.unauthorised, 1u);
  EXPECT_EQ(out.states[1].u_applied, (std::vector<double>{1.0, 1.0}));
}

// Real time: a controller that stops answering; after command_timeout_periods ticks without a command the safe
// command is applied at that tick and the run ends aborted there, its last state published. Ticks at t0 + 10 ms k.
TEST(PlantLoop, RealTimeWatchdogAbortsWithTheSafeCommandAfterTheTimeoutPeriods) {
  Small small;
  FakeClock clock;
  Recorder out;
  PlantLoopConfig config = small.config(LoopMode::realtime);  // 3 periods, zero, abort: the defaults
  PlantLoop loop(small.parts(), config, out, clock.now());
  const TimePoint t0 = clock.t;
  serve(loop);
  const std::vector<double> u{2.0, -1.0}, zero{0.0, 0.0};
  for (std::int64_t k = 0; k < 2; ++k) {
    clock.t = t0 + k * 10ms + 1ms;
    ASSERT_EQ(loop.on_command(command(k, u), true), CommandUse::queued);
    clock.t = t0 + (k + 1) * 10ms;
    loop.poll();
  }
  for (std::int64_t k = 3; k <= 4; ++k) {  // ticks 3 and 4: one and two missing commands, u held
    clock.t = t0 + k * 10ms;
    loop.poll();
    EXPECT_FALSE(loop.over()) << "tick " << k;
  }
  clock.t = t0 + 50ms;  // the third missing command in a row
  loop.poll();
  ASSERT_TRUE(loop.finished());
  ASSERT_EQ(out.states.size(), 6u);
  std::vector<double> xi = zero;
  const std::vector<std::vector<double>> applied{u, u, u, u, zero};
  for (std::size_t k = 0; k < applied.size(); ++k) {
    xi = Small::step(xi, applied[k], zero);
    EXPECT_EQ(out.states[k + 1].u_applied, applied[k]) << "state " << k + 1;
    EXPECT_EQ(out.states[k + 1].xi, xi) << "state " << k + 1;
  }
  ASSERT_EQ(out.summaries.size(), 1u);
  const RunSummary& r = out.summaries[0];
  EXPECT_EQ(r.status, RunStatus::aborted);
  EXPECT_EQ(r.message, "aborted at step 5 (t = 0.05 s): no command for 3 periods; safe command zero applied");
  EXPECT_EQ(r.steps, 5);
  EXPECT_EQ(r.abort_step, 5);
  EXPECT_EQ(r.abort_time_s, 0.05);
  EXPECT_EQ(r.missing_commands, 3u);
  EXPECT_EQ(r.degraded_steps, 0u);
  clock.t = t0 + 60ms;
  loop.poll();
  EXPECT_EQ(out.states.size(), 6u) << "nothing after the abort";
}

// A plant that stalls and catches up ticks at once after its state: the controller had no time to answer, and
// such ticks are missing commands but do not count towards the watchdog.
TEST(PlantLoop, CatchUpTicksAfterAStallOfThePlantDoNotFireTheWatchdog) {
  Small small;
  FakeClock clock;
  Recorder out;
  PlantLoop loop(small.parts(), small.config(LoopMode::realtime), out, clock.now());
  const TimePoint t0 = clock.t;
  serve(loop);
  clock.t = t0 + 1ms;
  loop.on_command(command(0, {1.0, 1.0}), true);
  clock.t = t0 + 45ms;  // a stall of the plant: ticks 1..4 are all due
  for (int i = 0; i < 4; ++i) loop.poll();
  ASSERT_EQ(out.states.size(), 5u);
  EXPECT_FALSE(loop.over()) << "none of the three missing commands had time";
  clock.t = t0 + 46ms;
  loop.on_command(command(4, {1.0, 1.0}), true);
  for (std::int64_t k = 5; k <= 10; ++k) {
    clock.t = t0 + k * 10ms;
    loop.poll();
    if (k < 10) loop.on_command(command(k, {1.0, 1.0}), true);
  }
  loop.poll();
  ASSERT_EQ(out.summaries.size(), 1u);
  EXPECT_EQ(out.summaries[0].status, RunStatus::ok);
  EXPECT_EQ(out.summaries[0].missing_commands, 3u);
}

// degrade: the run goes on under the safe command (here a vector) until commands return, then on them; every step
// under it is counted, and the engagement and the return are in the record.
TEST(PlantLoop, RealTimeWatchdogDegradesUntilCommandsReturn) {
  Small small(8);
  FakeClock clock;
  Recorder out;
  PlantLoopConfig config = small.config(LoopMode::realtime);
  config.safety.command_timeout_periods = 2;
  config.safety.on_command_loss = runtime::CommandLoss::degrade;
  config.safety.safe_command = runtime::SafeCommandKind::value;
  config.safety.safe_value = Eigen::Vector2d(0.25, -0.5);
  PlantLoop loop(small.parts(), config, out, clock.now());
  const TimePoint t0 = clock.t;
  serve(loop);
  const std::vector<double> u{1.0, 1.0}, safe{0.25, -0.5}, zero{0.0, 0.0};
  // Commands for steps 0 and 5..7 only: ticks 2 (held), 3, 4, 5 (safe) are without one.
  for (std::int64_t k = 0; k < 8; ++k) {
    if (k == 0 || k >= 5) {
      clock.t = t0 + k * 10ms + 1ms;
      ASSERT_EQ(loop.on_command(command(k, u), true), CommandUse::queued) << k;
    }
    clock.t = t0 + (k + 1) * 10ms;
    loop.poll();
  }
  loop.poll();
  ASSERT_TRUE(loop.finished());
  ASSERT_EQ(out.states.size(), 9u);
  const std::vector<std::vector<double>> applied{u, u, safe, safe, safe, u, u, u};
  std::vector<double> xi = zero;
  for (std::size_t k = 0; k < applied.size(); ++k) {
    xi = Small::step(xi, applied[k], zero);
    EXPECT_EQ(out.states[k + 1].u_applied, applied[k]) << "state " << k + 1;
    EXPECT_EQ(out.states[k + 1].xi, xi) << "state " << k + 1;
  }
  ASSERT_EQ(out.summaries.size(), 1u);
  const RunSummary& r = out.summaries[0];
  EXPECT_EQ(r.status, RunStatus::ok);
  EXPECT_EQ(r.message, "3 steps under the safe command value");
  EXPECT_EQ(r.degraded_steps, 3u);
  EXPECT_EQ(r.missing_commands, 4u);
  EXPECT_EQ(r.abort_step, -1);
  EXPECT_TRUE(out.noted("no command for 2 periods: safe command value applied from step 2 until commands return"));
  EXPECT_TRUE(out.noted("commands resumed at step 5 after 3 steps under the safe command"));
}

// hold: the safe command is the last command applied.
TEST(PlantLoop, TheHoldSafeCommandKeepsTheLastCommand) {
  Small small(4);
  FakeClock clock;
  Recorder out;
  PlantLoopConfig config = small.config(LoopMode::realtime);
  config.safety.command_timeout_periods = 1;
  config.safety.safe_command = runtime::SafeCommandKind::hold;
  PlantLoop loop(small.parts(), config, out, clock.now());
  const TimePoint t0 = clock.t;
  serve(loop);
  clock.t = t0 + 1ms;
  loop.on_command(command(0, {3.0, 4.0}), true);
  clock.t = t0 + 10ms;
  loop.poll();
  clock.t = t0 + 20ms;
  loop.poll();
  ASSERT_EQ(out.summaries.size(), 1u);
  EXPECT_EQ(out.summaries[0].message,
            "aborted at step 2 (t = 0.02 s): no command for 1 period; safe command hold applied");
  ASSERT_EQ(out.states.size(), 3u);
  EXPECT_EQ(out.states[2].u_applied, (std::vector<double>{3.0, 4.0}));
}

// A take-over of a live real-time run: the new controller's claim is pending until the next tick, which still takes
// the old controller's command; from the step that tick publishes, only the new one's commands count.
TEST(PlantLoop, TakeOverSwitchesTheAuthorisedSourceAtTheNextTick) {
  Small small(4);
  FakeClock clock;
  Recorder out;
  PlantLoop loop(small.parts(), small.config(LoopMode::realtime), out, clock.now());
  const TimePoint t0 = clock.t;
  serve(loop);
  const SourceId next = source(0x0b);
  constexpr std::uint64_t kNext = 1234;
  const std::vector<double> u_old{1.0, 0.0}, u_new{0.0, 1.0}, zero{0.0, 0.0};
  clock.t = t0 + 1ms;
  EXPECT_EQ(loop.on_claim(controller_claim(next, kNext, true)), ClaimUse::pending);
  EXPECT_EQ(loop.on_claim(controller_claim(next, kNext, true)), ClaimUse::repeated);
  EXPECT_EQ(loop.on_command(from(next, kNext, 0, u_new), true), CommandUse::rejected) << "not yet";
  EXPECT_EQ(loop.on_command(command(0, u_old), true), CommandUse::queued);
  EXPECT_EQ(loop.on_claim(controller_claim(source(0x0c), 5, true)), ClaimUse::refused);
  EXPECT_EQ(out.claim_acks.back().reason, "a take-over of run 'small' by 0b0b0b0b0b0b0b0b0b0b0b0b is pending");
  clock.t = t0 + 10ms;
  loop.poll();  // tick 1: u_old, then the handover at step 1
  ASSERT_EQ(out.claim_acks.size(), 4u);
  EXPECT_EQ(out.claim_acks[2].participant, next.hex());
  EXPECT_TRUE(out.claim_acks[2].accepted);
  EXPECT_EQ(out.claim_acks[2].from_step, 1);
  EXPECT_EQ(out.claim_acks[2].token, kNext);
  EXPECT_EQ(out.claim_acks[3].participant, kController.hex());
  EXPECT_FALSE(out.claim_acks[3].accepted);
  EXPECT_EQ(out.claim_acks[3].from_step, 1);
  EXPECT_EQ(out.claim_acks[3].reason, "taken over by 0b0b0b0b0b0b0b0b0b0b0b0b at step 1");
  clock.t = t0 + 11ms;
  EXPECT_EQ(loop.on_command(command(1, u_old), true), CommandUse::rejected);
  EXPECT_EQ(loop.on_command(from(next, kNext, 1, u_new), true), CommandUse::queued);
  for (std::int64_t k = 2; k <= 4; ++k) {
    clock.t = t0 + k * 10ms;
    loop.poll();
    if (k < 4) loop.on_command(from(next, kNext, k, u_new), true);
  }
  loop.poll();
  ASSERT_EQ(out.summaries.size(), 1u);
  const RunSummary& r = out.summaries[0];
  EXPECT_EQ(r.status, RunStatus::ok);
  EXPECT_EQ(r.handovers, 1u);
  EXPECT_EQ(r.rejected.unauthorised, 2u);
  EXPECT_EQ(r.missing_commands, 0u);
  ASSERT_EQ(out.states.size(), 5u);
  EXPECT_EQ(out.states[1].u_applied, u_old);
  for (std::size_t k = 2; k <= 4; ++k) EXPECT_EQ(out.states[k].u_applied, u_new) << "state " << k;
  EXPECT_TRUE(
      out.noted("handover at step 1: the controller 0a0a0a0a0a0a0a0a0a0a0a0a is replaced by 0b0b0b0b0b0b0b0b0b0b0b0b"));
}

TEST(PlantLoop, TakeOversOfLockstepRunsRunsNotBegunAndRunsOverAreRefused) {
  const SourceId next = source(0x0b);
  {
    Small small;
    FakeClock clock;
    Recorder out;
    PlantLoop loop(small.parts(), small.config(), out, clock.now());
    serve(loop);
    EXPECT_EQ(loop.on_claim(controller_claim(next, 1, true)), ClaimUse::refused);
    EXPECT_EQ(out.claim_acks.back().reason, "run 'small' is a lockstep run: only a real-time run can be taken over");
  }
  {
    Small small;
    FakeClock clock;
    Recorder out;
    PlantLoop loop(small.parts(), small.config(LoopMode::realtime), out, clock.now());
    EXPECT_EQ(loop.on_claim(controller_claim(next, 1, true)), ClaimUse::refused);
    EXPECT_EQ(out.claim_acks.back().reason, "run 'small' has not begun: there is nothing to take over");
    serve(loop);
    EXPECT_EQ(loop.on_claim(controller_claim(kController, 2, true)), ClaimUse::refused);
    EXPECT_EQ(out.claim_acks.back().reason, "0a0a0a0a0a0a0a0a0a0a0a0a already serves run 'small'");
    EXPECT_EQ(loop.on_claim(controller_claim(next, 1, true)), ClaimUse::pending);
    loop.request_stop();
    loop.poll();  // the run ends before the tick that would have switched
    ASSERT_EQ(out.summaries.size(), 1u);
    EXPECT_EQ(out.summaries[0].handovers, 0u);
    EXPECT_FALSE(out.claim_acks.back().accepted);
    EXPECT_EQ(out.claim_acks.back().participant, next.hex());
    EXPECT_EQ(out.claim_acks.back().reason, "run 'small' ended stopped before the take-over");
    EXPECT_EQ(loop.on_claim(controller_claim(source(0x0c), 3, true)), ClaimUse::refused);
    EXPECT_EQ(out.claim_acks.back().reason, "run 'small' has ended");
  }
}

// With a huge divergence bound a state can be finite and its squared error not: the run ends diverged (the state is
// published, its ISE is infinite), never ok. xi_1 = h u = 1e305 within the bound 1e308; |e|^2 = 1e610.
TEST(PlantLoop, ANonFiniteMetricEndsTheRunDiverged) {
  Small small;
  FakeClock clock;
  Recorder out;
  PlantLoopConfig config = small.config();
  config.divergence_bound = 1e308;
  PlantLoop loop(small.parts(), config, out, clock.now());
  serve(loop);
  EXPECT_EQ(loop.on_command(command(0, {1e307, 0.0}), true), CommandUse::stepped);
  EXPECT_TRUE(loop.over());
  loop.poll();
  ASSERT_EQ(out.states.size(), 2u);
  EXPECT_EQ(out.states[1].xi[0], 1e305);
  ASSERT_EQ(out.summaries.size(), 1u);
  EXPECT_EQ(out.summaries[0].status, RunStatus::diverged);
  EXPECT_EQ(out.summaries[0].message, "the tracking metrics are not finite at step 1 (ISE inf)");
  EXPECT_EQ(out.summaries[0].steps, 1);
  EXPECT_TRUE(std::isinf(out.summaries[0].metrics.ise));
}

TEST(PlantLoop, CommandsForUnknownRunsAreCountedInTheLiveRun) {
  Small small(1);
  FakeClock clock;
  Recorder out;
  PlantLoop loop(small.parts(), small.config(), out, clock.now());
  serve(loop);
  loop.count_command_for_unknown_run();
  loop.count_command_for_unknown_run();
  loop.on_command(command(0, {0.0, 0.0}), true);
  loop.poll();
  loop.count_command_for_unknown_run();  // after the end: not this run's
  ASSERT_EQ(out.summaries.size(), 1u);
  EXPECT_EQ(out.summaries[0].rejected.unknown_run, 2u);
  EXPECT_EQ(out.summaries[0].rejected_samples, 2u);
}

}  // namespace
}  // namespace pma
