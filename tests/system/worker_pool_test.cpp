// The optimizer's worker pool against scripted fake workers (DDS participants in this test process): every result
// accepted exactly once, a late duplicate ignored, a stalled request re-sent after its timeout, a silent worker's
// requests re-sent to another, a worker that cannot evaluate retried elsewhere.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <future>
#include <map>
#include <mutex>
#include <thread>

#include "idl/pmaPubSubTypes.h"
#include "optimizer/node/worker_pool.hpp"
#include "system_support.hpp"
#include "transport/dds_node.hpp"

namespace pma::system_test {
namespace {

// Domain ids: 170..179 for this file.
using optimizer::EvaluationOutcome;
using optimizer::PoolOptions;
using optimizer::WorkerPool;

/// A worker that answers ise = 2 x[0] (or status `error`), as often as told, when told.
class FakeWorker {
 public:
  FakeWorker(int domain, std::string name)
      : name_(std::move(name)), node_(domain, "fake-" + name_, net::Transport::shm) {
    status_ = &node_.make_writer(net::topics::kWorkerStatus);
    result_ = &node_.make_writer(net::topics::kEvaluationResult);
    node_.make_reader(net::topics::kEvaluationRequest, [this](const msg::EvaluationRequest& r) {
      if (r.worker().to_string() != name_) return;
      std::lock_guard lock(mutex_);
      received_.push_back(r);
      if (!hold_) answer_locked(r);
    });
    beat_ = std::thread([this] {
      while (!stop_.load()) {
        if (beating_.load()) {
          msg::WorkerStatus s;
          s.worker(name_);
          s.state(msg::WORKER_READY);
          s.capacity(2);
          s.backends("inproc");
          s.heartbeat(++beats_);
          status_->write(s);
        }
        std::this_thread::sleep_for(50ms);
      }
    });
  }
  ~FakeWorker() {
    stop_.store(true);
    beat_.join();
  }

  void set_hold(bool hold) {
    std::lock_guard lock(mutex_);
    hold_ = hold;
  }
  void set_copies(int copies) { copies_ = copies; }
  void set_error(bool error) { error_ = error; }
  void stop_beating() { beating_.store(false); }
  /// Answers every request received so far (again).
  void answer_all() {
    std::lock_guard lock(mutex_);
    for (const auto& r : received_) answer_locked(r);
  }
  std::size_t received() {
    std::lock_guard lock(mutex_);
    return received_.size();
  }

 private:
  void answer_locked(const msg::EvaluationRequest& r) {
    msg::EvaluationResult out;
    out.worker(name_);
    out.campaign(r.campaign());
    out.study(r.study());
    out.evaluation(r.evaluation());
    out.attempt(r.attempt());
    out.x(r.x());
    out.status(error_ ? msg::EVALUATION_ERROR : msg::EVALUATION_OK);
    out.message(error_ ? "cannot" : "");
    out.ise(2.0 * r.x().at(0));
    for (int i = 0; i < copies_; ++i) result_->write(out);
  }

  std::string name_;
  net::DdsNode node_;
  net::Writer<msg::WorkerStatus>* status_ = nullptr;
  net::Writer<msg::EvaluationResult>* result_ = nullptr;
  std::mutex mutex_;
  std::vector<msg::EvaluationRequest> received_;
  bool hold_ = false;
  std::atomic<int> copies_{1};
  std::atomic<bool> error_{false};
  std::atomic<bool> beating_{true};
  std::atomic<bool> stop_{false};
  std::uint64_t beats_ = 0;
  std::thread beat_;
};

/// Collects the outcomes; counts calls per evaluation.
struct Answers {
  std::mutex mutex;
  std::map<std::int64_t, std::vector<EvaluationOutcome>> outcomes;
  std::map<std::int64_t, int> errors;

