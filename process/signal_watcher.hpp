#pragma once

#include <atomic>
#include <functional>
#include <thread>

namespace pma {

/// SIGINT and SIGTERM turned into calls on a thread of this process instead of ending it: the handler only writes
/// the signal's number to a pipe (the one thing a handler may safely do), and the watcher's own thread reads it and
/// calls back, where anything may be done (wake a wait, kill children). One watcher at a time per process; the
/// handlers that were installed before it are restored when it goes.
class SignalWatcher {
 public:
  /// `on_signal(signal, count)`: the signal and how many of the two arrived so far (1 for the first), called on
  /// the watcher's thread, one call at a time; it must not throw.
  using Callback = std::function<void(int signal, int count)>;

  /// Installs the handlers. Throws std::logic_error when another watcher exists, std::runtime_error when the pipe or
  /// a handler cannot be made.
  explicit SignalWatcher(Callback on_signal);
  ~SignalWatcher();
  SignalWatcher(const SignalWatcher&) = delete;
  SignalWatcher& operator=(const SignalWatcher&) = delete;

  /// The first signal received (SIGINT or SIGTERM), 0 before any.
  [[nodiscard]] int first_signal() const { return first_.load(); }
  /// How many arrived so far.
  [[nodiscard]] int count() const { return count_.load(); }

 private:
  void watch();

  Callback on_signal_;
  int read_fd_ = -1;
  int write_fd_ = -1;
  std::atomic<int> first_{0};
  std::atomic<int> count_{0};
  std::thread thread_;
};

}  // namespace pma
