// ChildProcess says how a child ended (its exit code, or the signal by name), may be signalled from another thread,
// and may have a process group of its own.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <filesystem>
#include <thread>

#include "process/child_process.hpp"

namespace pma {
namespace {

using namespace std::chrono_literals;

std::filesystem::path log_path(const std::string& name) {
  return std::filesystem::temp_directory_path() / ("pma_child_" + name + "_" + std::to_string(::getpid()) + ".log");
}

/// Waits (bounded) until the child exited; false if it is still running after 10 s.
bool exits(ChildProcess& child) {
  const auto until = std::chrono::steady_clock::now() + 10s;
  while (child.running()) {
    if (std::chrono::steady_clock::now() > until) return false;
    std::this_thread::sleep_for(5ms);
  }
  return true;
}

TEST(WaitStatus, IsDescribedByExitCodeOrSignalName) {
  EXPECT_EQ(describe_wait_status(3 << 8), "exited with status 3");  // WEXITSTATUS is the second byte
  EXPECT_EQ(describe_wait_status(0), "exited with status 0");
  EXPECT_EQ(describe_wait_status(SIGKILL), "was killed by SIGKILL");  // WTERMSIG is the low 7 bits
  EXPECT_EQ(describe_wait_status(SIGSEGV | 0x80), "was killed by SIGSEGV (core dumped)");
  EXPECT_EQ(signal_name(SIGTERM), "SIGTERM");
  EXPECT_EQ(signal_name(SIGINT), "SIGINT");
}

TEST(ChildProcess, ExitCodeIsDescribed) {
  const auto log = log_path("code");
  ChildProcess child("/bin/sh", {"-c", "exit 3"}, log);
  ASSERT_TRUE(exits(child));
  EXPECT_EQ(child.describe_exit(), "exited with status 3");
  EXPECT_TRUE(WIFEXITED(child.exit_status()));
  EXPECT_EQ(WEXITSTATUS(child.exit_status()), 3);
  std::filesystem::remove(log);
}

TEST(ChildProcess, KilledChildNamesTheSignal) {
  const auto log = log_path("killed");
  ChildProcess child("/bin/sleep", {"30"}, log);
  ASSERT_TRUE(child.running());
  EXPECT_EQ(child.describe_exit(), "is running");
  std::thread([&] { child.signal(SIGKILL); }).join();  // from another thread, as `pma run`'s signal watcher does
  ASSERT_TRUE(exits(child));
  EXPECT_EQ(child.describe_exit(), "was killed by SIGKILL");
  child.signal(SIGTERM);  // reaped: nothing is sent to a pid that may be reused
  EXPECT_EQ(child.describe_exit(), "was killed by SIGKILL");
  std::filesystem::remove(log);
}

TEST(ChildProcess, StopEndsItWithSigtermWithinTheGrace) {
  const auto log = log_path("stop");
  ChildProcess child("/bin/sleep", {"30"}, log);
  EXPECT_TRUE(child.stop(5s));
  EXPECT_EQ(child.describe_exit(), "was killed by SIGTERM");
  std::filesystem::remove(log);
}

TEST(ChildProcess, MayHaveAProcessGroupOfItsOwn) {
  const auto log = log_path("group");
  ChildProcess own("/bin/sleep", {"30"}, log, ChildOptions{.own_process_group = true});
  EXPECT_EQ(::getpgid(own.pid()), own.pid());
  ChildProcess shared("/bin/sleep", {"30"}, log);
  EXPECT_EQ(::getpgid(shared.pid()), ::getpgrp());
  own.stop(5s);
  shared.stop(5s);
  std::filesystem::remove(log);
}

}  // namespace
}  // namespace pma
