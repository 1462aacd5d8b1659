// The DDS side of the run protocol (transport/run_session.hpp) in one process, against a fake plant played by the
// test: health reported with the test's own PID, START answered with a summary whose every field differs. It checks
// the wiring the fake-clock tests of runtime/orchestrator cannot: what the readers feed, what the writer publishes,
// and the summary converted field by field.
#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "idl/pmaPubSubTypes.h"
#include "transport/dds_node.hpp"
#include "transport/health.hpp"
#include "transport/messages.hpp"
#include "transport/run_session.hpp"

namespace pma::net {
namespace {

using namespace std::chrono_literals;
using Outcome = runtime::Orchestrator::Outcome;

// Domain ids: 205..209 for this file; every test has its own.

msg::EpisodeSummary distinct_summary(const std::string& run_id) {
  msg::EpisodeSummary s;
  s.run_id(run_id);
  s.status(msg::RUN_DIVERGED);
  s.message("every field differs");
  s.steps(301);
  s.ise(0.1 + 1e-17);
  s.ise_axis({0.25, 0.5});
  s.iae(2.0);
  s.itae(3.0);
  s.final_error(4.0);
  s.max_error(5.0);
  msg::LoopStatistics l;
  l.period_mean_us(11.0);
  l.period_p50_us(12.0);
  l.period_p99_us(13.0);
  l.period_max_us(14.0);
  l.jitter_mean_us(15.0);
  l.jitter_p99_us(16.0);
  l.jitter_max_us(17.0);
  l.exec_mean_us(18.0);
  l.exec_p99_us(19.0);
  l.exec_max_us(20.0);
  l.late_commands(21);
  l.missing_commands(22);
  s.loop(l);
  s.rejected_samples(23);
  s.rejected_injections(24);
  s.controller_faults(25);
  s.wall_time_s(26.0);
  s.abort_step(27);
  s.abort_time_s(28.0);
  s.degraded_steps(29);
  s.clipped_commands(30);
  s.handovers(31);
  msg::RejectedCommands r;
  r.unauthorised(32);
  r.not_finite(33);
  r.wrong_dimension(34);
  r.beyond_u_max(35);
  r.duplicate(36);
  r.old_step(37);
  r.future_step(38);
  r.unknown_run(39);
  s.rejected(r);
  return s;
}

/// A plant that reports ready and answers every START with distinct_summary; it records the commands it got.
class FakePlant {
 public:
  explicit FakePlant(int domain, bool answers = true)
      : node_(domain, "fake-plant", Transport::shm), health_(node_, msg::ROLE_PLANT), answers_(answers) {
    summary_ = &node_.make_writer(topics::kSummary);
    node_.make_reader(topics::kEpisode, [this](const msg::EpisodeControl& c) {
      {
        std::lock_guard lock(mutex_);
        commands_.push_back(c.command() == msg::EPISODE_START ? "START " + c.run_id().to_string()
                                                              : "STOP " + c.run_id().to_string());
      }
      changed_.notify_all();
      if (answers_ && c.command() == msg::EPISODE_START) summary_->write(distinct_summary(c.run_id().to_string()));
    });
    health_.report(runtime::ParticipantState::ready);
  }
  ~FakePlant() { node_.close_callbacks(); }

  /// The commands received once `n` arrived (within 20 s), or those received by then.
  std::vector<std::string> commands(std::size_t n) {
    std::unique_lock lock(mutex_);
    changed_.wait_for(lock, 20s, [&] { return commands_.size() >= n; });
    return commands_;
  }

