// SignalWatcher: SIGINT and SIGTERM become calls on its thread, counted, instead of ending the process; the
// handlers installed before it are back once it is gone.
#include "process/signal_watcher.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <condition_variable>
#include <csignal>
#include <mutex>
#include <stdexcept>
#include <vector>

namespace pma {
namespace {

using namespace std::chrono_literals;

std::atomic<int> g_previous_handler_calls{0};
void previous_handler(int) { ++g_previous_handler_calls; }

struct Received {
  std::mutex mutex;
  std::condition_variable changed;
  std::vector<std::pair<int, int>> calls;  // (signal, count)

  bool wait_for(std::size_t n) {
    std::unique_lock lock(mutex);
    return changed.wait_for(lock, 10s, [&] { return calls.size() >= n; });
  }
};

TEST(SignalWatcher, SignalsAreCalledBackInOrderWithTheirCount) {
  Received received;
  {
    SignalWatcher watcher([&](int signal, int count) {
      std::lock_guard lock(received.mutex);
      received.calls.emplace_back(signal, count);
      received.changed.notify_all();
    });
    EXPECT_EQ(watcher.first_signal(), 0);
    ASSERT_EQ(std::raise(SIGTERM), 0);  // the process is still here afterwards
    ASSERT_TRUE(received.wait_for(1));
    ASSERT_EQ(std::raise(SIGINT), 0);
    ASSERT_TRUE(received.wait_for(2));
    EXPECT_EQ(watcher.first_signal(), SIGTERM);
    EXPECT_EQ(watcher.count(), 2);
  }
  EXPECT_EQ(received.calls, (std::vector<std::pair<int, int>>{{SIGTERM, 1}, {SIGINT, 2}}));
}

TEST(SignalWatcher, PreviousHandlersAreRestoredAndOnlyOneWatcherExists) {
  std::signal(SIGTERM, previous_handler);
  g_previous_handler_calls = 0;
  {
    SignalWatcher watcher([](int, int) {});
    EXPECT_THROW(SignalWatcher([](int, int) {}), std::logic_error);
    std::raise(SIGTERM);
    EXPECT_EQ(g_previous_handler_calls.load(), 0);
  }
  std::raise(SIGTERM);
  EXPECT_EQ(g_previous_handler_calls.load(), 1);
  std::signal(SIGTERM, SIG_DFL);
  SignalWatcher again([](int, int) {});  // a new one may come once the first is gone
}

}  // namespace
}  // namespace pma
