#pragma once
/// @file
/// The one door through which every solver evaluates the objective: it maps the solver's unit-cube point to the
/// problem's units, substitutes the failure penalty, enforces the budget (evaluations, wall time), and records every
/// evaluation, with an id, in the history.
///
/// Each evaluation is a request with an id (its index in the history) answered by a value; the in-process backend
/// answers at once by calling the Objective. A pool of remote workers answers through a BatchObjective: solvers that
/// have several independent points hand them over together (evaluate_batch), the pool evaluates them concurrently,
/// and the evaluator records them in id order, so the history never depends on which answer came first.

#include <chrono>
#include <cstdint>
#include <exception>
#include <functional>
#include <optional>
#include <span>
#include <string_view>
#include <vector>

#include "optimizer/core/search_space.hpp"

namespace pma::optimizer {

/// f(x), x in the problem's units (inside the search space's box). A non-finite value (NaN, +-inf) means the
/// evaluation failed (e.g. a diverging episode): it is recorded as failed with the penalty instead.
using Objective = std::function<double(std::span<const double>)>;

/// The values of several points at once, for the evaluations with ids first_id, first_id + 1, ... (same rules as
/// Objective per value; the result has one value per point, in order).
using BatchObjective =
    std::function<std::vector<double>(std::int64_t first_id, const std::vector<std::vector<double>>& xs)>;

/// When a run stops. Budgets (evaluations, time) hold for the whole run; the tolerances decide when one local search
/// has converged. 0 disables a tolerance or the time limit.
struct StopCriteria {
  std::int64_t max_evaluations = 1000;  ///< > 0
  /// A step counts as progress only if it lowers f by more than f_rel_tol |f|.
  double f_rel_tol = 0.0;
  /// Smallest step, as a fraction of every parameter's range (of log10 x for log parameters); > 0.
  double x_rel_tol = 1e-4;
  double max_time_s = 0.0;  ///< wall time, seconds (0: no limit)
};

/// Throws std::invalid_argument naming the field for max_evaluations < 1, a negative or non-finite tolerance or
/// time, or x_rel_tol <= 0.
void validate(const StopCriteria& stop);

/// One evaluation as recorded in the history.
struct EvaluationRecord {
  std::int64_t id = 0;    ///< 0, 1, ... in order of request
  std::vector<double> x;  ///< the point, in the problem's units
  double f = 0.0;         ///< the objective's value, or the failure penalty when failed
  bool failed = false;    ///< the objective returned a non-finite value
  double best = 0.0;      ///< min f over records 0..id
  friend bool operator==(const EvaluationRecord&, const EvaluationRecord&) = default;
};

enum class StopReason { converged, max_evaluations, max_time };
std::string_view to_string(StopReason reason);

/// Thrown by Evaluator::evaluate when the budget is spent; solvers let it unwind to optimize(), which ends the run.
class BudgetExhausted : public std::exception {
 public:
  explicit BudgetExhausted(StopReason reason) : reason_(reason) {}
  [[nodiscard]] StopReason reason() const { return reason_; }
  [[nodiscard]] const char* what() const noexcept override { return "optimizer budget exhausted"; }

 private:
  StopReason reason_;
};

class Evaluator {
 public:
  /// Called after every evaluation, with the record just added (progress display; no effect on the run).
  using Observer = std::function<void(const EvaluationRecord&)>;

  /// `failure_penalty` (finite) replaces the value of a failed evaluation, so solvers only ever see finite numbers;
  /// it should exceed every value of a successful one. Throws std::invalid_argument for an empty objective, a
  /// non-finite penalty or invalid stop criteria.
  Evaluator(SearchSpace space, Objective objective, StopCriteria stop, double failure_penalty, Observer observer = {});
  /// The same with a batch objective: evaluate() asks it for one point, evaluate_batch() for all of them at once.
  /// Throws std::invalid_argument as above, and std::runtime_error later if it returns the wrong number of values.
  Evaluator(SearchSpace space, BatchObjective objective, StopCriteria stop, double failure_penalty,
            Observer observer = {});

  /// Evaluates the point u of the unit cube (projected into [0, 1]^n first) and returns the value solvers use
  /// (f, or the penalty). Throws BudgetExhausted, evaluating nothing, once max_evaluations or max_time is reached.
  double evaluate(std::span<const double> u);
  /// Evaluates several independent points (with a batch objective: all at once) and records them in order; the
  /// values are those of evaluate(). When fewer evaluations are left than points, only that many (the first ones)
  /// are evaluated and recorded, then BudgetExhausted is thrown.
  std::vector<double> evaluate_batch(const std::vector<std::vector<double>>& points);

  /// The reason the budget is spent, if it is (checks the clock).
  [[nodiscard]] std::optional<StopReason> exhausted() const;
  [[nodiscard]] std::int64_t remaining_evaluations() const {
    return stop_.max_evaluations - static_cast<std::int64_t>(history_.size());
  }

  [[nodiscard]] const SearchSpace& space() const { return space_; }
  [[nodiscard]] const StopCriteria& stop() const { return stop_; }
  [[nodiscard]] double failure_penalty() const { return failure_penalty_; }
  [[nodiscard]] const std::vector<EvaluationRecord>& history() const { return history_; }
  /// Index of the best record (lowest f, earliest on ties), if any.
  [[nodiscard]] std::optional<std::size_t> best_index() const { return best_; }
  [[nodiscard]] std::int64_t failures() const { return failures_; }
  /// Seconds since construction.
  [[nodiscard]] double elapsed_s() const;
  /// Takes the history out (the evaluator is done).
  std::vector<EvaluationRecord> release_history() { return std::move(history_); }

 private:
  SearchSpace space_;
  void record(std::vector<double> x, double value);

  Objective objective_;
  BatchObjective batch_;
  StopCriteria stop_;
  double failure_penalty_;
  Observer observer_;
  std::chrono::steady_clock::time_point start_;
  std::vector<EvaluationRecord> history_;
  std::optional<std::size_t> best_;
  std::int64_t failures_ = 0;
};

}  // namespace pma::optimizer
