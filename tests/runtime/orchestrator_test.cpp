// The run protocol (runtime/orchestrator.hpp) against a fake clock and fake participants: no DDS, no processes. The
// fake clock jumps from event to event, so every deadline is checked to the exact tick, without sleeping.
#include "runtime/orchestrator.hpp"

#include <gtest/gtest.h>

#include <deque>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

namespace pma::runtime {
namespace {

using namespace std::chrono_literals;
using Clock = Orchestrator::Clock;
using Outcome = Orchestrator::Outcome;

/// A clock that stands still until the orchestrator waits; a wait jumps to the next scheduled event (and feeds
/// it) or to the wait's deadline, whichever is first.
class FakeWaiter : public Orchestrator::Waiter {
 public:
  Clock::time_point now() override { return now_; }

  void wait_until(Clock::time_point deadline) override {
    if (++waits_ > 100000) throw std::logic_error("the orchestrator waits forever");
    if (!events_.empty() && events_.front().at <= deadline) {
      Event e = std::move(events_.front());
      events_.pop_front();
      now_ = std::max(now_, e.at);
      e.feed();
      return;
    }
    now_ = std::max(now_, deadline);
  }

  /// Feeds `feed` at t0 + `offset` (events at the same time keep their order).
  void at(Clock::duration offset, std::function<void()> feed) {
    const Clock::time_point when = t0 + offset;
    auto it = events_.begin();
    while (it != events_.end() && it->at <= when) ++it;
    events_.insert(it, Event{when, std::move(feed)});
  }
  /// Feeds `feed` `delay` from now (a participant answering something the orchestrator just did).
  void after(Clock::duration delay, std::function<void()> feed) { at(now_ - t0 + delay, std::move(feed)); }

  /// Seconds since t0.
  double elapsed() const { return std::chrono::duration<double>(now_ - t0).count(); }

  const Clock::time_point t0 = Clock::time_point{} + 1000h;

 private:
  struct Event {
    Clock::time_point at;
    std::function<void()> feed;
  };
  Clock::time_point now_ = t0;
  std::deque<Event> events_;
  long waits_ = 0;
};

Orchestrator::Summary summary_of(const std::string& run_id, double ise) {
  Orchestrator::Summary s;
  s.run_id = run_id;
  s.status = RunStatus::ok;
  s.steps = 300;
  s.metrics.ise = ise;
  s.metrics.ise_axis = {ise / 4.0, 3.0 * ise / 4.0};
  s.period.p99 = 17.5;
  s.late_commands = 2;
  s.wall_time_s = 0.25;
  return s;
}

/// A plant (pid 101), a controller (102) and optionally a monitor (103), and a log of what the orchestrator did
/// with the time it did it (seconds since t0).
class OrchestratorTest : public ::testing::Test {
 protected:
  struct Call {
    std::string what;
    double at;
  };
  struct Failure {
    Orchestrator::Result result;
    double at;
  };

  Orchestrator make(Orchestrator::Options options = {}) {
    Orchestrator::Hooks hooks;
    hooks.start_participants = [this] {
      calls.push_back({"start", clock.elapsed()});
      if (on_start) on_start();
      if (!services.empty()) return services;
      std::vector<Orchestrator::Participant> p{{"plant", next_pid}, {"controller", next_pid + 1}};
      if (with_monitor) p.push_back({"monitor", next_pid + 2});
      next_pid += 10;
      return p;
    };
    hooks.publish_start = [this](const std::string& id) {
      calls.push_back({"START " + id, clock.elapsed()});
      if (on_publish_start) on_publish_start(id);
      return start_accepted;
    };
    hooks.publish_stop = [this](const std::string& id, RunStatus status) {
      calls.push_back({"STOP " + id, clock.elapsed()});
      stop_statuses.push_back(status);
    };
    hooks.on_failure = [this](const Orchestrator::Result& r) { failures.push_back({r, clock.elapsed()}); };
    if (vet) hooks.vet_start = vet;
    return Orchestrator(std::move(options), std::move(hooks), clock);
  }

  std::vector<std::string> what() const {
    std::vector<std::string> w;
    for (const Call& c : calls) w.push_back(c.what);
    return w;
  }
  int count(const std::string& what) const {
    int n = 0;
    for (const Call& c : calls) n += c.what == what ? 1 : 0;
    return n;
  }
  double time_of(const std::string& what) const {
    for (const Call& c : calls) {
      if (c.what == what) return c.at;
    }
    return -1.0;
  }

  /// Every participant of the first start ready at `t`, and the summary writer matched.
  void all_ready_at(Orchestrator& o, Clock::duration t) {
    clock.at(t, [&o] {
      o.on_health(101, ParticipantState::ready, "");
      o.on_health(102, ParticipantState::ready, "");
      o.on_summary_writer_matched(true);
    });
  }

