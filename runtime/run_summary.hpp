#pragma once
/// @file
/// The end of a run as its plant saw it, defined once: the plant's loop fills it (runtime/plant_loop.hpp), pma/summary
/// carries it (transport/messages.hpp converts it both ways), and the orchestrators read it (runtime/orchestrator.hpp).

#include <cstdint>
#include <string>
#include <utility>

#include "metrics/loop_statistics.hpp"
#include "metrics/metrics.hpp"
#include "runtime/run_status.hpp"

namespace pma::runtime {

/// Commands the plant rejected during a run, by reason (docs/dds.md, "Claims and command authorisation"). A
/// rejected command never replaces the authorised one; each kind is logged once per run and counted here.
struct RejectedCommands {
  std::uint64_t unauthorised = 0;     ///< not from the controller whose claim the plant took (participant or token)
  std::uint64_t not_finite = 0;       ///< a NaN or infinite entry
  std::uint64_t wrong_dimension = 0;  ///< not d entries
  std::uint64_t beyond_u_max = 0;     ///< an entry beyond plant.safety.u_max with u_limit refuse
  std::uint64_t duplicate = 0;        ///< a second command for a step that already has one
  std::uint64_t old_step = 0;         ///< lockstep: for a step already taken (real time counts it late instead)
  std::uint64_t future_step = 0;      ///< for a step whose state was not published yet
  std::uint64_t unknown_run = 0;      ///< for a run this plant serves but does not know, received during this run

  [[nodiscard]] std::uint64_t total() const {
    return unauthorised + not_finite + wrong_dimension + beyond_u_max + duplicate + old_step + future_step +
           unknown_run;
  }
  friend bool operator==(const RejectedCommands&, const RejectedCommands&) = default;
};

struct RunSummary {
  std::string run_id;
  RunStatus status = RunStatus::ok;
  std::string message;     ///< why it ended, when it is not ok (or what it ran under, e.g. the safe command)
  std::int64_t steps = 0;  ///< the last step whose state was published
  Metrics metrics;         ///< over the published states 0..steps
  SeriesSummary period;    ///< us: one step (lockstep: with the round trip), one tick (real time)
  SeriesSummary jitter;    ///< us: real time, |tick - its schedule|
  SeriesSummary exec;      ///< us: the law's execution time, as the controller reported it
  std::uint64_t late_commands = 0;
  std::uint64_t missing_commands = 0;
  std::uint64_t rejected_samples = 0;  ///< every rejected command: rejected.total()
  std::uint64_t rejected_injections = 0;
  std::uint64_t controller_faults = 0;  ///< commands whose non-finite value the controller held
  double wall_time_s = 0.0;             ///< from step 0 to the summary
  std::int64_t abort_step = -1;         ///< aborted: the last step whose state was published; else -1
  double abort_time_s = -1.0;           ///< aborted: abort_step h; else -1
  std::uint64_t degraded_steps = 0;     ///< real-time steps taken under the safe command (on_command_loss degrade)
  std::uint64_t clipped_commands = 0;   ///< commands clipped to u_max (u_limit clip)
  std::uint64_t handovers = 0;          ///< take-overs of the run by another controller
  /// The steps by the command policy that covered them (real time; docs/dds.md, "Watchdog"): a step's own command
  /// (on time or late, if it came before the tick), the last command held (a missing command, before the watchdog's
  /// timeout), the safe command (before the first command, and from the timeout on). They add up to steps; lockstep:
  /// every step is commanded.
  std::uint64_t commanded_steps = 0;
  std::uint64_t held_steps = 0;
  std::uint64_t safe_steps = 0;
  std::string plant_scheduling;       ///< what the plant's loop threads ran under ("normal", "SCHED_FIFO 80, CPU 1")
  std::string controller_scheduling;  ///< the same for the run's controller, as its claim stated it; empty: unknown
  RejectedCommands rejected;

  /// A run that failed before its loop began (its START refused, no controller).
  static RunSummary failure(std::string run_id, std::string message) {
    RunSummary s;
    s.run_id = std::move(run_id);
    s.status = RunStatus::failed;
    s.message = std::move(message);
    return s;
  }
};

}  // namespace pma::runtime
