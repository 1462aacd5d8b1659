#pragma once

#include <sys/types.h>

#include <chrono>
#include <filesystem>
#include <string>
#include <vector>

namespace pma {

/// A child process started by this process, its stdout and stderr appended to a log file. The destructor
/// kills it (SIGKILL) if it still runs: children never outlive their parent's scope.
class ChildProcess {
 public:
  /// Starts `program args...`; throws std::runtime_error if it cannot be started.
  ChildProcess(const std::filesystem::path& program, const std::vector<std::string>& args,
               const std::filesystem::path& log);
  ~ChildProcess();
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  [[nodiscard]] pid_t pid() const { return pid_; }
  /// False once it exited (reaped); exit_status() then tells how.
  bool running();
  [[nodiscard]] int exit_status() const { return status_; }
  /// SIGKILL at once (no chance to clean up), and reap it.
  void kill();
  /// SIGTERM, then SIGKILL if it has not exited within `grace`. Returns true if it exited on SIGTERM.
  bool stop(std::chrono::milliseconds grace);
  [[nodiscard]] const std::filesystem::path& log() const { return log_; }
  /// The last lines of the log, for error messages.
  [[nodiscard]] std::string log_tail(std::size_t lines = 8) const;

 private:
  pid_t pid_ = -1;
  int status_ = 0;
  bool reaped_ = false;
  std::filesystem::path log_;
};

/// Environment variable through which ChildProcess passes the parent's pid to the child.
inline constexpr const char* kParentPidVariable = "PMA_PARENT_PID";

/// Called first thing by a program that ChildProcess may start: when PMA_PARENT_PID is set, the kernel sends this
/// process SIGTERM when that parent dies (PR_SET_PDEATHSIG; at once if it is already gone), so children of an
/// orchestrator killed with kill -9 do not linger. The signal follows the parent *thread* that started the child.
void exit_with_parent();

/// The CPUs this process may run on (sched_getaffinity), in increasing order.
std::vector<int> allowed_cpus();

/// Pins the calling thread to one CPU; the threads it creates and the processes they start inherit it, so call it
/// before the process starts any thread. Throws std::invalid_argument naming the CPUs allowed when `cpu` is not
/// one of them.
void pin_to_cpu(int cpu);

/// The path of the running executable (/proc/self/exe), to start participants of the same build.
std::filesystem::path self_executable();

}  // namespace pma
