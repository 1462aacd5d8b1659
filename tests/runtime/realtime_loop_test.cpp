// The real-time PlantLoop at 1 kHz (h = 1 ms, time scale 1) on a fake clock: a controller that never commands, one
// that stops and one that comes back, late commands, each step's command policy counted; and a tick path that
// neither allocates, locks nor notes.
#include <gtest/gtest.h>

#include <array>
#include <chrono>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "lock_counter.hpp"
#include "plant/core/linear_ds.hpp"
#include "runtime/plant_loop.hpp"
#include "tests/disturb/allocation_counter.hpp"

namespace pma {
namespace {

using namespace std::chrono_literals;
using TimePoint = PlantLoop::TimePoint;

constexpr double kH = 0.001;  // 1 kHz at time scale 1

struct FakeClock {
  TimePoint t{};
  PlantLoop::Now now() {
    return [this] { return t; };
  }
};

/// Keeps what the tests check, in room reserved up front: publishing allocates nothing itself.
struct Recorder final : PlantLoopOutput {
  explicit Recorder(std::size_t steps) {
    xi.reserve(steps + 1);
    u_applied.reserve(steps + 1);
  }
  std::vector<std::array<double, 2>> xi, u_applied;
  std::vector<RunSummary> summaries;
  std::vector<LoopNote> notes;
  std::size_t references = 0;

