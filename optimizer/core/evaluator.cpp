#include "optimizer/core/evaluator.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace pma::optimizer {

void validate(const StopCriteria& stop) {
  if (stop.max_evaluations < 1) {
    throw std::invalid_argument("max_evaluations: expected an integer >= 1, got " +
                                std::to_string(stop.max_evaluations));
  }
  if (!std::isfinite(stop.f_rel_tol) || stop.f_rel_tol < 0.0) {
    throw std::invalid_argument("f_rel_tol: expected a finite number >= 0");
  }
  if (!std::isfinite(stop.x_rel_tol) || stop.x_rel_tol <= 0.0 || stop.x_rel_tol >= 1.0) {
    throw std::invalid_argument("x_rel_tol: expected a number > 0 and < 1 (a fraction of each parameter's range)");
  }
  if (!std::isfinite(stop.max_time_s) || stop.max_time_s < 0.0) {
    throw std::invalid_argument("max_time: expected a finite number of seconds >= 0 (0: no limit)");
  }
}

std::string_view to_string(StopReason reason) {
  switch (reason) {
    case StopReason::converged: return "converged";
    case StopReason::max_evaluations: return "max_evaluations";
    case StopReason::max_time: return "max_time";
  }
  return "unknown";
}

Evaluator::Evaluator(SearchSpace space, Objective objective, StopCriteria stop, double failure_penalty,
                     Observer observer)
    : space_(std::move(space)),
      objective_(std::move(objective)),
      stop_(stop),
      failure_penalty_(failure_penalty),
      observer_(std::move(observer)),
      start_(std::chrono::steady_clock::now()) {
  if (!objective_) throw std::invalid_argument("optimizer: expected an objective function");
  if (!std::isfinite(failure_penalty_)) throw std::invalid_argument("failure_penalty: expected a finite number");
  validate(stop_);
  history_.reserve(static_cast<std::size_t>(std::min<std::int64_t>(stop_.max_evaluations, 1 << 20)));
}

Evaluator::Evaluator(SearchSpace space, BatchObjective objective, StopCriteria stop, double failure_penalty,
                     Observer observer)
    : space_(std::move(space)),
      batch_(std::move(objective)),
      stop_(stop),
      failure_penalty_(failure_penalty),
      observer_(std::move(observer)),
      start_(std::chrono::steady_clock::now()) {
  if (!batch_) throw std::invalid_argument("optimizer: expected an objective function");
  if (!std::isfinite(failure_penalty_)) throw std::invalid_argument("failure_penalty: expected a finite number");
  validate(stop_);
  history_.reserve(static_cast<std::size_t>(std::min<std::int64_t>(stop_.max_evaluations, 1 << 20)));
}

double Evaluator::elapsed_s() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

std::optional<StopReason> Evaluator::exhausted() const {
  if (remaining_evaluations() <= 0) return StopReason::max_evaluations;
  if (stop_.max_time_s > 0.0 && elapsed_s() >= stop_.max_time_s) return StopReason::max_time;
  return std::nullopt;
}

void Evaluator::record(std::vector<double> x, double value) {
  EvaluationRecord r;
  r.id = static_cast<std::int64_t>(history_.size());
  r.x = std::move(x);
  r.failed = !std::isfinite(value);
  r.f = r.failed ? failure_penalty_ : value;
  if (r.failed) ++failures_;
  if (!best_ || r.f < history_[*best_].f) best_ = history_.size();
  r.best = best_ == history_.size() ? r.f : history_[*best_].f;
  history_.push_back(std::move(r));
  if (observer_) observer_(history_.back());
}

double Evaluator::evaluate(std::span<const double> u) {
  if (const auto reason = exhausted()) throw BudgetExhausted(*reason);
  std::vector<double> x = space_.from_unit(u);
  double value = 0.0;
  if (objective_) {
    value = objective_(x);
  } else {
    const std::vector<std::vector<double>> xs{x};
    const std::vector<double> values = batch_(static_cast<std::int64_t>(history_.size()), xs);
    if (values.size() != 1)
      throw std::runtime_error("optimizer: the batch objective returned a wrong number of values");
    value = values[0];
  }
  record(std::move(x), value);
  return history_.back().f;
}

std::vector<double> Evaluator::evaluate_batch(const std::vector<std::vector<double>>& points) {
  if (!batch_) {
    std::vector<double> values;
    values.reserve(points.size());
    for (const auto& u : points) values.push_back(evaluate(u));
    return values;
  }
  if (const auto reason = exhausted()) throw BudgetExhausted(*reason);
  const std::size_t n = std::min(points.size(), static_cast<std::size_t>(remaining_evaluations()));
  std::vector<std::vector<double>> xs;
  xs.reserve(n);
  for (std::size_t i = 0; i < n; ++i) xs.push_back(space_.from_unit(points[i]));
  const std::vector<double> raw = batch_(static_cast<std::int64_t>(history_.size()), xs);
  if (raw.size() != n) throw std::runtime_error("optimizer: the batch objective returned a wrong number of values");
  std::vector<double> values;
  values.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    record(std::move(xs[i]), raw[i]);
    values.push_back(history_.back().f);
  }
  if (n < points.size()) throw BudgetExhausted(StopReason::max_evaluations);
  return values;
}

}  // namespace pma::optimizer
