// The worker pool's scheduler on a fake clock, without DDS: capacity, lost and stalled workers, leaving workers,
// worker errors, and every evaluation accepted exactly once.
#include "optimizer/core/scheduler.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <optional>
#include <random>
#include <set>
#include <stdexcept>
#include <tuple>

namespace pma::optimizer {
namespace {

using Kind = ResultVerdict::Kind;

/// Time as seconds since an arbitrary origin.
struct FakeClock {
  Scheduler::TimePoint now{};
  void set(double s) {
    now = Scheduler::TimePoint{} +
          std::chrono::duration_cast<Scheduler::Clock::duration>(std::chrono::duration<double>(s));
  }
};

WorkerHeartbeat beat(const std::string& name, int capacity, WorkerState state = WorkerState::ready) {
  return {name, state, capacity, {"inproc"}};
}

SchedulerOptions options(double request_timeout = 30.0, double worker_timeout = 3.0, int capacity = 2,
                         int max_attempts = 5) {
  return {request_timeout, worker_timeout, capacity, max_attempts};
}

/// The worker's answer to a copy it was sent: ise = 2 x[0].
WorkerResult answer(const RequestSend& s, ResultStatus status = ResultStatus::ok) {
  WorkerResult r;
  r.worker = s.worker;
  r.request = s.request;
  r.attempt = s.attempt;
  r.x = s.x;
  r.status = status;
  r.ise = 2.0 * s.x.at(0);
  r.seconds = 0.25;
  r.message = status == ResultStatus::error ? "cannot" : "";
  return r;
}

RequestId id(std::int64_t evaluation) { return {"s", evaluation}; }

/// (worker, evaluation, attempt) of each send, sorted.
std::set<std::tuple<std::string, std::int64_t, std::uint32_t>> sent(const TickActions& a) {
  std::set<std::tuple<std::string, std::int64_t, std::uint32_t>> out;
  for (const auto& s : a.sends) out.emplace(s.worker, s.request.evaluation, s.attempt);
  return out;
}

const RequestSend& send_of(const TickActions& a, std::int64_t evaluation) {
  const auto it = std::find_if(a.sends.begin(), a.sends.end(),
                               [&](const RequestSend& s) { return s.request.evaluation == evaluation; });
  if (it == a.sends.end()) throw std::logic_error("evaluation " + std::to_string(evaluation) + " was not sent");
  return *it;
}

class SchedulerTest : public ::testing::Test {
 protected:
  void make(SchedulerOptions o) {
    scheduler_.emplace(o);
    scheduler_->add_study("s", "inproc");
  }
  Scheduler& sched() { return *scheduler_; }
  void submit(std::int64_t evaluation) { sched().submit(id(evaluation), {static_cast<double>(evaluation) + 0.5}); }