 private:
  std::mutex mutex_;
  std::condition_variable changed_;
  std::vector<std::string> commands_;
  DdsNode node_;
  HealthReporter health_;
  Writer<msg::EpisodeSummary>* summary_ = nullptr;
  bool answers_;
};

RunSessionOptions options(int domain) {
  RunSessionOptions o;
  o.domain = domain;
  o.name = "test-run-session";
  o.protocol.ready_timeout = 20s;
  return o;
}

RunParticipants this_process_as(std::vector<runtime::Orchestrator::Participant> participants) {
  RunParticipants p;
  p.start = [participants] { return participants; };
  p.exited = [] { return std::optional<std::string>(); };
  return p;
}

TEST(RunSession, RunsTheProtocolOverDdsAndConvertsEverySummaryField) {
  FakePlant plant(205);
  RunSession session(options(205), this_process_as({{"plant", ::getpid()}}));
  const auto r = session.run(episode_start("rs-1", "{}"), 20s);
  ASSERT_EQ(r.outcome, Outcome::completed) << r.reason;
  ASSERT_TRUE(r.summary.has_value());
  const runtime::RunSummary& s = *r.summary;
  EXPECT_EQ(s.run_id, "rs-1");
  EXPECT_EQ(s.status, runtime::RunStatus::diverged);
  EXPECT_EQ(s.message, "every field differs");
  EXPECT_EQ(s.steps, 301);
  EXPECT_EQ(s.metrics.ise, 0.1 + 1e-17);  // bit for bit
  EXPECT_EQ(s.metrics.ise_axis, (std::vector<double>{0.25, 0.5}));
  EXPECT_EQ(s.metrics.iae, 2.0);
  EXPECT_EQ(s.metrics.itae, 3.0);
  EXPECT_EQ(s.metrics.final_error, 4.0);
  EXPECT_EQ(s.metrics.max_error, 5.0);
  EXPECT_EQ(s.period.mean, 11.0);
  EXPECT_EQ(s.period.p50, 12.0);
  EXPECT_EQ(s.period.p99, 13.0);
  EXPECT_EQ(s.period.max, 14.0);
  EXPECT_EQ(s.jitter.mean, 15.0);
  EXPECT_EQ(s.jitter.p99, 16.0);
  EXPECT_EQ(s.jitter.max, 17.0);
  EXPECT_EQ(s.exec.mean, 18.0);
  EXPECT_EQ(s.exec.p99, 19.0);
  EXPECT_EQ(s.exec.max, 20.0);
  EXPECT_EQ(s.late_commands, 21u);
  EXPECT_EQ(s.missing_commands, 22u);
  EXPECT_EQ(s.rejected_samples, 23u);
  EXPECT_EQ(s.rejected_injections, 24u);
  EXPECT_EQ(s.controller_faults, 25u);
  EXPECT_EQ(s.wall_time_s, 26.0);
  EXPECT_EQ(s.abort_step, 27);
  EXPECT_EQ(s.abort_time_s, 28.0);
  EXPECT_EQ(s.degraded_steps, 29u);
  EXPECT_EQ(s.clipped_commands, 30u);
  EXPECT_EQ(s.handovers, 31u);
  EXPECT_EQ(s.rejected, (runtime::RejectedCommands{32, 33, 34, 35, 36, 37, 38, 39}));
  EXPECT_EQ(plant.commands(2), (std::vector<std::string>{"START rs-1", "STOP rs-1"}));
}

TEST(RunSession, ConsecutiveRunsThroughOneSessionEachGetTheirOwnSummary) {
  FakePlant plant(206);
  RunSessionOptions o = options(206);
  o.unregister_finished_runs = true;
  int starts = 0;
  RunParticipants p = this_process_as({{"plant", ::getpid()}});
  p.start = [&starts] {
    ++starts;
    return std::vector<runtime::Orchestrator::Participant>{{"plant", ::getpid()}};
  };
  RunSession session(std::move(o), std::move(p));
  for (const char* id : {"w-1", "w-2", "w-3"}) {
    const auto r = session.run(episode_start(id, "{}"), 20s);
    ASSERT_EQ(r.outcome, Outcome::completed) << id << ": " << r.reason;
    EXPECT_EQ(r.summary->run_id, id);
  }
  EXPECT_EQ(starts, 1);
  EXPECT_EQ(plant.commands(6),
            (std::vector<std::string>{"START w-1", "STOP w-1", "START w-2", "STOP w-2", "START w-3", "STOP w-3"}));
}

TEST(RunSession, ParticipantThatNeverReportsIsNamed) {
  FakePlant plant(207);
  RunSessionOptions o = options(207);
  o.protocol.ready_timeout = 3s;
  // PID 1 (init) publishes no health on this domain.
  RunSession session(std::move(o), this_process_as({{"plant", ::getpid()}, {"controller", 1}}));
  const auto r = session.run(episode_start("rs-2", "{}"), 20s);
  EXPECT_EQ(r.outcome, Outcome::not_ready);
  EXPECT_EQ(r.participant, "controller");
  EXPECT_EQ(r.reason, "the controller did not report ready within 3 s");
  EXPECT_FALSE(r.started);
}

TEST(RunSession, ExitedParticipantEndsTheRunAndStopIsStillSent) {
  FakePlant plant(208, false);  // never answers: the run can only end by the exit
  std::atomic<bool> started{false};
  RunParticipants p = this_process_as({{"plant", ::getpid()}});
  p.exited = [&]() -> std::optional<std::string> {
    if (started.load()) return std::string("plant");
    return std::nullopt;
  };
  RunSession session(options(208), std::move(p));
  // The exit is reported once START went out: the fake plant's record of it is the witness.
  std::thread witness([&] {
    plant.commands(1);
    started.store(true);
  });
  const auto r = session.run(episode_start("rs-3", "{}"), 60s);
  witness.join();
  EXPECT_EQ(r.outcome, Outcome::exited);
  EXPECT_EQ(r.participant, "plant");
  EXPECT_TRUE(r.started);
  EXPECT_EQ(plant.commands(2), (std::vector<std::string>{"START rs-3", "STOP rs-3"}));
}

}  // namespace
}  // namespace pma::net