  bool publish_state(const PlantStateView& s) override {
    xi.push_back({s.xi[0], s.xi[1]});
    u_applied.push_back(s.u_applied.empty() ? std::array<double, 2>{}
                                            : std::array<double, 2>{s.u_applied[0], s.u_applied[1]});
    return true;
  }
  void publish_reference(std::int64_t, std::span<const double>) override { ++references; }
  void publish_ack(const InjectionAck&) override {}
  void publish_claim_ack(const ClaimAck&) override {}
  void publish_summary(const RunSummary& s) override { summaries.push_back(s); }
  void note(const LoopNote& n) override { notes.push_back(n); }
};

/// xi_dot = -xi + u + d in 2-D, xi_0 = (1, -1), reference 0, no scheduled disturbance.
struct Plant1kHz {
  explicit Plant1kHz(std::int64_t n) : steps(n) {}
  std::int64_t steps;
  std::shared_ptr<const LinearDs> model =
      std::make_shared<const LinearDs>(-Eigen::MatrixXd::Identity(2, 2), Eigen::Vector2d::Zero());
  [[nodiscard]] DsPlant plant() const { return DsPlant(model, kH, 1.0, Eigen::Vector2d(1.0, -1.0)); }
  [[nodiscard]] PlantLoopParts parts() const {
    return PlantLoopParts{plant(), Eigen::MatrixXd::Zero(2, steps + 1),
                          std::make_shared<const DisturbanceSchedule>(2, kH), Eigen::Vector2d(1.0, 0.5)};
  }
  [[nodiscard]] PlantLoopConfig config() const {
    PlantLoopConfig c;
    c.run_id = "rt-1khz";
    c.mode = LoopMode::realtime;
    c.h = kH;
    c.steps = steps;
    c.time_scale = 1.0;
    c.scheduling = "SCHED_FIFO 80, memory locked, CPU 1";
    return c;
  }
  /// The states a twin plant reaches under `applied` (u of each step): what the loop must publish, bit for bit.
  [[nodiscard]] std::vector<std::array<double, 2>> twin(const std::vector<std::array<double, 2>>& applied) const {
    DsPlant p = plant();
    std::vector<std::array<double, 2>> states{{p.state()[0], p.state()[1]}};
    const std::array<double, 2> d{};
    for (const auto& u : applied) {
      p.step(u, d);
      states.push_back({p.state()[0], p.state()[1]});
    }
    return states;
  }
};

SourceId controller_source() {
  SourceId id;
  id.bytes.fill(0x0c);
  id.size = 12;
  return id;
}

constexpr std::uint64_t kToken = 5;

void serve(PlantLoop& loop) {
  ASSERT_EQ(loop.on_claim(PlantClaim{ClaimRole::controller, controller_source(), "ctl", kToken, false,
                                     "SCHED_FIFO 80, memory locked, CPU 0"}),
            ClaimUse::taken);
  loop.poll();
  ASSERT_TRUE(loop.begun());
}

CommandUse send(PlantLoop& loop, std::int64_t k, const std::array<double, 2>& u) {
  return loop.on_command(PlantCommand{k, u, 3.0, false, controller_source(), kToken}, true);
}

/// u_k of the tests: distinct for every step.
std::array<double, 2> u_of(std::int64_t k) {
  return {0.001 * static_cast<double>(k), -0.002 * static_cast<double>(k % 97)};
}

// No command ever comes: every tick is on the safe command (here a vector), counted missing and safe, until the
// claim timeout ends the run at its tick.
TEST(RealTimeLoop1kHz, AControllerThatNeverCommandsLeavesEveryStepOnTheSafeCommandUntilTheClaimTimeout) {
  const Plant1kHz p(1000);
  FakeClock clock;
  Recorder out(1000);
  PlantLoopConfig config = p.config();
  config.claim_timeout = 200ms;
  config.safety.safe_command = runtime::SafeCommandKind::value;
  config.safety.safe_value = Eigen::Vector2d(0.25, -0.5);
  PlantLoop loop(p.parts(), config, out, clock.now());
  serve(loop);
  const TimePoint t0 = clock.t;
  for (int k = 1; k <= 1000 && !loop.finished(); ++k) {
    clock.t = t0 + k * 1ms;
    EXPECT_EQ(loop.wake_at(), clock.t) << "tick " << k << " is due at t0 + k ms";
    loop.poll();
  }
  ASSERT_EQ(out.summaries.size(), 1u);
  const RunSummary& r = out.summaries[0];
  EXPECT_EQ(r.status, RunStatus::aborted);
  EXPECT_EQ(r.abort_step, 200);
  EXPECT_EQ(r.steps, 200);
  EXPECT_EQ(r.message.rfind("aborted at step 200 (t = ", 0), 0u) << r.message;
  EXPECT_NE(r.message.find("no command within 200 ms of step 0"), std::string::npos) << r.message;
  EXPECT_EQ(r.missing_commands, 200u);
  EXPECT_EQ(r.late_commands, 0u);
  EXPECT_EQ(r.commanded_steps, 0u);
  EXPECT_EQ(r.held_steps, 0u);
  EXPECT_EQ(r.safe_steps, 200u);
  EXPECT_EQ(r.plant_scheduling, "SCHED_FIFO 80, memory locked, CPU 1");
  EXPECT_EQ(r.controller_scheduling, "SCHED_FIFO 80, memory locked, CPU 0");
  const std::vector<std::array<double, 2>> applied(200, {0.25, -0.5});
  EXPECT_EQ(out.xi, p.twin(applied));
  for (std::size_t k = 1; k < out.u_applied.size(); ++k) {
    ASSERT_EQ(out.u_applied[k], (std::array<double, 2>{0.25, -0.5})) << "state " << k;
  }
}

// Commands for steps 0..499 on time, then none: ticks 501 and 502 hold u_499, tick 503 (the third missing in a
// row) applies the safe command zero and ends the run there (on_command_loss abort).
TEST(RealTimeLoop1kHz, AControllerLostMidRunIsHeldThenAbortedOnTheSafeCommand) {
  const Plant1kHz p(1000);
  FakeClock clock;
  Recorder out(1000);
  PlantLoop loop(p.parts(), p.config(), out, clock.now());
  serve(loop);
  const TimePoint t0 = clock.t;
  std::vector<std::array<double, 2>> applied;
  for (int k = 0; k < 1000 && !loop.finished(); ++k) {
    if (k < 500) {
      clock.t = t0 + k * 1ms + 200us;
      ASSERT_EQ(send(loop, k, u_of(k)), CommandUse::queued) << k;
      applied.push_back(u_of(k));
    } else {
      applied.push_back(k < 502 ? u_of(499) : std::array<double, 2>{0.0, 0.0});
    }
    clock.t = t0 + (k + 1) * 1ms;
    loop.poll();
  }
  ASSERT_EQ(out.summaries.size(), 1u);
  const RunSummary& r = out.summaries[0];
  EXPECT_EQ(r.status, RunStatus::aborted);
  EXPECT_EQ(r.abort_step, 503);
  EXPECT_EQ(r.steps, 503);
  EXPECT_EQ(r.missing_commands, 3u);
  EXPECT_EQ(r.commanded_steps, 500u);
  EXPECT_EQ(r.held_steps, 2u);
  EXPECT_EQ(r.safe_steps, 1u);
  EXPECT_EQ(r.commanded_steps + r.held_steps + r.safe_steps, static_cast<std::uint64_t>(r.steps));
  ASSERT_EQ(applied.size(), 503u);
  EXPECT_EQ(out.xi, p.twin(applied));
}

// degrade: the controller is silent for steps 500..599 and answers again from step 600: two ticks hold u_499, 98
// run on the safe command, then its commands again; the run ends ok after all 1000 steps.
TEST(RealTimeLoop1kHz, AControllerThatComesBackIsHeldThenSafeThenCommandedAgain) {
  const Plant1kHz p(1000);
  FakeClock clock;
  Recorder out(1000);
  PlantLoopConfig config = p.config();
  config.safety.on_command_loss = runtime::CommandLoss::degrade;
  PlantLoop loop(p.parts(), config, out, clock.now());
  serve(loop);
  const TimePoint t0 = clock.t;
  std::vector<std::array<double, 2>> applied;
  for (int k = 0; k < 1000; ++k) {
    const bool silent = k >= 500 && k < 600;
    if (!silent) {
      clock.t = t0 + k * 1ms + 200us;
      ASSERT_EQ(send(loop, k, u_of(k)), CommandUse::queued) << k;
    }
    applied.push_back(!silent ? u_of(k) : k < 502 ? u_of(499) : std::array<double, 2>{0.0, 0.0});
    clock.t = t0 + (k + 1) * 1ms;
    loop.poll();
  }
  loop.poll();
  ASSERT_EQ(out.summaries.size(), 1u);
  const RunSummary& r = out.summaries[0];
  EXPECT_EQ(r.status, RunStatus::ok);
  EXPECT_EQ(r.steps, 1000);
  EXPECT_EQ(r.message, "98 steps under the safe command zero");
  EXPECT_EQ(r.missing_commands, 100u);
  EXPECT_EQ(r.commanded_steps, 900u);
  EXPECT_EQ(r.held_steps, 2u);
  EXPECT_EQ(r.safe_steps, 98u);
  EXPECT_EQ(r.degraded_steps, 98u);
  EXPECT_EQ(out.xi, p.twin(applied));
}

// Deadline 0.5 (500 us). Of every ten steps, step 3's command comes 700 us after its state (late, still applied at
// its tick) and step 7's 1100 us after it, after its tick (missing there, so u_6 is held; counted late when it
// comes, and dropped); the others 200 us after. Ticks are 0, 10, .., 40 us behind their schedule in turn, and the
// schedule does not drift with them.
TEST(RealTimeLoop1kHz, LateCommandsAreAppliedAtTheirTickOrHeldOverAndEveryPolicyIsCounted) {
  const Plant1kHz p(1000);
  FakeClock clock;
  Recorder out(1000);
  PlantLoopConfig config = p.config();
  config.deadline_fraction = 0.5;
  PlantLoop loop(p.parts(), config, out, clock.now());
  serve(loop);
  const TimePoint t0 = clock.t;
  const auto tick_at = [&](std::int64_t k) { return t0 + k * 1ms + (k % 5) * 10us; };
  std::vector<std::array<double, 2>> applied;
  for (std::int64_t k = 0; k < 1000; ++k) {
    const std::int64_t kind = k % 10;
    if (kind != 7) {
      clock.t = tick_at(k) + (kind == 3 ? 700us : 200us);
      ASSERT_EQ(send(loop, k, u_of(k)), CommandUse::queued) << k;
    }
    applied.push_back(kind == 7 ? u_of(k - 1) : u_of(k));
    clock.t = tick_at(k + 1);
    EXPECT_EQ(loop.wake_at(), t0 + (k + 1) * 1ms) << "tick " << k + 1 << " is due on its schedule";
    loop.poll();
    if (kind == 7) {
      clock.t = tick_at(k) + 1100us;
      ASSERT_EQ(send(loop, k, u_of(k)), CommandUse::late) << k;
    }
  }
  loop.poll();
  ASSERT_EQ(out.summaries.size(), 1u);
  const RunSummary& r = out.summaries[0];
  EXPECT_EQ(r.status, RunStatus::ok);
  EXPECT_EQ(r.steps, 1000);
  EXPECT_EQ(r.message, "");
  EXPECT_EQ(r.late_commands, 200u);  // 100 past the deadline, 100 after their tick
  EXPECT_EQ(r.missing_commands, 100u);
  EXPECT_EQ(r.commanded_steps, 900u);
  EXPECT_EQ(r.held_steps, 100u);
  EXPECT_EQ(r.safe_steps, 0u);
  EXPECT_EQ(r.degraded_steps, 0u);
  EXPECT_EQ(r.jitter.count, 1000u);
  EXPECT_DOUBLE_EQ(r.jitter.max, 40.0);
  EXPECT_DOUBLE_EQ(r.jitter.mean, 20.0);
  EXPECT_EQ(r.exec.count, 900u);
  EXPECT_EQ(out.references, 1001u);
  EXPECT_EQ(out.xi, p.twin(applied));
  EXPECT_EQ(out.notes.size(), 2u) << "the claim and step 0 only";
}

// The ticks of a run in its stride (commands on time, late, missing and held; no policy switched) and the commands
// that reach it: no allocation, no lock (std::mutex and spdlog lock through pthread_mutex_lock), no note (what the
// participant logs).
TEST(RealTimeLoop1kHz, TheTickPathNeitherAllocatesNorLocksNorNotes) {
  const Plant1kHz p(1000);
  FakeClock clock;
  Recorder out(1000);
  PlantLoopConfig config = p.config();
  config.deadline_fraction = 0.5;
  PlantLoop loop(p.parts(), config, out, clock.now());
  serve(loop);
  const TimePoint t0 = clock.t;
  const auto step = [&](std::int64_t k) {
    const std::int64_t kind = k % 10;
    if (kind != 7) {
      clock.t = t0 + k * 1ms + (kind == 3 ? 700us : 200us);
      send(loop, k, u_of(k));
    }
    clock.t = t0 + (k + 1) * 1ms;
    loop.poll();
    if (kind == 7) {
      clock.t = t0 + k * 1ms + 1100us;
      send(loop, k, u_of(k));
    }
  };
  for (std::int64_t k = 0; k < 10; ++k) step(k);  // the first command sizes the queue
  const std::size_t notes = out.notes.size();
  const std::size_t allocations = test::allocation_count();
  const std::size_t locks = test::lock_count();
  for (std::int64_t k = 10; k < 990; ++k) step(k);
  EXPECT_EQ(test::allocation_count(), allocations);
  EXPECT_EQ(test::lock_count(), locks);
  EXPECT_EQ(out.notes.size(), notes);
  EXPECT_EQ(loop.step(), 990);
  EXPECT_FALSE(loop.over());
  // The counters do count.
  std::vector<double> v(4);
  std::mutex m;
  { std::lock_guard lock(m); }
  EXPECT_GT(test::allocation_count(), allocations);
  EXPECT_GT(test::lock_count(), locks);
}

}  // namespace
}  // namespace pma
