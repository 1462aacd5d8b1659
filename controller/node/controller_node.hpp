#pragma once
/// @file
/// The controller participant: runs the scenario's controller (PMA or any baseline) for every run it serves.
///
/// Reads   pma/episode       EpisodeControl   latest  START builds the controller from the resolved scenario
///         pma/plant_state   PlantState       stream  xi_k (validated: dimension, finite, written by the run's plant)
///         pma/reference     ReferenceSample  stream  xi*_k in real time; in lockstep xi*_k is the scenario's
///         pma/claim_ack     ClaimAck         latest  the plant's answer to this controller's claims; its writer is
///                                                    the run's plant
///         pma/gains         GainsUpdate      queue   new PMA gains, validated, applied from a stated step
///         pma/summary       EpisodeSummary   latest  the plant's end of a run (any status)
/// Writes  pma/run_claim     RunClaim         latest  once a run's law is built: this participant, a token per run
///         pma/command       Command          stream  u_k, once both xi_k and xi*_k arrived, in step order, with the
///                                                    claim's token
///         pma/gains_ack     GainsAck         latest  accepted (with the step it applies from) or refused
///         pma/health        ParticipantHealth latest  done: with the run's bad-input record as its detail
///
/// Bad input (runtime/state_intake.hpp): a state is answered only when it has d finite entries and its writer is the
/// participant that acked this controller's claim; the others are counted by kind (not_finite, wrong_dimension,
/// not_from_plant, unknown_run), the first of each kind logged, with the refused gains updates. The record goes out
/// with the run's `done` and in the log.
///
/// Claims (docs/dds.md, "Claims and command authorisation"): a run is answered only once the plant took this
/// controller's claim, from the step its ack names; a refused claim (another controller serves the run) or a revoked
/// one (the run was taken over) ends the run here. With take_over, the controller serves that one live real-time
/// run: it claims it with take_over set, answers from the step the plant hands over with a law that starts fresh
/// there, and leaves when the run ends; a lockstep run, a run that has ended, none within take_over_timeout, or a
/// refusal by the plant make serve() throw with the reason.
///
/// Scheduling (--rt-priority, --cpu): the law runs on the DDS receive thread that delivers the states, so the
/// participant asks for SCHED_FIFO, locked memory and its CPU before it starts any thread: every thread inherits
/// them. What the system refused is one warning line; each claim states what the controller runs under, and the
/// plant's summary carries it (controller_scheduling).
///
/// Lifecycle: a run ends here when its last state (step N) is answered, when the plant's summary of it arrives
/// (a run the plant ended early: failed, stopped, diverged) or on STOP, whichever comes first. Its command and
/// gains-ack instances are then unregistered (after the last command: the plant gets all of them; the writers then
/// drop the run's samples and free the slots), its state is freed, and its id joins the last 4096 finished runs,
/// whose START, states and summary are ignored (a RunTable, runtime/run_table.hpp, which also holds the states of a
/// run that overtook its START until the START arrives). A long-lived controller thus serves any number of runs. The
/// unregister waits for the plant's acknowledgments on a thread of its own; meanwhile (a few ms) no command of any
/// run is written (see net::Writer::unregister), so a tuning worker's next run may start that much later.

#include <chrono>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "process/loop_scheduling.hpp"
#include "transport/transport_options.hpp"

namespace pma {

struct ControllerNodeOptions {
  int domain = 0;
  net::Transport transport = net::Transport::shm;
  std::string partition;                               ///< DDS partition of every endpoint ("": the default partition)
  std::set<std::string> runs;                          ///< run ids to serve; with run_prefixes also empty: every run
  std::vector<std::string> run_prefixes;               ///< also serve every run whose id starts with one of these
  std::string take_over;                               ///< a live real-time run to take over (then the only run served)
  std::chrono::milliseconds take_over_timeout{15000};  ///< the longest wait for its START, then for the plant's ack
  LoopScheduling scheduling;  ///< of every thread of the participant, asked for at construction
};

class ControllerNode {
 public:
  explicit ControllerNode(ControllerNodeOptions options);
  ~ControllerNode();
  ControllerNode(const ControllerNode&) = delete;
  ControllerNode& operator=(const ControllerNode&) = delete;

  /// Serves runs until SIGINT/SIGTERM; with take_over, until that run ends (throws std::runtime_error with the
  /// reason when the take-over is refused or times out).
  void serve();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace pma
