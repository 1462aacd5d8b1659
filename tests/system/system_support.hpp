#pragma once
// Helpers for the multi-process system tests: every test gets its own DDS domain id, every process is started
// and stopped by PID with a bounded wait, and all traffic stays in shared memory on this machine.

#include <gtest/gtest.h>
#include <unistd.h>
#include <nlohmann/json.hpp>

#include <chrono>
#include <csignal>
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

/// Sends SIGTERM and returns how long the process took to exit (bounded: 10 s, then it is killed and 10 s returned).
inline std::chrono::steady_clock::duration time_to_leave(ChildProcess& p) {
  const auto sent = std::chrono::steady_clock::now();
  p.signal(SIGTERM);
  const auto until = sent + 10s;
  while (p.running() && std::chrono::steady_clock::now() < until) std::this_thread::sleep_for(5ms);
  const auto took = std::chrono::steady_clock::now() - sent;
  if (p.running()) {
    p.kill();
    return 10s;
  }
  return took;
}

/// A UDP-only profile on 127.0.0.1 whose well-known ports start at 17400 instead of 7400: its participants meet only
/// participants of the same profile, so a run through it succeeds only if every process of the run took it.
/// `default_profile` false: the file's default participant profile is another one, of the usual ports.
inline void write_shifted_ports_profile(const fs::path& file, bool default_profile) {
  std::ofstream(file) << R"(<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>test_udp_loopback</transport_id>
        <type>UDPv4</type>
        <interfaceWhiteList><address>127.0.0.1</address></interfaceWhiteList>
      </transport_descriptor>
    </transport_descriptors>
    <participant profile_name="usual_ports")"
                      << (default_profile ? "" : R"( is_default_profile="true")") << R"(>
      <rtps>
        <userTransports><transport_id>test_udp_loopback</transport_id></userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
      </rtps>
    </participant>
    <participant profile_name="shifted_ports")"
                      << (default_profile ? R"( is_default_profile="true")" : "") << R"(>
      <rtps>
        <userTransports><transport_id>test_udp_loopback</transport_id></userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
        <port><portBase>17400</portBase></port>
      </rtps>
    </participant>
  </profiles>
</dds>
)";
}

}  // namespace pma::system_test
