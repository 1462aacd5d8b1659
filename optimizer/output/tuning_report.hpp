#pragma once
/// @file
/// Outputs of an optimisation run (I/O, apart from the pure core): the evaluation history as CSV and the convergence
/// plot (best value against evaluations, log y) drawn by gnuplot.

#include <filesystem>
#include <ostream>
#include <string>
#include <string_view>
#include <vector>

#include "optimizer/core/evaluator.hpp"
#include "optimizer/core/search_space.hpp"

namespace pma::optimizer {

/// Header `id,<parameter names>,<value_name>,failed,best`, then one row per evaluation in id order: the parameter
/// values, the value (the penalty for a failed one), failed as 0 or 1, and the best value so far; numbers in shortest
/// round-trip form, so the file reproduces the history exactly.
void write_history_csv(std::ostream& out, const std::vector<Parameter>& parameters,
                       const std::vector<EvaluationRecord>& history, std::string_view value_name = "ise");

struct ConvergencePlot {
  std::filesystem::path csv;  ///< written by write_history_csv
  std::filesystem::path png;
  std::string title;
  std::size_t parameters = 0;  ///< number of parameter columns in the CSV
  std::string value_name = "ise";
};

/// The gnuplot script: every successful evaluation's value as a point and the best so far as a step line, against
/// the evaluation id, log y (the values must be > 0, as an ISE is); failed evaluations are left out (their penalty
/// would flatten the plot) and counted in the key.
std::string convergence_plot_script(const ConvergencePlot& plot, std::int64_t failures);

/// Renders the plot with gnuplot. Throws std::runtime_error when gnuplot is missing or fails, with its message.
void render_convergence_plot(const ConvergencePlot& plot, std::int64_t failures);

}  // namespace pma::optimizer
