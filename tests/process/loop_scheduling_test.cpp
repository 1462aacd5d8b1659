// apply_loop_scheduling with the system's calls replaced (a refusal injected) and with the real ones (a CPU that
// does not exist, SCHED_FIFO where the system allows it), the words it puts in the summary, and the deadline wait.
#include "process/loop_scheduling.hpp"

#include <gtest/gtest.h>
#include <pthread.h>
#include <sched.h>

#include <cerrno>
#include <chrono>
#include <condition_variable>
#include <cstring>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "process/child_process.hpp"
#include "process/pi_mutex.hpp"

namespace pma {
namespace {

/// Calls that record what they were asked and answer with the errno values given.
struct FakeCalls {
  int pin_error = 0, lock_error = 0, fifo_error = 0;
  std::vector<std::string> made;
  SchedulingCalls calls() {
    SchedulingCalls c;
    c.pin = [this](int cpu) {
      made.push_back("pin " + std::to_string(cpu));
      return pin_error;
    };
    c.lock_memory = [this] {
      made.push_back("lock");
      return lock_error;
    };
    c.set_fifo = [this](int priority) {
      made.push_back("fifo " + std::to_string(priority));
      return fifo_error;
    };
    return c;
  }
};

TEST(LoopScheduling, NothingAskedMakesNoCallAndIsNormal) {
  FakeCalls fake;
  const LoopSchedulingOutcome got = apply_loop_scheduling({}, fake.calls());
  EXPECT_TRUE(fake.made.empty());
  EXPECT_EQ(got.describe(), "normal");
  EXPECT_EQ(got.warning(), "");
}

TEST(LoopScheduling, WhatIsGrantedIsDescribedForTheSummary) {
  FakeCalls fake;
  const LoopSchedulingOutcome got = apply_loop_scheduling({.rt_priority = 80, .cpu = 1}, fake.calls());
  EXPECT_EQ(fake.made, (std::vector<std::string>{"pin 1", "lock", "fifo 80"}));
  EXPECT_TRUE(got.fifo);
  EXPECT_EQ(got.priority, 80);
  EXPECT_TRUE(got.memory_locked);
  EXPECT_EQ(got.cpu, 1);
  EXPECT_EQ(got.describe(), "SCHED_FIFO 80, memory locked, CPU 1");
  EXPECT_EQ(got.warning(), "");
}

// The system refuses SCHED_FIFO (as it does a process without CAP_SYS_NICE or an RLIMIT_RTPRIO): one warning line,
// normal scheduling, and the summary says so with the reason.
TEST(LoopScheduling, ARefusedPriorityLeavesNormalSchedulingWithOneWarningLine) {
  FakeCalls fake;
  fake.fifo_error = EPERM;
  const LoopSchedulingOutcome got = apply_loop_scheduling({.rt_priority = 80}, fake.calls());
  EXPECT_FALSE(got.fifo);
  EXPECT_EQ(got.describe(),
            "normal, memory locked (refused: SCHED_FIFO 80: " + std::string(std::strerror(EPERM)) + ")");
  EXPECT_EQ(got.warning(), "the system refused SCHED_FIFO 80: " + std::string(std::strerror(EPERM)) +
                               "; the loop threads run under normal scheduling on any CPU");
  EXPECT_EQ(got.warning().find('\n'), std::string::npos);

  FakeCalls all;
  all.pin_error = EINVAL;
  all.lock_error = ENOMEM;
  all.fifo_error = EPERM;
  const LoopSchedulingOutcome none = apply_loop_scheduling({.rt_priority = 99, .cpu = 3}, all.calls());
  EXPECT_EQ(none.describe(), "normal (refused: CPU 3: " + std::string(std::strerror(EINVAL)) + "; locked memory: " +
                                 std::strerror(ENOMEM) + "; SCHED_FIFO 99: " + std::strerror(EPERM) + ")");
  EXPECT_FALSE(none.fifo || none.memory_locked || none.cpu >= 0);
}

// The real calls: a CPU this machine does not have is refused, and the thread keeps the CPUs it had.
TEST(LoopScheduling, ACpuThatDoesNotExistIsRefusedAndTheThreadKeepsItsCpus) {
  LoopSchedulingOutcome got;
  std::vector<int> before, after;
  std::thread([&] {
    before = allowed_cpus();
    got = apply_loop_scheduling({.cpu = 1023});
    after = allowed_cpus();
  }).join();
  EXPECT_EQ(got.cpu, -1);
  EXPECT_EQ(got.describe(), "normal (refused: CPU 1023: " + std::string(std::strerror(EINVAL)) + ")");
  EXPECT_EQ(got.warning(), "the system refused CPU 1023: " + std::string(std::strerror(EINVAL)) +
                               "; the loop threads run under normal scheduling on any CPU");
  EXPECT_EQ(after, before);
}

// The real calls, on a thread of its own: SCHED_FIFO where the system grants it, and a thread it starts inherits it.
TEST(LoopScheduling, GrantedFifoIsInheritedByTheThreadsStartedAfterIt) {
  LoopSchedulingOutcome got;
  int policy = -1, inherited = -1;
  std::thread([&] {
    SchedulingCalls calls = SchedulingCalls::system();
    calls.lock_memory = [] { return 0; };  // not this whole test process's memory
    got = apply_loop_scheduling({.rt_priority = 10}, calls);
    policy = ::sched_getscheduler(0);
    std::thread([&] { inherited = ::sched_getscheduler(0); }).join();
  }).join();
  if (!got.fifo) GTEST_SKIP() << "SCHED_FIFO not permitted here: " << got.describe();
  EXPECT_EQ(got.describe(), "SCHED_FIFO 10, memory locked");
  EXPECT_EQ(policy, SCHED_FIFO);
  EXPECT_EQ(inherited, SCHED_FIFO);
}

TEST(LoopScheduling, TheDeadlineWaitNeverReturnsEarly) {
  using Clock = std::chrono::steady_clock;
  for (const auto spin : {std::chrono::microseconds(0), std::chrono::microseconds(200)}) {
    for (int i = 0; i < 20; ++i) {
      const Clock::time_point deadline = Clock::now() + std::chrono::microseconds(300 + 50 * i);
      sleep_until_deadline(deadline, spin);
      EXPECT_GE(Clock::now(), deadline);
    }
  }
  const Clock::time_point passed = Clock::now() - std::chrono::seconds(1);
  sleep_until_deadline(passed, std::chrono::microseconds(100));  // returns at once
  SUCCEED();
}

// The PI mutex is a Lockable: it serves std::unique_lock and std::condition_variable_any, and excludes.
TEST(PiMutex, LocksAndWaitsLikeAMutex) {
  PiMutex mutex;
  std::condition_variable_any ready;
  int counter = 0;
  bool go = false;
  std::thread t([&] {
    std::unique_lock lock(mutex);
    ready.wait(lock, [&] { return go; });
    for (int i = 0; i < 10000; ++i) ++counter;
  });
  {
    std::lock_guard lock(mutex);
    go = true;
  }
  ready.notify_all();
  for (int i = 0; i < 10000; ++i) {
    std::lock_guard lock(mutex);
    ++counter;
  }
  t.join();
  EXPECT_EQ(counter, 20000);
  EXPECT_TRUE(mutex.try_lock());
  mutex.unlock();
}

}  // namespace
}  // namespace pma