  FakeClock clock_;
  std::optional<Scheduler> scheduler_;
};

TEST_F(SchedulerTest, TwoWorkersOfCapacityOneTakeOneRequestEachTheThirdWaits) {
  make(options());
  EXPECT_TRUE(sched().heartbeat(beat("a", 1), clock_.now));
  EXPECT_TRUE(sched().heartbeat(beat("b", 1), clock_.now));
  for (int i = 0; i < 3; ++i) submit(i);

  const TickActions first = sched().tick(clock_.now);
  // In queue order: #0 to the first of two equally free workers, #1 to the other, #2 finds no place.
  ASSERT_EQ(first.sends.size(), 2u);
  EXPECT_EQ(sent(first), (decltype(sent(first)){{"a", 0, 0}, {"b", 1, 0}}));
  EXPECT_EQ(first.sends[0].x, std::vector<double>{0.5});
  EXPECT_EQ(sched().stats().pending, 1);
  EXPECT_EQ(sched().stats().in_flight, 2);
  EXPECT_TRUE(sched().tick(clock_.now).sends.empty());  // still full

  EXPECT_EQ(sched().on_result(answer(send_of(first, 1))).kind, Kind::accepted);
  const TickActions second = sched().tick(clock_.now);
  EXPECT_EQ(sent(second), (decltype(sent(second)){{"b", 2, 0}}));  // b has the one free place
  EXPECT_EQ(sched().stats().pending, 0);
}

TEST_F(SchedulerTest, AWorkersPlacesAreTheSmallerOfItsCapacityAndTheOptions) {
  make(options(30.0, 3.0, /*capacity=*/2));
  sched().heartbeat(beat("big", 8), clock_.now);
  for (int i = 0; i < 5; ++i) submit(i);
  EXPECT_EQ(sched().tick(clock_.now).sends.size(), 2u);
  ASSERT_EQ(sched().workers().size(), 1u);
  EXPECT_EQ(sched().workers()[0].in_flight, 2);
  EXPECT_EQ(sched().workers()[0].capacity, 8);
  EXPECT_EQ(sched().stats().pending, 3);
}

TEST_F(SchedulerTest, MoreFreePlacesWinAndWorkersWithoutTheBackendGetNothing) {
  make(options(30.0, 3.0, 4));
  sched().add_study("d", "dds");
  sched().heartbeat(beat("a", 1), clock_.now);
  sched().heartbeat(beat("b", 3), clock_.now);
  sched().heartbeat({"c", WorkerState::ready, 4, {"dds"}}, clock_.now);
  submit(0);
  submit(1);
  sched().submit({"d", 7}, {1.0});
  const TickActions a = sched().tick(clock_.now);
  // #0: b (3 free) over a (1 free), c cannot run inproc; #1: b (2 free) over a; d #7: only c runs dds.
  std::set<std::tuple<std::string, std::string, std::int64_t>> got;
  for (const auto& s : a.sends) got.emplace(s.worker, s.request.study, s.request.evaluation);
  EXPECT_EQ(got, (decltype(got){{"b", "s", 0}, {"b", "s", 1}, {"c", "d", 7}}));
}

TEST_F(SchedulerTest, SilentWorkersRequestsGoToAnotherAndItsLateResultIsIgnored) {
  make(options(60.0, /*worker_timeout=*/3.0));
  sched().heartbeat(beat("a", 2), clock_.now);
  submit(0);
  submit(1);
  const TickActions first = sched().tick(clock_.now);
  ASSERT_EQ(sent(first), (decltype(sent(first)){{"a", 0, 0}, {"a", 1, 0}}));

  clock_.set(1.0);
  EXPECT_TRUE(sched().heartbeat(beat("b", 2), clock_.now));  // b joins; a says nothing more
  clock_.set(3.0);
  sched().heartbeat(beat("b", 2), clock_.now);
  const TickActions at_timeout = sched().tick(clock_.now);  // a silent for exactly worker_timeout: not yet gone
  EXPECT_TRUE(at_timeout.empty());

  clock_.set(3.5);
  const TickActions after = sched().tick(clock_.now);
  ASSERT_EQ(after.lost.size(), 1u);
  EXPECT_EQ(after.lost[0].name, "a");
  EXPECT_EQ(after.lost[0].requests, 2u);
  EXPECT_EQ(sent(after), (decltype(sent(after)){{"b", 0, 1}, {"b", 1, 1}}));
  EXPECT_EQ(sched().stats().lost_workers, 1);
  EXPECT_EQ(sched().stats().resent, 2);
  ASSERT_EQ(sched().workers().size(), 1u);
  EXPECT_EQ(sched().workers()[0].name, "b");

  // a was only slow: its answers to attempt 0 come after it was declared gone.
  EXPECT_EQ(sched().on_result(answer(send_of(first, 0))).kind, Kind::duplicate);
  const ResultVerdict v = sched().on_result(answer(send_of(after, 0)));
  ASSERT_EQ(v.kind, Kind::accepted);
  EXPECT_EQ(v.outcome.worker, "b");
  EXPECT_EQ(v.outcome.attempt, 1u);
  EXPECT_EQ(v.outcome.ise, 1.0);
  EXPECT_EQ(sched().on_result(answer(send_of(after, 1))).kind, Kind::accepted);
  EXPECT_EQ(sched().on_result(answer(send_of(first, 1))).kind, Kind::duplicate);
  EXPECT_EQ(sched().stats().accepted, 2);
  EXPECT_EQ(sched().stats().duplicates, 2);

  // a comes back: it is a new worker again.
  EXPECT_TRUE(sched().heartbeat(beat("a", 2), clock_.now));
}

TEST_F(SchedulerTest, RequestsOfAGoneWorkerWaitForTheNextOne) {
  make(options(60.0, 3.0));
  sched().heartbeat(beat("a", 2), clock_.now);
  submit(0);
  ASSERT_EQ(sched().tick(clock_.now).sends.size(), 1u);
  clock_.set(10.0);
  const TickActions lost = sched().tick(clock_.now);
  ASSERT_EQ(lost.lost.size(), 1u);
  EXPECT_TRUE(lost.sends.empty());
  EXPECT_EQ(sched().stats().pending, 1);
  EXPECT_EQ(sched().stats().in_flight, 0);
  sched().heartbeat(beat("b", 1), clock_.now);
  EXPECT_EQ(sent(sched().tick(clock_.now)), (decltype(sent(lost)){{"b", 0, 1}}));
}

TEST_F(SchedulerTest, StalledRequestIsResentAndTheFirstAnswerWins) {
  for (const bool stalled_answers_first : {false, true}) {
    SCOPED_TRACE(stalled_answers_first ? "the stalled worker answers first" : "the second worker answers first");
    clock_.set(0.0);
    make(options(/*request_timeout=*/30.0, /*worker_timeout=*/100.0));
    sched().heartbeat(beat("a", 2), clock_.now);
    sched().heartbeat(beat("b", 2), clock_.now);
    submit(0);
    const TickActions first = sched().tick(clock_.now);
    ASSERT_EQ(sent(first), (decltype(sent(first)){{"a", 0, 0}}));

    clock_.set(30.0);
    EXPECT_TRUE(sched().tick(clock_.now).empty());  // unanswered for exactly request_timeout: not yet overdue
    clock_.set(30.5);
    const TickActions again = sched().tick(clock_.now);
    ASSERT_EQ(again.overdue.size(), 1u);
    EXPECT_EQ(again.overdue[0].worker, "a");
    EXPECT_EQ(again.overdue[0].request, id(0));
    // b, which holds no copy, over a, which still has a free place.
    EXPECT_EQ(sent(again), (decltype(sent(again)){{"b", 0, 1}}));
    EXPECT_EQ(sched().stats().resent, 1);
    for (const auto& w : sched().workers()) EXPECT_EQ(w.in_flight, 1) << w.name;  // a keeps its copy counted

    const RequestSend& winner = stalled_answers_first ? first.sends[0] : again.sends[0];
    const RequestSend& loser = stalled_answers_first ? again.sends[0] : first.sends[0];
    const ResultVerdict v = sched().on_result(answer(winner));
    ASSERT_EQ(v.kind, Kind::accepted);
    EXPECT_EQ(v.outcome.worker, winner.worker);
    EXPECT_EQ(v.outcome.attempt, winner.attempt);
    EXPECT_EQ(sched().on_result(answer(loser)).kind, Kind::duplicate);
    EXPECT_EQ(sched().stats().accepted, 1);
    EXPECT_EQ(sched().stats().duplicates, 1);
    for (const auto& w : sched().workers()) EXPECT_EQ(w.in_flight, 0) << w.name;

    clock_.set(100.0);
    sched().heartbeat(beat("a", 2), clock_.now);
    sched().heartbeat(beat("b", 2), clock_.now);
    EXPECT_TRUE(sched().tick(clock_.now).empty());  // nothing left to re-send
  }
}

TEST_F(SchedulerTest, ALeavingWorkerGetsNoNewRequestButFinishesItsOwn) {
  make(options());
  sched().heartbeat(beat("a", 2), clock_.now);
  submit(0);
  const TickActions first = sched().tick(clock_.now);
  ASSERT_EQ(sent(first), (decltype(sent(first)){{"a", 0, 0}}));

  sched().heartbeat(beat("a", 2, WorkerState::leaving), clock_.now);
  submit(1);
  EXPECT_TRUE(sched().tick(clock_.now).sends.empty());  // a has a free place, but is leaving
  EXPECT_EQ(sched().stats().workers, 0);
  EXPECT_EQ(sched().stats().pending, 1);

  sched().heartbeat(beat("b", 1), clock_.now);
  EXPECT_EQ(sent(sched().tick(clock_.now)), (decltype(sent(first)){{"b", 1, 0}}));
  EXPECT_EQ(sched().stats().workers, 1);
  EXPECT_EQ(sched().on_result(answer(first.sends[0])).kind, Kind::accepted);  // what it held still counts
}

TEST_F(SchedulerTest, AWorkerThatLeftIsForgottenAtOnceAndWhatItAbandonedIsResentBeforeTheWorkerTimeout) {
  make(options(30.0, 3.0, 2));
  sched().heartbeat(beat("a", 2), clock_.now);
  sched().heartbeat(beat("b", 2), clock_.now);
  for (int i = 0; i < 4; ++i) submit(i);
  const TickActions first = sched().tick(clock_.now);
  ASSERT_EQ(first.sends.size(), 4u);
  std::set<std::int64_t> on_a;
  for (const auto& s : first.sends) {
    if (s.worker == "a") on_a.insert(s.request.evaluation);
  }
  ASSERT_EQ(on_a.size(), 2u);

  EXPECT_EQ(sched().forget("a"), std::optional<std::size_t>(2));
  EXPECT_EQ(sched().forget("a"), std::nullopt);  // known no more
  EXPECT_EQ(sched().stats().pending, 2);
  EXPECT_EQ(sched().stats().resent, 2);
  EXPECT_EQ(sched().stats().lost_workers, 0);  // it said goodbye: not lost

  // b frees its places; a's two requests go to it at once (well before the 3 s worker timeout), as attempt 1.
  for (const auto& s : first.sends) {
    if (s.worker == "b") {
      EXPECT_EQ(sched().on_result(answer(s)).kind, Kind::accepted);
    }
  }
  clock_.set(0.1);
  const TickActions second = sched().tick(clock_.now);
  std::set<std::int64_t> resent;
  for (const auto& s : second.sends) {
    EXPECT_EQ(s.worker, "b");
    EXPECT_EQ(s.attempt, 1u);
    resent.insert(s.request.evaluation);
  }
  EXPECT_EQ(resent, on_a);
  // A late answer of a's is no live copy any more: a duplicate; b's answers complete the requests once.
  for (const auto& s : first.sends) {
    if (s.worker == "a") {
      EXPECT_EQ(sched().on_result(answer(s)).kind, Kind::duplicate);
    }
  }
  for (const auto& s : second.sends) EXPECT_EQ(sched().on_result(answer(s)).kind, Kind::accepted);
  EXPECT_EQ(sched().stats().accepted, 4);
}

TEST_F(SchedulerTest, WorkerErrorsAreRetriedThenFailTheRequest) {
  make(options(30.0, 3.0, 2, /*max_attempts=*/3));
  sched().heartbeat(beat("a", 2), clock_.now);
  submit(0);
  std::vector<Kind> kinds;
  for (std::uint32_t attempt = 0; attempt < 3; ++attempt) {
    const TickActions a = sched().tick(clock_.now);
    ASSERT_EQ(sent(a), (decltype(sent(a)){{"a", 0, attempt}}));  // the only worker, though it failed before
    const ResultVerdict v = sched().on_result(answer(a.sends[0], ResultStatus::error));
    kinds.push_back(v.kind);
    if (v.kind == Kind::failed) {
      EXPECT_EQ(v.error, "s evaluation 0 failed on 3 attempts; last: a: cannot");
    }
  }
  EXPECT_EQ(kinds, (std::vector<Kind>{Kind::retry, Kind::retry, Kind::failed}));
  EXPECT_EQ(sched().stats().resent, 2);
  EXPECT_EQ(sched().stats().accepted, 0);
  EXPECT_TRUE(sched().tick(clock_.now).empty());
}

TEST_F(SchedulerTest, AnErrorWhileAnotherCopyIsLiveWaitsForThatCopy) {
  make(options(30.0, 100.0));
  sched().heartbeat(beat("a", 1), clock_.now);
  sched().heartbeat(beat("b", 1), clock_.now);
  submit(0);
  const TickActions first = sched().tick(clock_.now);
  ASSERT_EQ(sent(first), (decltype(sent(first)){{"a", 0, 0}}));
  clock_.set(31.0);
  const TickActions again = sched().tick(clock_.now);
  ASSERT_EQ(sent(again), (decltype(sent(again)){{"b", 0, 1}}));
  // The stalled copy fails; the re-sent one, sent at 31 s, is live and not overdue: nothing to send.
  EXPECT_EQ(sched().on_result(answer(first.sends[0], ResultStatus::error)).kind, Kind::retry);
  clock_.set(32.0);
  EXPECT_TRUE(sched().tick(clock_.now).empty());
  EXPECT_EQ(sched().stats().resent, 1);
  EXPECT_EQ(sched().stats().in_flight, 1);
  const ResultVerdict v = sched().on_result(answer(again.sends[0]));
  ASSERT_EQ(v.kind, Kind::accepted);
  EXPECT_EQ(v.outcome.worker, "b");
}

TEST_F(SchedulerTest, OnlyALiveCopyWithTheGainsSentIsAccepted) {
  make(options());
  sched().heartbeat(beat("a", 2), clock_.now);
  submit(0);
  const RequestSend s = sched().tick(clock_.now).sends.at(0);
  WorkerResult other_x = answer(s);
  other_x.x = {9.0};
  WorkerResult other_attempt = answer(s);
  other_attempt.attempt = 4;
  WorkerResult other_worker = answer(s);
  other_worker.worker = "z";
  WorkerResult unknown = answer(s);
  unknown.request = id(42);
  for (const auto& r : {other_x, other_attempt, other_worker, unknown}) {
    EXPECT_EQ(sched().on_result(r).kind, Kind::duplicate);
  }
  EXPECT_EQ(sched().stats().duplicates, 4);
  EXPECT_EQ(sched().on_result(answer(s)).kind, Kind::accepted);
}

TEST_F(SchedulerTest, DivergedOrNonFiniteAnswersAreAcceptedAsFailedEpisodes) {
  make(options());
  sched().heartbeat(beat("a", 2), clock_.now);
  submit(0);
  submit(1);
  const TickActions a = sched().tick(clock_.now);
  const ResultVerdict diverged = sched().on_result(answer(send_of(a, 0), ResultStatus::diverged));
  ASSERT_EQ(diverged.kind, Kind::accepted);
  EXPECT_TRUE(diverged.outcome.failed);
  EXPECT_EQ(diverged.outcome.ise, std::numeric_limits<double>::infinity());
  WorkerResult nan = answer(send_of(a, 1));
  nan.ise = std::nan("");
  const ResultVerdict v = sched().on_result(nan);
  ASSERT_EQ(v.kind, Kind::accepted);
  EXPECT_TRUE(v.outcome.failed);
  EXPECT_EQ(v.outcome.ise, std::numeric_limits<double>::infinity());
  EXPECT_EQ(v.outcome.seconds, 0.25);
}

TEST_F(SchedulerTest, CancelForgetsEveryOpenRequest) {
  make(options());
  sched().heartbeat(beat("a", 1), clock_.now);
  for (int i = 0; i < 3; ++i) submit(i);
  const TickActions a = sched().tick(clock_.now);
  ASSERT_EQ(a.sends.size(), 1u);
  EXPECT_EQ(sched().on_result(answer(a.sends[0])).kind, Kind::accepted);
  ASSERT_EQ(sched().tick(clock_.now).sends.size(), 1u);
  EXPECT_EQ(sched().cancel_all(), (std::vector<RequestId>{id(1), id(2)}));
  EXPECT_EQ(sched().stats().pending, 0);
  EXPECT_EQ(sched().stats().in_flight, 0);
  EXPECT_EQ(sched().workers().at(0).in_flight, 0);
  EXPECT_TRUE(sched().tick(clock_.now).empty());
}

TEST_F(SchedulerTest, SubmissionsAndOptionsAreChecked) {
  make(options());
  submit(0);
  EXPECT_THROW(submit(0), std::logic_error);
  EXPECT_THROW(sched().submit({"unknown", 0}, {1.0}), std::logic_error);
  EXPECT_THROW(Scheduler(options(0.0)), std::invalid_argument);
  EXPECT_THROW(Scheduler(options(30.0, std::nan(""))), std::invalid_argument);
  EXPECT_THROW(Scheduler(options(30.0, 3.0, 0)), std::invalid_argument);
  EXPECT_THROW(Scheduler(options(30.0, 3.0, 2, 0)), std::invalid_argument);
}

// A seeded storm of duplicated, late and lost answers, stalls and dying workers: whatever happens, every evaluation
// is accepted exactly once, and no worker ever holds more than its places.
TEST_F(SchedulerTest, EveryEvaluationIsAcceptedExactlyOnceWhateverHappens) {
  constexpr int kRequests = 60;
  const std::vector<std::pair<std::string, int>> fleet{{"a", 1}, {"b", 2}, {"c", 3}};
  std::int64_t lost = 0, resent = 0, duplicates = 0;
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    SCOPED_TRACE(seed);
    std::mt19937_64 random(seed);
    const auto chance = [&](int percent) { return static_cast<int>(random() % 100) < percent; };
    make(options(/*request_timeout=*/5.0, /*worker_timeout=*/3.0, /*capacity=*/2, /*max_attempts=*/1000));
    double t = 0.0;
    clock_.set(t);
    for (int i = 0; i < kRequests; ++i) submit(i);
    std::map<std::string, bool> alive;
    for (const auto& [name, capacity] : fleet) alive[name] = true;
    std::vector<RequestSend> outstanding;  // every copy ever sent and not yet answered for good
    std::map<std::int64_t, int> accepted;
    for (int step = 0; step < 4000 && static_cast<int>(accepted.size()) < kRequests; ++step) {
      t += 0.25 + static_cast<double>(random() % 8) * 0.25;
      clock_.set(t);
      for (const auto& [name, capacity] : fleet) {
        if (name != "c" && chance(5)) alive[name] = !alive[name];  // c never dies, so the run can end
        if (alive[name]) sched().heartbeat(beat(name, capacity), clock_.now);
      }
      const TickActions a = sched().tick(clock_.now);
      outstanding.insert(outstanding.end(), a.sends.begin(), a.sends.end());
      for (const WorkerSummary& w : sched().workers()) {
        ASSERT_LE(w.in_flight, std::min(2, w.capacity)) << w.name;
      }
      // Live workers answer some copies now, some twice, the others later (a stall); a dead worker's copies are
      // answered late or never.
      std::vector<RequestSend> keep;
      for (const RequestSend& s : outstanding) {
        if (!chance(alive[s.worker] ? 40 : 5)) {
          if (alive[s.worker] || !chance(10)) keep.push_back(s);
          continue;
        }
        const ResultStatus status = chance(10) ? ResultStatus::error : ResultStatus::ok;
        for (int copy = chance(20) ? 2 : 1; copy > 0; --copy) {
          const ResultVerdict v = sched().on_result(answer(s, status));
          if (v.kind == Kind::accepted) {
            ++accepted[s.request.evaluation];
            EXPECT_EQ(v.outcome.ise, 2.0 * (static_cast<double>(s.request.evaluation) + 0.5));
          }
          ASSERT_NE(v.kind, Kind::failed);  // max_attempts is out of reach
        }
      }
      outstanding.swap(keep);
    }
    ASSERT_EQ(static_cast<int>(accepted.size()), kRequests);
    for (const auto& [evaluation, times] : accepted) EXPECT_EQ(times, 1) << evaluation;
    EXPECT_EQ(sched().stats().accepted, kRequests);
    EXPECT_EQ(sched().stats().pending, 0);
    EXPECT_EQ(sched().stats().in_flight, 0);
    lost += sched().stats().lost_workers;
    resent += sched().stats().resent;
    duplicates += sched().stats().duplicates;
  }
  // The storm did happen: workers were lost, requests re-sent, answers ignored.
  EXPECT_GT(lost, 0);
  EXPECT_GT(resent, 0);
  EXPECT_GT(duplicates, 0);
}

}  // namespace
}  // namespace pma::optimizer
