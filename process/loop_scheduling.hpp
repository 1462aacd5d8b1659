#pragma once
/// @file
/// How a participant's loop threads are scheduled (`--rt-priority`, `--cpu`; docs/performance.md): SCHED_FIFO with
/// locked memory and a CPU of their own, asked for once, before the process starts any thread, so that every thread
/// it starts later (the DDS receive threads that deliver states and commands, a plant's run threads) inherits them.
/// What the system refuses is said in one warning line and the process goes on with what it has (normal scheduling
/// when SCHED_FIFO is refused); the outcome's description goes into the run's summary. And the wait for a loop's
/// next deadline: an absolute sleep on CLOCK_MONOTONIC, then a short spin.

#include <chrono>
#include <functional>
#include <string>

namespace pma {

struct LoopScheduling {
  int rt_priority = 0;  ///< SCHED_FIFO priority 1..99; 0: normal scheduling
  int cpu = -1;         ///< the CPU to run on; -1: any the process may use
};

/// What the system granted of a LoopScheduling.
struct LoopSchedulingOutcome {
  bool fifo = false;           ///< SCHED_FIFO at `priority`
  int priority = 0;            ///< when fifo
  bool memory_locked = false;  ///< mlockall: no page fault stalls a loop
  int cpu = -1;                ///< pinned to it; -1: not pinned
  std::string refused;         ///< what was asked and refused, with the system's reasons ("; " between); empty: none

  /// "normal", "SCHED_FIFO 80, memory locked, CPU 1", "normal (refused: SCHED_FIFO 80: Operation not permitted)".
  [[nodiscard]] std::string describe() const;
  /// One line for the log when something was refused, naming what the process runs under instead; empty when not.
  [[nodiscard]] std::string warning() const;
};

/// The system calls apply_loop_scheduling makes, each returning 0 or an errno value; replaceable, so that a test
/// can make the system refuse.
struct SchedulingCalls {
  std::function<int(int cpu)> pin;            // sched_setaffinity of the calling thread
  std::function<int()> lock_memory;           // mlockall of what is mapped now and later
  std::function<int(int priority)> set_fifo;  // sched_setscheduler(SCHED_FIFO) of the calling thread
  static SchedulingCalls system();
};

/// Asks for `wanted` for the calling thread and the threads it starts from now on: the CPU, then locked memory and
/// SCHED_FIFO when a priority is given. Never throws for a refusal: the outcome says what was granted.
LoopSchedulingOutcome apply_loop_scheduling(const LoopScheduling& wanted,
                                            const SchedulingCalls& calls = SchedulingCalls::system());

/// Waits until `deadline` on CLOCK_MONOTONIC (the clock of std::chrono::steady_clock): an absolute clock_nanosleep
/// until `spin` before it, so that a late wake-up does not shift later deadlines, then a busy wait for the rest,
/// which takes the scheduler's wake-up latency out of the deadline. Returns at once when the deadline has passed.
void sleep_until_deadline(std::chrono::steady_clock::time_point deadline,
                          std::chrono::nanoseconds spin = std::chrono::nanoseconds::zero());

}  // namespace pma
