// pin_to_cpu: the calling thread runs on that CPU only, processes it starts inherit it; a CPU not allowed is refused.
#include <gtest/gtest.h>
#include <sched.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "process/child_process.hpp"

namespace pma {
namespace {

std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(CpuAffinity, PinnedThreadAndTheProcessesItStartsRunOnThatCpuOnly) {
  const std::vector<int> before = allowed_cpus();
  ASSERT_FALSE(before.empty());
  const int cpu = before.back();
  const auto log = std::filesystem::temp_directory_path() / ("pma_affinity_" + std::to_string(::getpid()) + ".log");
  std::vector<int> inside;
  int where = -1;
  std::thread([&] {  // a thread of its own: the test process keeps its other threads' masks
    pin_to_cpu(cpu);
    inside = allowed_cpus();
    where = ::sched_getcpu();
    ChildProcess child("/bin/grep", {"Cpus_allowed_list", "/proc/self/status"}, log);
    const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(10);
    while (child.running() && std::chrono::steady_clock::now() < until) {
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  })
      .join();
  EXPECT_EQ(inside, std::vector<int>{cpu});
  EXPECT_EQ(where, cpu);
  const std::string status = slurp(log);
  std::filesystem::remove(log);
  EXPECT_NE(status.find("Cpus_allowed_list:\t" + std::to_string(cpu) + "\n"), std::string::npos) << status;
  EXPECT_EQ(allowed_cpus(), before);  // this thread was not pinned
}

TEST(CpuAffinity, ACpuNotAllowedIsRefusedWithTheAllowedOnes) {
  const std::vector<int> allowed = allowed_cpus();
  std::string list;
  for (const int c : allowed) list += (list.empty() ? "" : ",") + std::to_string(c);
  try {
    pin_to_cpu(CPU_SETSIZE + 1);
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()), "--cpu: CPU " + std::to_string(CPU_SETSIZE + 1) +
                                         " is not one this process may use (allowed: " + list + ")");
  }
  EXPECT_EQ(allowed_cpus(), allowed);
}

}  // namespace
}  // namespace pma
