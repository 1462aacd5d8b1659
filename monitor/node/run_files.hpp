#pragma once
/// @file
/// The files the monitor writes for a run, the same as `pma simulate` writes (output/report.hpp), plus what only
/// the monitor knows: trajectory.csv row by row as the run goes, then summary.json with the plant's summary and
/// the monitor's counts, the plots, one line of OUT/runs.csv and of the results table on stdout.
///
/// A run is recorded into a staging folder beside its destination and placed only once it is over, so that a run
/// that fails never touches the files of an earlier run of the same id:
///
///   OUT/.<run>.recording-<pid>/          while the monitor with this pid records the run
///   OUT/<run>/                           once its summary says it ran to its end (ok or diverged); files of an
///                                        earlier run there are replaced only then
///   OUT/<run>.failed-<UTC time>-<pid>/   the partial record of a run that did not (no summary, stopped,
///                                        interrupted, aborted, failed), as it was when it ended

#include <sys/types.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "idl/pma.h"
#include "metrics/metrics.hpp"
#include "runtime/run_recorder.hpp"
#include "runtime/run_status.hpp"
#include "scenario/scenario.hpp"

namespace pma {

/// The folder this process records the run into while it lasts: OUT/.<run>.recording-<pid>.
std::filesystem::path recording_dir(const std::filesystem::path& out, const std::string& run_id, pid_t pid);

/// True for the statuses whose record replaces OUT/<run>/: ok and diverged, a run that ran to its end.
bool completes_record(runtime::RunStatus status);

/// Moves a recording (a folder made by recording_dir) to its place: its files into OUT/<run>/ when `complete`
/// (replacing those of the same name, and removing the run files of an earlier run that this one did not write),
/// else the whole folder to a new OUT/<run>.failed-<UTC time>-<pid>/ with the recording's pid. Returns where the
/// files are now. Throws std::filesystem::filesystem_error.
std::filesystem::path place_record(const std::filesystem::path& recording, const std::string& run_id, bool complete);

/// A new, empty OUT/<run>.failed-<UTC time>-<pid>/ (for what a process keeps of a failed run without a recording).
std::filesystem::path new_failed_dir(const std::filesystem::path& out, const std::string& run_id, pid_t pid);

/// The newest OUT/<run>.failed-...-<pid>/ that the process with `pid` made, if any.
std::optional<std::filesystem::path> failed_record_of(const std::filesystem::path& out, const std::string& run_id,
                                                      pid_t pid);

/// trajectory.csv of a run being recorded, appended one row at a time, in the run's recording folder.
class TrajectoryFile {
 public:
  /// Creates the recording folder of the run `destination` names (OUT/<run>: recording_dir(OUT, run, this
  /// process)) and opens trajectory.csv there with its header; a recording left there by an earlier process of
  /// the same pid is kept as a failed record first. Throws std::runtime_error naming the folder or file.
  TrajectoryFile(const std::filesystem::path& destination, std::size_t dim, double h);

  [[nodiscard]] const std::filesystem::path& path() const { return path_; }
  void write(const RecordedRow& row);
  /// Hands the rows written so far to the system, so that a killed monitor keeps them; false once a write failed.
  [[nodiscard]] bool flush();
  /// False when a write failed at any point.
  [[nodiscard]] bool close();

 private:
  std::filesystem::path path_;
  double h_;
  std::ofstream out_;
};

/// A participant of a run that was gone before the run's summary (DDS liveliness; docs/dds.md, "Lost peers").
struct LostPeer {
  std::string role;  ///< "plant" or "controller"
  std::string participant;
  std::int64_t after_state = -1;  ///< the last state of the run the monitor had then; -1: none
};

/// What a finished run's files are made of.
struct FinishedRun {
  std::string id;
  std::shared_ptr<const Scenario> scenario;
  std::filesystem::path dir;  ///< the recording folder
  msg::EpisodeSummary plant;
  Metrics metrics;             ///< the monitor's, over the rows of trajectory.csv
  std::int64_t rows = 0;       ///< rows in trajectory.csv
  std::int64_t last_row = -1;  ///< the step of its last row
  /// Steps of the plant's run without a row (samples lost or never published): the record is incomplete.
  std::vector<std::int64_t> missing_rows;
  std::uint64_t gains_acks = 0;
  std::uint64_t disturbance_acks = 0;
  std::uint64_t rejected_samples = 0;
  std::vector<LostPeer> lost_peers;
  std::uint64_t silences = 0;               ///< deadlines missed on the run's state stream
  std::uint64_t states_not_from_plant = 0;  ///< states of the run another participant wrote: never recorded
  /// The plant was gone without its summary: `plant` is the monitor's account (aborted, its last state's step, why),
  /// and summary.json's plant_summary is null.
  bool plant_lost = false;

  /// Same accumulator, same order: exact equality when nothing was lost.
  [[nodiscard]] bool ise_matches_plant() const { return metrics.ise == plant.ise(); }
  /// Every row of the plant's run is in trajectory.csv.
  [[nodiscard]] bool record_complete() const { return missing_rows.empty(); }
};

/// Ascending steps as ranges, "3, 7..9, 12", at most five ranges then "...".
[[nodiscard]] std::string describe_steps(const std::vector<std::int64_t>& steps);

/// dir/summary.json: the keys of `pma simulate`, plus `plant_summary` (the plant's EpisodeSummary) and `monitor`
/// (its counts, rows and ise_matches_plant); it appears whole or not at all. Throws std::runtime_error.
void write_run_summary(const FinishedRun& run);
/// dir/time.png and phase.png from dir/trajectory.csv, with the disturbance windows shaded; staged. Throws
/// std::runtime_error (gnuplot missing or failing).
void write_run_plots(const FinishedRun& run);
/// Places the finished run's recording (place_record): into OUT/<run>/ when the plant's status completes the record
/// and no row is missing, else into a failed folder, so that an incomplete record never replaces a whole one. Returns
/// where its files are now. Throws std::filesystem::filesystem_error.
std::filesystem::path place_run_files(const FinishedRun& run);
/// Appends the run's line to `path` (OUT/runs.csv), with the header first when the file is new or empty, in one
/// write so that lines of concurrent monitors do not interleave. False when appending failed.
[[nodiscard]] bool append_runs_csv(const std::filesystem::path& path, const FinishedRun& run);

/// The results table printed on stdout, one row per finished run, its header before the first row.
class ResultsTable {
 public:
  /// The run's row, preceded by the header the first time.
  [[nodiscard]] std::string next(const FinishedRun& run);

 private:
  bool header_written_ = false;
};

}  // namespace pma
