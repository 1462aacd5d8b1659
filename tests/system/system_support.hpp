#pragma once
// Helpers for the multi-process system tests: every test gets its own DDS domain id, every process is started
// and stopped by PID with a bounded wait, and all traffic stays in shared memory on this machine.

#include <gtest/gtest.h>
#include <unistd.h>
#include <nlohmann/json.hpp>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "process/child_process.hpp"

namespace pma::system_test {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

inline fs::path pma_binary() { return PMA_BINARY; }
inline fs::path source_dir() { return PMA_SOURCE_DIR; }

/// A test's own folder, removed at the end.
class TestDir {
 public:
  TestDir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    path_ = fs::temp_directory_path() /
            ("pma_sys_" + std::string(info->test_suite_name()) + "_" + info->name() + "_" + std::to_string(::getpid()));
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~TestDir() {
    if (!::testing::Test::HasFailure()) fs::remove_all(path_);  // kept on failure, for the logs
  }
  [[nodiscard]] const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

/// Starts `pma args...` with its output in `log`.
inline std::unique_ptr<ChildProcess> start_pma(const std::vector<std::string>& args, const fs::path& log) {
  return std::make_unique<ChildProcess>(pma_binary(), args, log);
}

/// Waits for the process to exit within `timeout`; returns its exit code, or -1 after killing it on timeout.
inline int wait_exit(ChildProcess& p, std::chrono::milliseconds timeout) {
  const auto until = std::chrono::steady_clock::now() + timeout;
  while (p.running()) {
    if (std::chrono::steady_clock::now() > until) {
      p.stop(1s);
      return -1;
    }
    std::this_thread::sleep_for(10ms);
  }
  const int s = p.exit_status();
  return WIFEXITED(s) ? WEXITSTATUS(s) : 128 + WTERMSIG(s);
}

/// Runs `pma args...` to completion (bounded); returns the exit code.
inline int run_pma(const std::vector<std::string>& args, const fs::path& log,
                   std::chrono::milliseconds timeout = 120s) {
  auto p = start_pma(args, log);
  return wait_exit(*p, timeout);
}

inline std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

inline nlohmann::json read_json(const fs::path& p) { return nlohmann::json::parse(slurp(p)); }

/// Polls until pred() or the timeout.
template <class Pred>
bool eventually(Pred pred, std::chrono::milliseconds timeout) {
  const auto until = std::chrono::steady_clock::now() + timeout;
  while (!pred()) {
    if (std::chrono::steady_clock::now() > until) return false;
    std::this_thread::sleep_for(20ms);
  }
  return true;
}

inline std::vector<fs::path> shipped_scenarios() {
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(source_dir() / "scenarios")) {
    if (e.path().extension() == ".yaml") files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  return files;
}

}  // namespace pma::system_test
