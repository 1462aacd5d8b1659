#include "process/loop_scheduling.hpp"

#include <sched.h>
#include <sys/mman.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <ctime>

namespace pma {
namespace {

void add_refusal(std::string& refused, const std::string& what, int error) {
  if (!refused.empty()) refused += "; ";
  refused += what + ": " + std::strerror(error);
}

}  // namespace

SchedulingCalls SchedulingCalls::system() {
  SchedulingCalls calls;
  calls.pin = [](int cpu) {
    if (cpu < 0 || cpu >= CPU_SETSIZE) return EINVAL;
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET(cpu, &set);
    return ::sched_setaffinity(0, sizeof set, &set) == 0 ? 0 : errno;
  };
  calls.lock_memory = [] {
  // Pages are locked as they are touched, not all at once: DDS and thread stacks reserve far more than they use.
#ifdef MCL_ONFAULT
    constexpr int kFlags = MCL_CURRENT | MCL_FUTURE | MCL_ONFAULT;
#else
    constexpr int kFlags = MCL_CURRENT | MCL_FUTURE;
#endif
    return ::mlockall(kFlags) == 0 ? 0 : errno;
  };
  calls.set_fifo = [](int priority) {
    sched_param param{};
    param.sched_priority = priority;
    return ::sched_setscheduler(0, SCHED_FIFO, &param) == 0 ? 0 : errno;
  };
  return calls;
}

LoopSchedulingOutcome apply_loop_scheduling(const LoopScheduling& wanted, const SchedulingCalls& calls) {
  LoopSchedulingOutcome out;
  if (wanted.cpu >= 0) {
    if (const int error = calls.pin(wanted.cpu); error == 0) {
      out.cpu = wanted.cpu;
    } else {
      add_refusal(out.refused, "CPU " + std::to_string(wanted.cpu), error);
    }
  }
  if (wanted.rt_priority > 0) {
    if (const int error = calls.lock_memory(); error == 0) {
      out.memory_locked = true;
    } else {
      add_refusal(out.refused, "locked memory", error);
    }
    if (const int error = calls.set_fifo(wanted.rt_priority); error == 0) {
      out.fifo = true;
      out.priority = wanted.rt_priority;
    } else {
      add_refusal(out.refused, "SCHED_FIFO " + std::to_string(wanted.rt_priority), error);
    }
  }
  return out;
}

std::string LoopSchedulingOutcome::describe() const {
  std::string text = fifo ? "SCHED_FIFO " + std::to_string(priority) : std::string("normal");
  if (memory_locked) text += ", memory locked";
  if (cpu >= 0) text += ", CPU " + std::to_string(cpu);
  if (!refused.empty()) text += " (refused: " + refused + ")";
  return text;
}

std::string LoopSchedulingOutcome::warning() const {
  if (refused.empty()) return {};
  return "the system refused " + refused + "; the loop threads run under " +
         (fifo ? "SCHED_FIFO " + std::to_string(priority) : std::string("normal scheduling")) +
         (cpu >= 0 ? " on CPU " + std::to_string(cpu) : std::string(" on any CPU"));
}

void sleep_until_deadline(std::chrono::steady_clock::time_point deadline, std::chrono::nanoseconds spin) {
  using Clock = std::chrono::steady_clock;
  const auto wake = deadline - std::max(spin, std::chrono::nanoseconds::zero());
  const auto since_epoch = std::chrono::duration_cast<std::chrono::nanoseconds>(wake.time_since_epoch());
  if (wake > Clock::now()) {
    timespec at{};
    at.tv_sec = static_cast<std::time_t>(since_epoch.count() / 1'000'000'000);
    at.tv_nsec = static_cast<long>(since_epoch.count() % 1'000'000'000);
    // Interrupted by a signal handler: sleep on to the same absolute time.
    while (::clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &at, nullptr) == EINTR) {
    }
  }
  while (Clock::now() < deadline) {
  }
}

}  // namespace pma