  WorkerPool::Done callback(std::int64_t id) {
    return [this, id](std::exception_ptr error, const EvaluationOutcome& out) {
      std::lock_guard lock(mutex);
      if (error) {
        ++errors[id];
      } else {
        outcomes[id].push_back(out);
      }
    };
  }
  std::size_t answered() {
    std::lock_guard lock(mutex);
    return outcomes.size() + errors.size();
  }
};

PoolOptions options(int domain, double request_timeout = 30.0, double worker_timeout = 3.0) {
  PoolOptions o;
  o.domain = domain;
  o.session = "test-" + std::to_string(domain);
  o.request_timeout_s = request_timeout;
  o.worker_timeout_s = worker_timeout;
  o.max_attempts = 3;
  return o;
}

TEST(WorkerPool, EveryResultAcceptedExactlyOnceDuplicatesIgnored) {
  FakeWorker w(170, "twice");
  w.set_copies(2);  // every answer sent twice
  WorkerPool pool(options(170));
  pool.publish_study("s", optimizer::Backend::inproc, {"kp"}, "{}");
  Answers answers;
  constexpr int kN = 20;
  for (int i = 0; i < kN; ++i) pool.submit("s", i, {0.5 * i}, answers.callback(i));
  ASSERT_TRUE(eventually([&] { return answers.answered() == kN && pool.stats().duplicates == kN; }, 30s))
      << answers.answered() << " answered, " << pool.stats().duplicates << " duplicates";
  std::this_thread::sleep_for(200ms);  // nothing more may come
  std::lock_guard lock(answers.mutex);
  for (int i = 0; i < kN; ++i) {
    ASSERT_EQ(answers.outcomes[i].size(), 1u) << i;
    EXPECT_EQ(answers.outcomes[i][0].ise, 1.0 * i);
    EXPECT_EQ(answers.outcomes[i][0].worker, "twice");
    EXPECT_FALSE(answers.outcomes[i][0].failed);
  }
  EXPECT_EQ(pool.stats().accepted, kN);
  EXPECT_EQ(pool.stats().resent, 0);
}

TEST(WorkerPool, StalledRequestIsResentAndItsLateAnswerIgnored) {
  auto slow = std::make_unique<FakeWorker>(171, "slow");
  slow->set_hold(true);
  WorkerPool pool(options(171, 0.5));
  pool.publish_study("s", optimizer::Backend::inproc, {"kp"}, "{}");
  Answers answers;
  pool.submit("s", 0, {3.0}, answers.callback(0));
  ASSERT_TRUE(eventually([&] { return slow->received() == 1; }, 30s));
  FakeWorker fast(171, "fast");
  ASSERT_TRUE(eventually([&] { return answers.answered() == 1; }, 30s));
  {
    std::lock_guard lock(answers.mutex);
    ASSERT_EQ(answers.outcomes[0].size(), 1u);
    EXPECT_EQ(answers.outcomes[0][0].worker, "fast");
    EXPECT_EQ(answers.outcomes[0][0].attempt, 1u);  // the re-sent copy
    EXPECT_EQ(answers.outcomes[0][0].ise, 6.0);
  }
  EXPECT_GE(pool.stats().resent, 1);
  slow->answer_all();  // the stalled worker wakes up
  ASSERT_TRUE(eventually([&] { return pool.stats().duplicates == 1; }, 30s));
  std::lock_guard lock(answers.mutex);
  EXPECT_EQ(answers.outcomes[0].size(), 1u);  // still once
}

TEST(WorkerPool, SilentWorkersRequestsGoToAnother) {
  auto dying = std::make_unique<FakeWorker>(172, "dying");
  dying->set_hold(true);
  WorkerPool pool(options(172, 60.0, 0.5));
  pool.publish_study("s", optimizer::Backend::inproc, {"kp"}, "{}");
  Answers answers;
  pool.submit("s", 0, {1.0}, answers.callback(0));
  pool.submit("s", 1, {2.0}, answers.callback(1));
  ASSERT_TRUE(eventually([&] { return dying->received() == 2; }, 30s));
  dying->stop_beating();
  FakeWorker other(172, "other");
  ASSERT_TRUE(eventually([&] { return answers.answered() == 2; }, 30s));
  EXPECT_EQ(pool.stats().lost_workers, 1);
  std::lock_guard lock(answers.mutex);
  EXPECT_EQ(answers.outcomes[0].at(0).worker, "other");
  EXPECT_EQ(answers.outcomes[1].at(0).ise, 4.0);
}

TEST(WorkerPool, WorkerErrorsAreRetriedThenFailTheRequest) {
  FakeWorker broken(173, "broken");
  broken.set_error(true);
  WorkerPool pool(options(173));
  pool.publish_study("s", optimizer::Backend::inproc, {"kp"}, "{}");
  Answers answers;
  pool.submit("s", 0, {1.0}, answers.callback(0));
  ASSERT_TRUE(eventually([&] { return answers.answered() == 1; }, 30s));
  std::lock_guard lock(answers.mutex);
  EXPECT_EQ(answers.errors[0], 1);  // once, after max_attempts (3) errors
  EXPECT_TRUE(answers.outcomes[0].empty());
  EXPECT_EQ(broken.received(), 3u);
}

TEST(WorkerPool, CancelFailsEveryUnansweredRequestOnce) {
  FakeWorker holder(174, "holder");
  holder.set_hold(true);
  WorkerPool pool(options(174));
  pool.publish_study("s", optimizer::Backend::inproc, {"kp"}, "{}");
  Answers answers;
  for (int i = 0; i < 3; ++i) pool.submit("s", i, {1.0}, answers.callback(i));
  ASSERT_TRUE(eventually([&] { return holder.received() == 2; }, 30s));  // capacity 2: the third waits
  pool.cancel("interrupted");
  pool.submit("s", 3, {1.0}, answers.callback(3));  // after cancel: fails at once
  holder.answer_all();
  std::this_thread::sleep_for(300ms);
  std::lock_guard lock(answers.mutex);
  for (int i = 0; i < 4; ++i) EXPECT_EQ(answers.errors[i], 1) << i;
  for (int i = 0; i < 4; ++i) EXPECT_TRUE(answers.outcomes[i].empty()) << i;
}

}  // namespace
}  // namespace pma::system_test
