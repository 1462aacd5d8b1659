#pragma once
/// @file
/// The files the monitor writes for a run, the same as `pma simulate` writes (output/report.hpp), plus what only
/// the monitor knows: OUT/<run>/trajectory.csv row by row as the run goes, then summary.json with the plant's
/// summary and the monitor's counts, the plots, one line of OUT/runs.csv and of the results table on stdout.

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>

#include "idl/pma.h"
#include "metrics/metrics.hpp"
#include "runtime/run_recorder.hpp"
#include "scenario/scenario.hpp"

namespace pma {

/// OUT/<run>/trajectory.csv of a run being recorded, appended one row at a time.
class TrajectoryFile {
 public:
  /// Creates `dir`, removes summary.json and the plots of an earlier run of the same id there (they would describe
  /// another trajectory than the new CSV), and opens dir/trajectory.csv with its header. Throws std::runtime_error
  /// naming the folder or file.
  TrajectoryFile(std::filesystem::path dir, std::size_t dim, double h);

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

/// What a finished run's files are made of.
struct FinishedRun {
  std::string id;
  std::shared_ptr<const Scenario> scenario;
  std::filesystem::path dir;
  msg::EpisodeSummary plant;
  Metrics metrics;  ///< the monitor's, over the rows of trajectory.csv
  std::int64_t rows = 0;
  std::uint64_t gains_acks = 0;
  std::uint64_t disturbance_acks = 0;
  std::uint64_t rejected_samples = 0;

  /// Same accumulator, same order: exact equality when nothing was lost.
  [[nodiscard]] bool ise_matches_plant() const { return metrics.ise == plant.ise(); }
};

/// dir/summary.json: the keys of `pma simulate`, plus `plant_summary` (the plant's EpisodeSummary) and `monitor`
/// (its counts, rows and ise_matches_plant); it appears whole or not at all. Throws std::runtime_error.
void write_run_summary(const FinishedRun& run);
/// dir/time.png and phase.png from dir/trajectory.csv, with the disturbance windows shaded; staged. Throws
/// std::runtime_error (gnuplot missing or failing).
void write_run_plots(const FinishedRun& run);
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
