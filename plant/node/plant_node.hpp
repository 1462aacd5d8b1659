#pragma once
/// @file
/// The plant participant: simulates the DS robot for every run it is asked to, in lockstep or in real time. Each
/// run's stepping is a PlantLoop (runtime/plant_loop.hpp); this participant only wires DDS to it.
///
/// Reads   pma/episode          EpisodeControl        latest  START builds the run from its resolved scenario; STOP
///         pma/run_claim        RunClaim              latest  the run's controller (and monitor) claims, by writer
///         pma/command          Command               stream  u_k, taken only from the claim's participant and token
///         pma/disturbance      DisturbanceInjection  queue   runtime disturbances, re-validated
/// Writes  pma/reference        ReferenceSample       stream  xi*_k, before the state of step k (real time only)
///         pma/plant_state      PlantState            stream  xi_k with the u_{k-1}, d_{k-1} applied to reach it
///         pma/claim_ack        ClaimAck              latest  every claim: taken (from which step), refused, revoked
///         pma/disturbance_ack  DisturbanceAck        latest  every injection, accepted or refused with the reason
///         pma/summary          EpisodeSummary        latest  metrics, loop statistics, safety and fault counts
///         pma/health           ParticipantHealth     latest
///
/// A run begins (step 0) only once its controller claimed it, and a monitor too when START requires one; none within
/// match_timeout fails the run. The run's safety rules (plant.safety: watchdog, safe command, u_max) and the
/// authorisation of commands are the loop's; this participant gives it each sample's writer as its source.
/// Lockstep: publish xi_k, wait (bounded: command_timeout since the last step, then aborted) for u_k, apply d_k,
/// step; the arithmetic is the in-process episode's, so a lockstep run is bit-identical to `pma simulate`. Unpaced, the
/// command callback itself takes the step and publishes xi_{k+1} (the run's thread only waits for the end): a step
/// costs one bare DDS round trip, no wake-up of another thread. Paced (`pace_steps_per_s`), the run's thread takes
/// each command once its pace comes. Real time: step every h * time_scale seconds, zero-order-hold the last
/// command, count late and missing commands against the deadline. The run's thread waits for each tick's absolute
/// deadline (clock_nanosleep on CLOCK_MONOTONIC, then `spin`; process/loop_scheduling.hpp) with the run's lock
/// released, and the lock it takes to tick inherits its priority when a callback holds it (process/pi_mutex.hpp).
/// With `scheduling` (--rt-priority, --cpu) every thread runs under SCHED_FIFO with locked memory on its CPU, the
/// run's thread and the receive thread that delivers the commands alike; what the system refused is one warning
/// line, and every run's summary says what the plant ran under (plant_scheduling).
///
/// Lifecycle: every run is a session (its loop and what the callbacks share with it, under one lock) with a thread
/// of its own; claims that arrive before the run's START are held for it. When a run ends (summary written, whatever
/// its status), the instances of the run that ended before it on every writer above but health are unregistered: the
/// writers drop its samples and free the slots. So a reader that matches late (a monitor whose discovery lagged) still
/// gets the last finished run whole, and a late joiner no longer gets older ones. An unregister waits for every reader
/// to acknowledge (a few ms; see net::Writer::unregister) and holds off other runs' writes meanwhile; the command
/// callback then leaves its step to the run's thread, and that thread waits for the hold to pass before it takes its
/// lock to step. The thread is joined at the next START or at shutdown and the session freed; the ids of the last 4096
/// finished runs are kept (a RunTable, runtime/run_table.hpp), so a re-delivered START of one is ignored. A long-lived
/// plant thus serves any number of consecutive runs in bounded memory.

#include <atomic>
#include <chrono>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "process/loop_scheduling.hpp"
#include "transport/transport_options.hpp"

namespace pma {

struct PlantNodeOptions {
  int domain = 0;
  net::Transport transport = net::Transport::shm;
  std::string partition;                            ///< DDS partition of every endpoint ("": the default partition)
  std::set<std::string> runs;                       ///< run ids to serve; with run_prefixes also empty: every run
  std::vector<std::string> run_prefixes;            ///< also serve every run whose id starts with one of these
  std::chrono::milliseconds match_timeout{15000};   ///< the longest wait for a run's claims
  std::chrono::milliseconds command_timeout{5000};  ///< lockstep: longest wait for one command
  LoopScheduling scheduling;                        ///< of every thread of the participant, asked for at construction
  std::chrono::microseconds spin{0};                ///< real time: the busy wait before each tick
  std::string jitter_log;  ///< real time: each run's tick jitter goes to this file once it ended; empty: nowhere
};

class PlantNode {
 public:
  explicit PlantNode(PlantNodeOptions options);
  ~PlantNode();
  PlantNode(const PlantNode&) = delete;
  PlantNode& operator=(const PlantNode&) = delete;

  /// Serves runs until SIGINT/SIGTERM.
  void serve();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace pma