  FakeWaiter clock;
  std::vector<Call> calls;
  std::vector<RunStatus> stop_statuses;
  std::vector<Failure> failures;
  std::int64_t next_pid = 101;
  bool with_monitor = false;
  bool start_accepted = true;
  std::function<void()> on_start;
  std::function<void(const std::string&)> on_publish_start;
  /// When not empty: what start_participants returns (services already running, matched by participant id).
  std::vector<Orchestrator::Participant> services;
  std::function<std::string(const std::string&)> vet;
};

Orchestrator::Run run_of(const std::string& id, Clock::duration summary_timeout = 60s,
                         std::vector<std::string> await_done = {}) {
  return Orchestrator::Run{id, summary_timeout, std::move(await_done)};
}

TEST_F(OrchestratorTest, HappyPathStartsWaitsForEveryoneSendsStartOnceThenStop) {
  with_monitor = true;
  Orchestrator o = make();
  clock.at(1s, [&] { o.on_health(101, ParticipantState::ready, ""); });
  clock.at(2s, [&] { o.on_summary_writer_matched(true); });
  clock.at(3s, [&] { o.on_health(102, ParticipantState::ready, ""); });
  clock.at(4s, [&] { o.on_health(103, ParticipantState::ready, "r1"); });  // the last one: START follows at once
  on_publish_start = [&](const std::string& id) {
    clock.after(500ms, [&o] { o.on_health(101, ParticipantState::running, "r1"); });
    clock.after(2s, [&o, id] { o.on_summary(summary_of(id, 3.125e-4)); });
    clock.after(2500ms, [&o] { o.on_health(103, ParticipantState::done, "r1"); });
  };

  const Orchestrator::Result r = o.run(run_of("r1", 60s, {"monitor"}));

  EXPECT_EQ(r.outcome, Outcome::completed) << r.reason;
  EXPECT_TRUE(r.reason.empty());
  EXPECT_TRUE(r.started);
  EXPECT_EQ(what(), (std::vector<std::string>{"start", "START r1", "STOP r1"}));
  EXPECT_EQ(time_of("start"), 0.0);
  EXPECT_EQ(time_of("START r1"), 4.0);  // not before the monitor's ready
  EXPECT_EQ(time_of("STOP r1"), 6.5);   // not before the monitor's done, which came after the summary
  ASSERT_TRUE(r.summary.has_value());
  EXPECT_EQ(r.summary->run_id, "r1");
  EXPECT_EQ(r.summary->metrics.ise, 3.125e-4);  // copied as received
  EXPECT_EQ(r.summary->metrics.ise_axis, (std::vector<double>{3.125e-4 / 4.0, 3.0 * 3.125e-4 / 4.0}));
  EXPECT_EQ(r.summary->late_commands, 2u);
}

TEST_F(OrchestratorTest, StartWaitsForTheSummaryWriterToMatch) {
  Orchestrator o = make();
  clock.at(1s, [&] {
    o.on_health(101, ParticipantState::ready, "");
    o.on_health(102, ParticipantState::ready, "");
  });
  clock.at(7s, [&] { o.on_summary_writer_matched(true); });
  on_publish_start = [&](const std::string& id) { clock.after(1s, [&o, id] { o.on_summary(summary_of(id, 1.0)); }); };
  const auto r = o.run(run_of("r1"));
  EXPECT_EQ(r.outcome, Outcome::completed) << r.reason;
  EXPECT_EQ(time_of("START r1"), 7.0);
}

TEST_F(OrchestratorTest, ParticipantNeverReadyFailsNamingItAfterTheReadyTimeout) {
  Orchestrator o = make();
  clock.at(1s, [&] {
    o.on_health(101, ParticipantState::ready, "");
    o.on_summary_writer_matched(true);
  });
  clock.at(2s, [&] { o.on_health(102, ParticipantState::running, "other"); });  // busy elsewhere: not ready
  clock.at(3s, [&] { o.on_health(999, ParticipantState::ready, ""); });         // someone else's participant
  const auto r = o.run(run_of("r1"));
  EXPECT_EQ(r.outcome, Outcome::not_ready);
  EXPECT_EQ(r.participant, "controller");
  EXPECT_EQ(r.reason, "the controller did not report ready within 30 s");
  EXPECT_EQ(clock.elapsed(), 30.0);  // exactly the ready timeout, not before
  EXPECT_FALSE(r.started);
  EXPECT_EQ(what(), (std::vector<std::string>{"start"}));  // neither START nor STOP
}

TEST_F(OrchestratorTest, SeveralParticipantsNotReadyAreAllNamed) {
  with_monitor = true;
  Orchestrator::Options options;
  options.ready_timeout = 2500ms;
  Orchestrator o = make(options);
  clock.at(1s, [&] { o.on_health(101, ParticipantState::ready, ""); });
  const auto r = o.run(run_of("r1"));
  EXPECT_EQ(r.outcome, Outcome::not_ready);
  EXPECT_EQ(r.participant, "controller");
  EXPECT_EQ(r.reason, "the controller and the monitor did not report ready within 2.5 s");
  EXPECT_EQ(clock.elapsed(), 2.5);
}

TEST_F(OrchestratorTest, UnmatchedSummaryWriterFailsNamingThePlant) {
  Orchestrator o = make();
  clock.at(1s, [&] {
    o.on_health(101, ParticipantState::ready, "");
    o.on_health(102, ParticipantState::ready, "");
  });
  const auto r = o.run(run_of("r1"));
  EXPECT_EQ(r.outcome, Outcome::not_ready);
  EXPECT_EQ(r.participant, "plant");
  EXPECT_EQ(r.reason, "the plant's summary writer was not matched within 30 s");
  EXPECT_EQ(what(), (std::vector<std::string>{"start"}));
}

TEST_F(OrchestratorTest, NoSummaryFailsAfterItsTimeoutAndStillSendsStop) {
  Orchestrator o = make();
  all_ready_at(o, 2s);
  const auto r = o.run(run_of("r1", 66s));
  EXPECT_EQ(r.outcome, Outcome::no_summary);
  EXPECT_EQ(r.participant, "plant");
  EXPECT_EQ(r.reason, "no summary within 66 s");
  EXPECT_TRUE(r.started);
  EXPECT_FALSE(r.summary.has_value());
  EXPECT_EQ(what(), (std::vector<std::string>{"start", "START r1", "STOP r1"}));
  EXPECT_EQ(time_of("START r1"), 2.0);
  EXPECT_EQ(time_of("STOP r1"), 68.0);  // START + the summary timeout
}

TEST_F(OrchestratorTest, StartIsSentExactlyOnceWhenReadyIsReportedAgainAndAgain) {
  Orchestrator o = make();
  // Heartbeats repeat `ready` every second, before and during the run.
  for (int k = 1; k <= 8; ++k) {
    clock.at(std::chrono::seconds(k), [&] {
      o.on_health(101, ParticipantState::ready, "");
      o.on_health(102, ParticipantState::ready, "");
      o.on_summary_writer_matched(true);
    });
  }
  clock.at(6500ms, [&] { o.on_summary(summary_of("r1", 2.0)); });
  const auto r = o.run(run_of("r1"));
  EXPECT_EQ(r.outcome, Outcome::completed) << r.reason;
  EXPECT_EQ(count("START r1"), 1);
  EXPECT_EQ(time_of("START r1"), 1.0);
  EXPECT_EQ(count("STOP r1"), 1);
}

TEST_F(OrchestratorTest, SummaryOfAnotherRunIsIgnored) {
  Orchestrator o = make();
  all_ready_at(o, 1s);
  clock.at(2s, [&] { o.on_summary(summary_of("r0", 9.0)); });  // a late joiner's copy of an earlier run
  clock.at(3s, [&] { o.on_summary(summary_of("r1", 1.5)); });
  clock.at(4s, [&] { o.on_summary(summary_of("r1", 7.0)); });  // re-delivered: the first one counts
  const auto r = o.run(run_of("r1"));
  EXPECT_EQ(r.outcome, Outcome::completed) << r.reason;
  ASSERT_TRUE(r.summary.has_value());
  EXPECT_EQ(r.summary->metrics.ise, 1.5);
  EXPECT_EQ(time_of("STOP r1"), 3.0);
}

TEST_F(OrchestratorTest, SummaryArrivingWhilePublishStartRunsIsKept) {
  Orchestrator o = make();
  all_ready_at(o, 1s);
  // A 5-step run can end before the START write returns.
  on_publish_start = [&](const std::string& id) { o.on_summary(summary_of(id, 4.0)); };
  const auto r = o.run(run_of("r1"));
  EXPECT_EQ(r.outcome, Outcome::completed) << r.reason;
  EXPECT_EQ(time_of("STOP r1"), 1.0);
}

TEST_F(OrchestratorTest, ParticipantExitingBeforeReadyFailsNamingItWithoutStart) {
  Orchestrator o = make();
  clock.at(1s, [&] { o.on_health(101, ParticipantState::ready, ""); });
  clock.at(2s, [&] { o.on_participant_exited("controller", 102, "exited with status 1"); });
  const auto r = o.run(run_of("r1"));
  EXPECT_EQ(r.outcome, Outcome::exited);
  EXPECT_EQ(r.participant, "controller");
  EXPECT_EQ(r.pid, 102);
  EXPECT_EQ(r.reason, "the controller (pid 102) exited with status 1");
  EXPECT_TRUE(failures.empty());    // not started: nothing to stop
  EXPECT_EQ(clock.elapsed(), 2.0);  // at once, not at the ready timeout
  EXPECT_EQ(what(), (std::vector<std::string>{"start"}));
}

/// Every way a started run can end sends STOP exactly once, after its START.
TEST_F(OrchestratorTest, StopIsAlwaysSentAtTheEndOfAStartedRun) {
  struct Case {
    const char* name;
    std::function<void(Orchestrator&, FakeWaiter&)> after_start;
    Outcome outcome;
    bool accepted = true;
  };
  const std::vector<Case> cases{
      {"plant exits",
       [](Orchestrator& o, FakeWaiter& c) {
         c.after(1s, [&o] { o.on_participant_exited("plant", 101, "was killed by SIGKILL"); });
       },
       Outcome::exited},
      {"no summary", [](Orchestrator&, FakeWaiter&) {}, Outcome::no_summary},
      {"monitor never done",
       [](Orchestrator& o, FakeWaiter& c) { c.after(1s, [&o] { o.on_summary(summary_of("r1", 1.0)); }); },
       Outcome::not_done},
      {"interrupted", [](Orchestrator& o, FakeWaiter& c) { c.after(1s, [&o] { o.on_interrupted(); }); },
       Outcome::interrupted},
      {"START refused", [](Orchestrator&, FakeWaiter&) {}, Outcome::start_refused, false},
      {"completed",
       [](Orchestrator& o, FakeWaiter& c) {
         c.after(1s, [&o] { o.on_summary(summary_of("r1", 1.0)); });
         c.after(2s, [&o] { o.on_health(103, ParticipantState::done, "r1"); });
       },
       Outcome::completed},
  };
  for (const Case& k : cases) {
    SCOPED_TRACE(k.name);
    calls.clear();
    next_pid = 101;
    with_monitor = true;
    start_accepted = k.accepted;
    FakeWaiter fresh;
    Orchestrator::Hooks hooks;
    hooks.start_participants = [&] {
      calls.push_back({"start", 0.0});
      return std::vector<Orchestrator::Participant>{{"plant", 101}, {"controller", 102}, {"monitor", 103}};
    };
    Orchestrator* self = nullptr;
    hooks.publish_start = [&](const std::string& id) {
      calls.push_back({"START " + id, fresh.elapsed()});
      k.after_start(*self, fresh);
      return k.accepted;
    };
    hooks.publish_stop = [&](const std::string& id, RunStatus) { calls.push_back({"STOP " + id, fresh.elapsed()}); };
    Orchestrator o({}, hooks, fresh);
    self = &o;
    fresh.at(1s, [&o] {
      for (std::int64_t pid : {101, 102, 103}) o.on_health(pid, ParticipantState::ready, "");
      o.on_summary_writer_matched(true);
    });
    const auto r = o.run(run_of("r1", 10s, {"monitor"}));
    EXPECT_EQ(r.outcome, k.outcome) << r.reason;
    EXPECT_TRUE(r.started);
    EXPECT_EQ(what(), (std::vector<std::string>{"start", "START r1", "STOP r1"}));
  }
}

TEST_F(OrchestratorTest, AwaitedParticipantMustReportDoneForThisRun) {
  with_monitor = true;
  Orchestrator o = make();
  clock.at(1s, [&] {
    for (std::int64_t pid : {101, 102, 103}) o.on_health(pid, ParticipantState::ready, "");
    o.on_summary_writer_matched(true);
  });
  on_publish_start = [&](const std::string& id) {
    clock.after(1s, [&o, id] { o.on_summary(summary_of(id, 1.0)); });
    // An earlier run's files, not this one's.
    clock.after(2s, [&o] { o.on_health(103, ParticipantState::done, "r0"); });
  };
  const auto r = o.run(run_of("r1", 10s, {"monitor"}));
  EXPECT_EQ(r.outcome, Outcome::not_done);
  EXPECT_EQ(r.participant, "monitor");
  EXPECT_EQ(r.reason, "the monitor did not report done within 60 s");
  ASSERT_TRUE(r.summary.has_value());  // what did arrive is handed back
  EXPECT_EQ(r.summary->metrics.ise, 1.0);
  EXPECT_EQ(time_of("STOP r1"), 62.0);  // the summary at 2 s, then the done timeout
}

TEST_F(OrchestratorTest, InterruptEndsTheWaitAfterItsGrace) {
  Orchestrator::Options options;
  options.interrupt_grace = 7s;
  Orchestrator o = make(options);
  all_ready_at(o, 1s);
  clock.at(5s, [&] { o.on_interrupted(); });
  const auto r = o.run(run_of("r1", 120s));
  EXPECT_EQ(r.outcome, Outcome::interrupted);
  EXPECT_EQ(r.reason, "interrupted");
  EXPECT_EQ(time_of("STOP r1"), 12.0);
  EXPECT_EQ(stop_statuses, std::vector<RunStatus>{RunStatus::interrupted});
  // The grace is counted once: a later run ends at once.
  const auto again = o.run(run_of("r2", 120s));
  EXPECT_EQ(again.outcome, Outcome::interrupted);
  EXPECT_EQ(time_of("STOP r2"), 12.0);
}

TEST_F(OrchestratorTest, ConsecutiveRunsReuseTheParticipantsUntilOneExits) {
  Orchestrator o = make();
  all_ready_at(o, 1s);
  on_publish_start = [&](const std::string& id) { clock.after(1s, [&o, id] { o.on_summary(summary_of(id, 1.0)); }); };
  EXPECT_EQ(o.run(run_of("w-1")).outcome, Outcome::completed);
  // After a run the plant and controller report `done`, not `ready`: the next run does not wait for them again.
  o.on_health(101, ParticipantState::done, "w-1");
  o.on_health(102, ParticipantState::done, "w-1");
  EXPECT_EQ(o.run(run_of("w-2")).outcome, Outcome::completed);
  EXPECT_EQ(count("start"), 1);

  // The controller dies between runs: the next run starts new participants (pids 111, 112) and waits for them.
  o.on_participant_exited("controller", 102, "exited with status 0");
  on_start = [&] {
    clock.after(3s, [&o] {
      o.on_health(111, ParticipantState::ready, "");
      o.on_health(112, ParticipantState::ready, "");
    });
  };
  const double restarted_at = clock.elapsed();
  const auto r = o.run(run_of("w-3"));
  EXPECT_EQ(r.outcome, Outcome::completed) << r.reason;
  EXPECT_EQ(count("start"), 2);
  EXPECT_EQ(time_of("START w-3"), restarted_at + 3.0);
  EXPECT_EQ(what(), (std::vector<std::string>{"start", "START w-1", "STOP w-1", "START w-2", "STOP w-2", "start",
                                              "START w-3", "STOP w-3"}));
}

TEST_F(OrchestratorTest, FailedBringUpIsRetriedByTheNextRun) {
  Orchestrator::Options options;
  options.ready_timeout = 5s;
  Orchestrator o = make(options);
  EXPECT_EQ(o.run(run_of("w-1")).outcome, Outcome::not_ready);
  on_start = [&] {
    clock.after(1s, [&o] {
      o.on_health(111, ParticipantState::ready, "");
      o.on_health(112, ParticipantState::ready, "");
      o.on_summary_writer_matched(true);
    });
  };
  on_publish_start = [&](const std::string& id) { clock.after(1s, [&o, id] { o.on_summary(summary_of(id, 1.0)); }); };
  const auto r = o.run(run_of("w-2"));
  EXPECT_EQ(r.outcome, Outcome::completed) << r.reason;
  EXPECT_EQ(what(), (std::vector<std::string>{"start", "start", "START w-2", "STOP w-2"}));
}

TEST_F(OrchestratorTest, ExitOfAParticipantNotStartedIsIgnored) {
  Orchestrator o = make();
  all_ready_at(o, 1s);
  clock.at(2s, [&] { o.on_participant_exited("injector", 555, "was killed by SIGKILL"); });
  clock.at(2500ms, [&] { o.on_participant_exited("controller", 999, "exited with status 1"); });  // not ours
  clock.at(3s, [&] { o.on_summary(summary_of("r1", 1.0)); });
  EXPECT_EQ(o.run(run_of("r1")).outcome, Outcome::completed);
}

TEST_F(OrchestratorTest, AwaitingARoleThatIsNotAParticipantIsRefused) {
  Orchestrator o = make();
  all_ready_at(o, 1s);
  EXPECT_THROW(o.run(run_of("r1", 10s, {"monitor"})), std::invalid_argument);
  EXPECT_EQ(count("START r1"), 0);
}

/// The plant (101), the controller (102) and the monitor (103) ready at 1 s; START follows at once.
class OrchestratorFailureTest : public OrchestratorTest {
 protected:
  Orchestrator make_supervising(Clock::duration wind_down = 2s) {
    with_monitor = true;
    Orchestrator::Options options;
    options.wind_down = wind_down;
    options.interrupt_grace = 1500ms;
    options.stop_on_interrupt = true;
    return make(options);
  }
  void ready(Orchestrator& o) {
    clock.at(1s, [&o] {
      for (std::int64_t pid : {101, 102, 103}) o.on_health(pid, ParticipantState::ready, "");
      o.on_summary_writer_matched(true);
    });
  }
  Orchestrator::Summary stopped_summary(RunStatus status) {
    Orchestrator::Summary s = summary_of("r1", 0.5);
    s.status = status;
    s.steps = 120;
    return s;
  }
};

TEST_F(OrchestratorFailureTest, KilledParticipantIsReportedAtOnceThenStopAndTheRecordIsAwaited) {
  Orchestrator o = make_supervising();
  ready(o);
  clock.at(3s, [&] { o.on_participant_exited("controller", 102, "was killed by SIGKILL"); });
  // The plant ends the run on STOP and publishes its summary; the monitor writes the files of what it saw.
  on_publish_start = [&](const std::string&) {
    clock.at(3100ms, [&] { o.on_summary(stopped_summary(RunStatus::aborted)); });
    clock.at(3600ms, [&] { o.on_health(103, ParticipantState::done, "r1"); });
  };
  const auto r = o.run(run_of("r1", 60s, {"monitor"}));
  EXPECT_EQ(r.outcome, Outcome::exited);
  EXPECT_EQ(r.participant, "controller");
  EXPECT_EQ(r.pid, 102);
  EXPECT_EQ(r.reason, "the controller (pid 102) was killed by SIGKILL");
  ASSERT_EQ(failures.size(), 1u);  // reported when it happened, before the wind-down
  EXPECT_EQ(failures[0].at, 3.0);
  EXPECT_EQ(failures[0].result.reason, r.reason);
  EXPECT_EQ(time_of("STOP r1"), 3.0);
  EXPECT_EQ(stop_statuses, std::vector<RunStatus>{RunStatus::aborted});  // a lost participant aborts the run
  EXPECT_EQ(clock.elapsed(), 3.6);  // the monitor's done, well within the 2 s wind-down
  ASSERT_TRUE(r.summary.has_value());
  EXPECT_EQ(r.summary->status, RunStatus::aborted);
  EXPECT_EQ(r.summary->steps, 120u);
}

// The plant killed: no summary can come, but the monitor records the run of a plant it saw go (its liveliness
// lapsed), so its done is awaited, within the wind-down.
TEST_F(OrchestratorFailureTest, KilledSummaryWriterWaitsForTheMonitorsRecordWithinTheWindDown) {
  Orchestrator o = make_supervising(4s);
  ready(o);
  clock.at(3s, [&] { o.on_participant_exited("plant", 101, "was killed by SIGKILL"); });
  clock.at(6500ms, [&] { o.on_health(103, ParticipantState::done, "r1"); });
  const auto r = o.run(run_of("r1", 60s, {"monitor"}));
  EXPECT_EQ(r.outcome, Outcome::exited);
  EXPECT_EQ(r.reason, "the plant (pid 101) was killed by SIGKILL");
  EXPECT_EQ(time_of("STOP r1"), 3.0);
  EXPECT_EQ(clock.elapsed(), 6.5);  // the monitor's record of the lost plant
  EXPECT_FALSE(r.summary.has_value());
}

TEST_F(OrchestratorFailureTest, KilledSummaryWriterWithoutTheMonitorsRecordIsBoundedByTheWindDown) {
  Orchestrator o = make_supervising(4s);
  ready(o);
  clock.at(3s, [&] { o.on_participant_exited("plant", 101, "was killed by SIGKILL"); });
  const auto r = o.run(run_of("r1", 60s, {"monitor"}));
  EXPECT_EQ(r.outcome, Outcome::exited);
  EXPECT_EQ(clock.elapsed(), 7.0);  // STOP, then the 4 s wind-down and no longer
}

TEST_F(OrchestratorFailureTest, WindDownIsBounded) {
  Orchestrator o = make_supervising(2s);
  ready(o);
  clock.at(3s, [&] { o.on_participant_exited("controller", 102, "exited with status 3"); });
  const auto r = o.run(run_of("r1", 60s, {"monitor"}));
  EXPECT_EQ(r.reason, "the controller (pid 102) exited with status 3");
  EXPECT_EQ(time_of("STOP r1"), 3.0);
  EXPECT_EQ(clock.elapsed(), 5.0);  // STOP + the wind-down, and no longer
}

TEST_F(OrchestratorFailureTest, WindDownSkipsTheDoneOfAnAwaitedParticipantThatExited) {
  Orchestrator o = make_supervising();
  ready(o);
  clock.at(3s, [&] { o.on_participant_exited("monitor", 103, "was killed by SIGKILL"); });
  clock.at(3200ms, [&] { o.on_summary(stopped_summary(RunStatus::stopped)); });
  const auto r = o.run(run_of("r1", 60s, {"monitor"}));
  EXPECT_EQ(r.outcome, Outcome::exited);
  EXPECT_EQ(r.participant, "monitor");
  EXPECT_EQ(clock.elapsed(), 3.2);  // the summary, and no wait for a done that cannot come
  EXPECT_TRUE(r.summary.has_value());
}

TEST_F(OrchestratorFailureTest, FirstOfSeveralExitsIsNamed) {
  Orchestrator o = make_supervising();
  ready(o);
  clock.at(3s, [&] {
    o.on_participant_exited("controller", 102, "was killed by SIGKILL");
    o.on_participant_exited("plant", 101, "exited with status 1");
    o.on_participant_exited("controller", 102, "exited with status 0");  // reported again: the first one counts
  });
  const auto r = o.run(run_of("r1", 60s, {"monitor"}));
  EXPECT_EQ(r.reason, "the controller (pid 102) was killed by SIGKILL");
  EXPECT_EQ(clock.elapsed(), 5.0);  // the plant is gone too: no summary; the monitor's record, within the wind-down
}

TEST_F(OrchestratorFailureTest, TimeoutStopsTheRunAndWaitsForItsRecord) {
  Orchestrator o = make_supervising();
  ready(o);
  on_publish_start = [&](const std::string&) {
    // The plant answers STOP (at 1 + 10 s) with a `stopped` summary; the monitor records it.
    clock.at(11200ms, [&] { o.on_summary(stopped_summary(RunStatus::stopped)); });
    clock.at(11500ms, [&] { o.on_health(103, ParticipantState::done, "r1"); });
  };
  const auto r = o.run(run_of("r1", 10s, {"monitor"}));
  EXPECT_EQ(r.outcome, Outcome::no_summary);
  EXPECT_EQ(r.pid, 101);
  EXPECT_EQ(time_of("STOP r1"), 11.0);
  EXPECT_EQ(clock.elapsed(), 11.5);
  ASSERT_TRUE(r.summary.has_value());
  EXPECT_EQ(r.summary->status, RunStatus::stopped);
}

TEST_F(OrchestratorFailureTest, InterruptPublishesStopInterruptedAtOnceThenAwaitsTheSummaryAndFiles) {
  Orchestrator o = make_supervising();
  ready(o);
  clock.at(5s, [&] { o.on_interrupted(); });
  clock.at(5100ms, [&] { o.on_summary(stopped_summary(RunStatus::interrupted)); });
  clock.at(5600ms, [&] { o.on_health(103, ParticipantState::done, "r1"); });
  const auto r = o.run(run_of("r1", 60s, {"monitor"}));
  EXPECT_EQ(r.outcome, Outcome::interrupted);
  EXPECT_TRUE(r.started);
  EXPECT_EQ(time_of("STOP r1"), 5.0);
  EXPECT_EQ(stop_statuses, std::vector<RunStatus>{RunStatus::interrupted});
  ASSERT_EQ(failures.size(), 1u);
  EXPECT_EQ(failures[0].result.outcome, Outcome::interrupted);
  EXPECT_EQ(failures[0].at, 5.0);
  EXPECT_EQ(clock.elapsed(), 5.6);
  ASSERT_TRUE(r.summary.has_value());
  EXPECT_EQ(r.summary->status, RunStatus::interrupted);
}

TEST_F(OrchestratorFailureTest, InterruptedRunWaitsAtMostTheGrace) {
  Orchestrator o = make_supervising();
  ready(o);
  clock.at(5s, [&] { o.on_interrupted(); });
  clock.at(5100ms, [&] { o.on_summary(stopped_summary(RunStatus::interrupted)); });  // the monitor never reports
  const auto r = o.run(run_of("r1", 60s, {"monitor"}));
  EXPECT_EQ(r.outcome, Outcome::interrupted);
  EXPECT_EQ(clock.elapsed(), 6.5);  // the interrupt + the 1.5 s grace
  EXPECT_TRUE(r.summary.has_value());
}

TEST_F(OrchestratorFailureTest, InterruptDuringAWindDownShortensIt) {
  Orchestrator o = make_supervising(10s);
  ready(o);
  clock.at(3s, [&] { o.on_participant_exited("controller", 102, "was killed by SIGKILL"); });
  clock.at(4s, [&] { o.on_interrupted(); });
  const auto r = o.run(run_of("r1", 60s, {"monitor"}));
  EXPECT_EQ(r.outcome, Outcome::exited);  // what happened first
  EXPECT_EQ(clock.elapsed(), 5.5);        // the interrupt's grace, not the 10 s wind-down
}

TEST_F(OrchestratorFailureTest, InterruptBeforeStartEndsTheBringUpAtOnce) {
  Orchestrator o = make_supervising();
  clock.at(500ms, [&] { o.on_interrupted(); });
  ready(o);
  const auto r = o.run(run_of("r1", 60s, {"monitor"}));
  EXPECT_EQ(r.outcome, Outcome::interrupted);
  EXPECT_FALSE(r.started);
  EXPECT_EQ(clock.elapsed(), 0.5);
  EXPECT_EQ(what(), (std::vector<std::string>{"start"}));  // neither START nor STOP
}

TEST_F(OrchestratorFailureTest, CompletedRunIsNotWoundDown) {
  Orchestrator o = make_supervising();
  ready(o);
  clock.at(2s, [&] { o.on_summary(summary_of("r1", 1.0)); });
  clock.at(2500ms, [&] { o.on_health(103, ParticipantState::done, "r1"); });
  clock.at(2600ms, [&] { o.on_participant_exited("controller", 102, "exited with status 0"); });  // after the end
  const auto r = o.run(run_of("r1", 60s, {"monitor"}));
  EXPECT_EQ(r.outcome, Outcome::completed) << r.reason;
  EXPECT_TRUE(failures.empty());
  EXPECT_EQ(time_of("STOP r1"), 2.5);
  EXPECT_EQ(stop_statuses, std::vector<RunStatus>{RunStatus::stopped});
}

TEST_F(OrchestratorTest, MissingHookIsRefusedAtConstruction) {
  Orchestrator::Hooks hooks;
  hooks.start_participants = [] { return std::vector<Orchestrator::Participant>{}; };
  EXPECT_THROW(Orchestrator({}, hooks, clock), std::invalid_argument);
}

// Services already on the domain (`pma start`): in containers or on other machines they may all be PID 1, so they
// are matched by participant id, and a service that served runs before is ready when it is idle.

TEST_F(OrchestratorTest, ServicesSharingAPidAreMatchedByTheirParticipantId) {
  services = {{"plant", 1, "plant-a"}, {"controller", 1, "controller-b"}, {"monitor", 1, "monitor-c"}};
  Orchestrator o = make();
  clock.at(1s, [&] {
    o.on_health(1, ParticipantState::done, "earlier", "plant-a");  // served a run before: idle
    o.on_health(1, ParticipantState::ready, "", "monitor-c");
    o.on_summary_writer_matched(true);
  });
  clock.at(2s, [&] { o.on_health(1, ParticipantState::ready, "", "controller-z"); });  // another PID 1: not it
  clock.at(3s, [&] { o.on_health(1, ParticipantState::degraded, "", "controller-b"); });
  on_publish_start = [&](const std::string& id) {
    clock.after(1s, [&o, id] { o.on_summary(summary_of(id, 2.0)); });
    clock.after(2s, [&o] { o.on_health(1, ParticipantState::done, "r1", "monitor-other"); });  // not its monitor
    clock.after(4s, [&o] { o.on_health(1, ParticipantState::done, "r1", "monitor-c"); });
  };
  const auto r = o.run(run_of("r1", 60s, {"monitor"}));
  EXPECT_EQ(r.outcome, Outcome::completed) << r.reason;
  EXPECT_EQ(time_of("START r1"), 3.0);  // the controller's own health, not the other PID 1's at 2 s
  EXPECT_EQ(time_of("STOP r1"), 7.0);   // the chosen monitor's done, not the other one's at 5 s
}

TEST_F(OrchestratorTest, AServiceRunningAnotherRunIsNotReadyUntilIdle) {
  services = {{"plant", 7, "plant-a"}, {"controller", 8, "controller-b"}};
  Orchestrator::Options options;
  options.ready_timeout = 10s;
  Orchestrator o = make(options);
  clock.at(1s, [&] {
    o.on_health(7, ParticipantState::running, "other", "plant-a");
    o.on_health(8, ParticipantState::failed, "older", "controller-b");  // failed is idle too
    o.on_summary_writer_matched(true);
  });
  clock.at(5s, [&] { o.on_health(7, ParticipantState::done, "other", "plant-a"); });
  on_publish_start = [&](const std::string& id) { clock.after(1s, [&o, id] { o.on_summary(summary_of(id, 1.0)); }); };
  const auto r = o.run(run_of("r1"));
  EXPECT_EQ(r.outcome, Outcome::completed) << r.reason;
  EXPECT_EQ(time_of("START r1"), 5.0);
}

TEST_F(OrchestratorTest, AServiceThatNeverGetsIdleIsNamedNotReady) {
  services = {{"plant", 7, "plant-a"}, {"controller", 8, "controller-b"}};
  Orchestrator::Options options;
  options.ready_timeout = 4s;
  Orchestrator o = make(options);
  clock.at(1s, [&] {
    o.on_health(7, ParticipantState::ready, "", "plant-a");
    o.on_health(8, ParticipantState::stopping, "", "controller-b");  // leaving: not idle
    o.on_health(8, ParticipantState::ready, "", "");                 // a sample of PID 8 without its id: not it
    o.on_summary_writer_matched(true);
  });
  const auto r = o.run(run_of("r1"));
  EXPECT_EQ(r.outcome, Outcome::not_ready);
  EXPECT_EQ(r.participant, "controller");
  EXPECT_EQ(r.pid, 8);
  EXPECT_EQ(r.reason, "the controller did not report ready within 4 s");
  EXPECT_EQ(clock.elapsed(), 4.0);
}

TEST_F(OrchestratorTest, ADoneOfAnEarlierRunOfTheSameIdDoesNotCount) {
  services = {{"plant", 1, "plant-a"}, {"controller", 1, "controller-b"}, {"monitor", 1, "monitor-c"}};
  Orchestrator o = make();
  clock.at(1s, [&] {
    o.on_health(1, ParticipantState::ready, "", "plant-a");
    o.on_health(1, ParticipantState::ready, "", "controller-b");
    o.on_health(1, ParticipantState::done, "r1", "monitor-c");  // its files of an earlier r1
    o.on_summary_writer_matched(true);
  });
  on_publish_start = [&](const std::string& id) {
    clock.after(1s, [&o, id] { o.on_summary(summary_of(id, 1.0)); });
    clock.after(6s, [&o] { o.on_health(1, ParticipantState::done, "r1", "monitor-c"); });
  };
  const auto r = o.run(run_of("r1", 60s, {"monitor"}));
  EXPECT_EQ(r.outcome, Outcome::completed) << r.reason;
  EXPECT_EQ(time_of("START r1"), 1.0);
  EXPECT_EQ(time_of("STOP r1"), 7.0);  // the new done, not the one heard before START
}

TEST_F(OrchestratorTest, ChildrenAreMatchedByPidWhateverParticipantIdTheirHealthCarries) {
  Orchestrator o = make();
  clock.at(1s, [&] {
    o.on_health(101, ParticipantState::ready, "", "plant-1234-abcd");
    o.on_health(999, ParticipantState::ready, "", "controller-someone-else");  // not a child
    o.on_summary_writer_matched(true);
  });
  clock.at(2s, [&] { o.on_health(102, ParticipantState::ready, "", "controller-5678-ef01"); });
  on_publish_start = [&](const std::string& id) { clock.after(1s, [&o, id] { o.on_summary(summary_of(id, 1.0)); }); };
  const auto r = o.run(run_of("r1"));
  EXPECT_EQ(r.outcome, Outcome::completed) << r.reason;
  EXPECT_EQ(time_of("START r1"), 2.0);
}

TEST_F(OrchestratorTest, VetRefusesTheRunBeforeStartOnceEveryoneIsReady) {
  std::vector<double> vetted_at;
  vet = [&](const std::string& id) {
    vetted_at.push_back(clock.elapsed());
    return id == "r1" ? std::string("refused: another plant serves r1") : std::string();
  };
  Orchestrator o = make();
  all_ready_at(o, 2s);
  const auto r = o.run(run_of("r1"));
  EXPECT_EQ(r.outcome, Outcome::start_refused);
  EXPECT_FALSE(r.started);
  EXPECT_EQ(r.reason, "refused: another plant serves r1");
  EXPECT_EQ(vetted_at, (std::vector<double>{2.0}));
  EXPECT_EQ(what(), (std::vector<std::string>{"start"}));  // neither START nor STOP
  EXPECT_TRUE(failures.empty());

  // An empty text lets the next run through.
  on_publish_start = [&](const std::string& id) { clock.after(1s, [&o, id] { o.on_summary(summary_of(id, 1.0)); }); };
  const auto r2 = o.run(run_of("r2"));
  EXPECT_EQ(r2.outcome, Outcome::completed) << r2.reason;
  EXPECT_EQ(count("START r2"), 1);
}

}  // namespace
}  // namespace pma::runtime
