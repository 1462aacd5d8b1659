#include "process/signal_watcher.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <cstring>
#include <stdexcept>
#include <string>

namespace pma {
namespace {

// The write end of the watcher's pipe, for the handler; -1 while no watcher exists.
std::atomic<int> g_write_fd{-1};
struct sigaction g_previous_int {};
struct sigaction g_previous_term {};

void on_termination_signal(int signal) {
  const int saved = errno;
  const unsigned char number = static_cast<unsigned char>(signal);
  // Non-blocking: with the pipe full (a storm of signals) a signal is dropped, never the handler stuck.
  [[maybe_unused]] const ssize_t written = ::write(g_write_fd.load(), &number, 1);
  errno = saved;
}

}  // namespace

SignalWatcher::SignalWatcher(Callback on_signal) : on_signal_(std::move(on_signal)) {
  int fds[2];
  if (::pipe2(fds, O_CLOEXEC) != 0) throw std::runtime_error(std::string("signal pipe: ") + std::strerror(errno));
  read_fd_ = fds[0];
  write_fd_ = fds[1];
  ::fcntl(write_fd_, F_SETFL, O_NONBLOCK);
  int expected = -1;
  if (!g_write_fd.compare_exchange_strong(expected, write_fd_)) {
    ::close(read_fd_);
    ::close(write_fd_);
    throw std::logic_error("SignalWatcher: expected one watcher at a time");
  }
  struct sigaction action {};
  action.sa_handler = on_termination_signal;
  sigemptyset(&action.sa_mask);
  action.sa_flags = SA_RESTART;  // the other threads' system calls go on as if nothing happened
  if (::sigaction(SIGINT, &action, &g_previous_int) != 0 || ::sigaction(SIGTERM, &action, &g_previous_term) != 0) {
    const std::string error = std::strerror(errno);
    ::sigaction(SIGINT, &g_previous_int, nullptr);
    g_write_fd.store(-1);
    ::close(read_fd_);
    ::close(write_fd_);
    throw std::runtime_error("cannot install the SIGINT/SIGTERM handlers: " + error);
  }
  thread_ = std::thread([this] { watch(); });
}

SignalWatcher::~SignalWatcher() {
  ::sigaction(SIGINT, &g_previous_int, nullptr);
  ::sigaction(SIGTERM, &g_previous_term, nullptr);
  const unsigned char leave = 0;  // no signal has number 0
  while (::write(write_fd_, &leave, 1) < 0 && errno == EINTR) {
  }
  thread_.join();
  g_write_fd.store(-1);
  ::close(read_fd_);
  ::close(write_fd_);
}

void SignalWatcher::watch() {
  for (;;) {
    unsigned char number = 0;
    const ssize_t n = ::read(read_fd_, &number, 1);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0 || number == 0) return;
    int none = 0;
    first_.compare_exchange_strong(none, number);
    on_signal_(number, ++count_);
  }
}

}  // namespace pma
