#pragma once
/// @file
/// Run outputs, shared by `pma simulate` and the monitor participant: the per-step CSV, the JSON summary and the
/// paper's two plots (xi and xi* against time; the phase plane), written so that a failure leaves no
/// half-written output behind.

#include <nlohmann/json.hpp>

#include <chrono>
#include <filesystem>
#include <ostream>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "metrics/metrics.hpp"
#include "metrics/trajectory.hpp"

namespace pma {

/// Header `k,t,xi_0..,ref_0..,u_0..,d_0..` and one row per step, numbers in shortest round-trip form (so two
/// runs are bit-identical exactly when their CSV files are byte-identical).
void write_trajectory_csv(std::ostream& out, const Trajectory& trajectory, double h);
/// The same, one piece at a time (the monitor writes rows as samples arrive).
void write_trajectory_header(std::ostream& out, std::size_t dim);
void write_trajectory_row(std::ostream& out, std::int64_t k, double h, std::span<const double> xi,
                          std::span<const double> reference, std::span<const double> u, std::span<const double> d);

nlohmann::json metrics_to_json(const Metrics& metrics);

struct PlotRequest {
  std::filesystem::path csv;  ///< written by write_trajectory_csv
  std::filesystem::path out_dir;
  std::string title;
  std::size_t dim = 2;
  Eigen::VectorXd xi0, target;
  std::vector<std::pair<double, double>> shaded_windows;  ///< disturbance windows [t_first, t_last], shaded
};

/// Writes x in shortest round-trip form (std::to_chars).
void write_number(std::ostream& out, double x);
/// A path or text as a gnuplot single-quoted string.
std::string gnuplot_quoted(const std::filesystem::path& p);
/// The longest run_gnuplot waits for gnuplot before it stops it.
inline constexpr std::chrono::seconds kGnuplotTimeout{300};

/// Runs gnuplot, found on PATH and started without a shell, on `script` (written beside `log` and removed again),
/// its stderr into `log`. Throws std::runtime_error when gnuplot is missing, fails (quoting its message) or takes
/// longer than kGnuplotTimeout.
void run_gnuplot(const std::string& script, const std::filesystem::path& log);

/// Renders time.png and (for d >= 2, axes 0 and 1) phase.png with gnuplot. Throws std::runtime_error when
/// gnuplot is missing or fails, with its message.
void render_plots(const PlotRequest& request);

/// Output written into a hidden staging folder next to the destination and moved into place by commit(); if
/// commit() is never reached (an exception, a crash) the destination keeps its previous content and the staging
/// folder is removed.
class StagedOutput {
 public:
  explicit StagedOutput(std::filesystem::path destination);
  ~StagedOutput();
  StagedOutput(const StagedOutput&) = delete;
  StagedOutput& operator=(const StagedOutput&) = delete;

  [[nodiscard]] const std::filesystem::path& dir() const { return staging_; }
  /// Moves every staged file into the destination (created if needed), replacing files of the same name.
  void commit();

 private:
  std::filesystem::path destination_;
  std::filesystem::path staging_;
};

}  // namespace pma
