#pragma once

#include <sys/types.h>

#include <chrono>
#include <filesystem>
#include <mutex>
#include <string>
#include <vector>

namespace pma {

/// How ChildProcess starts a program.
struct ChildOptions {
  /// In a process group of its own: a Ctrl-C on the terminal then reaches only the parent, which stops its children
  /// in the order it chooses (they still end with the parent: see exit_with_parent).
  bool own_process_group = false;
};

/// A child process started by this process, its stdout and stderr appended to a log file. The destructor
/// kills it (SIGKILL) if it still runs: children never outlive their parent's scope. Thread-safe: one thread may
/// kill it while another waits for it.
class ChildProcess {
 public:
  /// Starts `program args...`; throws std::runtime_error if it cannot be started.
  ChildProcess(const std::filesystem::path& program, const std::vector<std::string>& args,
               const std::filesystem::path& log, ChildOptions options = {});
  ~ChildProcess();
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  [[nodiscard]] pid_t pid() const { return pid_; }
  /// False once it exited (reaped); exit_status() and describe_exit() then tell how.
  bool running();
  /// The wait status (waitpid) once it exited; 0 before.
  [[nodiscard]] int exit_status() const;
  /// How it ended, e.g. "exited with status 3" or "was killed by SIGKILL"; "is running" before.
  [[nodiscard]] std::string describe_exit() const;
  /// Sends `signal` unless it was reaped already (its pid may then belong to another process).
  void signal(int signal);
  /// SIGKILL at once (no chance to clean up), and reap it.
  void kill();
  /// SIGTERM, then SIGKILL if it has not exited within `grace`. Returns true if it exited on SIGTERM.
  bool stop(std::chrono::milliseconds grace);
  [[nodiscard]] const std::filesystem::path& log() const { return log_; }
  /// The last lines of the log, for error messages.
  [[nodiscard]] std::string log_tail(std::size_t lines = 8) const;

 private:
  bool running_locked();

  pid_t pid_ = -1;
  std::filesystem::path log_;
  mutable std::mutex mutex_;  // the wait status, and reaping: a reaped pid is never signalled
  int status_ = 0;
  bool reaped_ = false;
};

/// "exited with status 3", "was killed by SIGKILL", "was killed by SIGSEGV (core dumped)": a wait status (waitpid)
/// in words, the signal by its name.
std::string describe_wait_status(int status);

/// "SIGKILL", "SIGTERM", ...; "signal 42" for a number without a name.
std::string signal_name(int signal);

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
