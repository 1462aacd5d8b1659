#pragma once
/// @file
/// The monitor participant: records every run it serves from what it observes on the topics, into the same
/// per-run output as `pma simulate` (OUT/<run_id>/trajectory.csv, summary.json, time.png, phase.png), and adds one
/// line per run to OUT/runs.csv and to a table on stdout. It publishes nothing but its health.
///
/// Reads   pma/episode          EpisodeControl     latest  START opens the run's output from its resolved scenario
///         pma/plant_state      PlantState         stream  xi_k, with the u_{k-1}, d_{k-1} applied to reach it
///         pma/reference        ReferenceSample    stream  xi*_k
///         pma/summary          EpisodeSummary     latest  closes the run: last row, summary.json, plots, runs.csv
///         pma/gains_ack        GainsAck           latest  logged and counted into the run's summary
///         pma/disturbance_ack  DisturbanceAck     latest  logged and counted into the run's summary
/// Writes  pma/health           ParticipantHealth  latest  ready; running <run> at START; done <run> once every file
///                                                          of the run is written (failed <run> when it is skipped)
///
/// Row k of trajectory.csv is (k, t_k, xi_k, xi*_k, u_k, d_k). PlantState k+1 carries u_k and d_k, so row k is
/// complete once PlantState k, PlantState k+1 and ReferenceSample k arrived; the last row (normally N) has
/// u = d = 0, as in `pma simulate`, and is written when the EpisodeSummary arrives. Topics are not ordered with
/// respect to each other (the summary may even overtake the last state), so samples are buffered by step, rows
/// are written strictly in step order and appended only, and a run whose summary arrived is closed once its last
/// step arrived, or `summary_grace` after the summary with whatever arrived. Samples that arrive before their
/// START are kept (unvalidated) until it arrives. A sample of the wrong dimension, with a non-finite value or past
/// step N is rejected: logged, counted, never written.
///
/// The metrics are recomputed from the observed (xi_k, xi*_k) with the plant's own MetricsAccumulator, in step
/// order, so when nothing was lost the monitor's ISE equals EpisodeSummary.ise bit for bit; summary.json records
/// both and `monitor.ise_matches_plant`.
///
/// The recording itself (validation, rows in step order, the grace, the metrics) is runtime/run_recorder.hpp's
/// RunRecorder, one per run; this node wires the topics to it, its rows to the run's files (run_files.hpp) and its
/// progress to the terminal (status_line.hpp).

#include <chrono>
#include <filesystem>
#include <memory>
#include <set>
#include <string>

#include "transport/transport_options.hpp"
#include "web/live_runs.hpp"

namespace pma {

struct MonitorNodeOptions {
  int domain = 0;
  net::Transport transport = net::Transport::shm;
  std::set<std::string> runs;  ///< run ids to record; empty: every run
  std::filesystem::path out = "out";
  bool plots = true;
  bool status_line = true;  ///< a live "\r<run>: step k/N  ISE so far x" on stderr, when stderr is a terminal
  /// How long after a run's summary its missing samples are waited for before the run is closed without them.
  std::chrono::milliseconds summary_grace{2000};
  /// Report "ready" only once a plant's state and summary writers are matched (at most 30 s): an orchestrator that
  /// waits for "ready" before its START then knows this monitor listens. (A plant keeps a finished run's samples
  /// for late joiners until its next run ends, and drops them then.)
  bool ready_after_plant = false;
  /// The web view's snapshot (web/live_runs.hpp), fed with each run's start, rows, gains changes and end; null: none.
  /// The monitor's threads only push into it, under its short lock; the HTTP threads read it.
  std::shared_ptr<web::LiveRuns> live;
};

class MonitorNode {
 public:
  /// Throws std::invalid_argument when a run id of options.runs is not a valid run id, and net::DdsError when
  /// the participant cannot be created.
  explicit MonitorNode(MonitorNodeOptions options);
  /// Finishes the runs whose files are being written; closes the CSV of a run still in progress (its rows so far
  /// stay, it gets no summary.json).
  ~MonitorNode();
  MonitorNode(const MonitorNode&) = delete;
  MonitorNode& operator=(const MonitorNode&) = delete;

  /// Records runs until SIGINT/SIGTERM.
  void serve();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace pma
