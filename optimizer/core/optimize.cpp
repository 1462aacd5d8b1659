#include "optimizer/core/optimize.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include "optimizer/core/random.hpp"

namespace pma::optimizer {

void validate(const OptimizerOptions& o) {
  validate(o.stop);
  if (!std::isfinite(o.failure_penalty)) throw std::invalid_argument("failure_penalty: expected a finite number");
  validate(o.bfo);
  validate(o.multistart);
  validate(o.nlopt);
}

namespace {

void check(const SearchSpace& space, const OptimizerOptions& options, const std::optional<std::vector<double>>& x0) {
  validate(options);
  if (x0 && x0->size() != space.dim()) {
    throw std::invalid_argument("start point: expected " + std::to_string(space.dim()) + " values, got " +
                                std::to_string(x0->size()));
  }
}

OptimizationResult run(Evaluator& evaluator, const OptimizerOptions& options,
                       const std::optional<std::vector<double>>& x0) {
  const SearchSpace& space = evaluator.space();
  SeededRandom random(options.seed);
  const std::optional<std::vector<double>> u0 = x0 ? std::optional(space.to_unit(*x0)) : std::nullopt;
  const std::vector<double> start = u0.value_or(space.centre());

  OptimizationResult result;
  result.algorithm = options.algorithm;
  result.seed = options.seed;
  try {
    switch (options.algorithm) {
      case Algorithm::multistart_bfo: multistart_bfo(evaluator, u0, options.multistart, random); break;
      case Algorithm::bfo:
        (void)bfo_search(evaluator, start, std::nullopt, options.bfo, random.fork(), options.stop.max_evaluations);
        break;
      default: result.stop_reason = run_nlopt(options.algorithm, evaluator, start, options.nlopt, options.seed); break;
    }
  } catch (const BudgetExhausted& e) {
    result.stop_reason = e.reason();
  }
  // A search that ended on its own share of the budget just as the budget ran out ended by the budget.
  if (result.stop_reason == StopReason::converged && evaluator.remaining_evaluations() == 0) {
    result.stop_reason = StopReason::max_evaluations;
  }
  result.wall_time_s = evaluator.elapsed_s();
  result.evaluations = static_cast<std::int64_t>(evaluator.history().size());
  result.failures = evaluator.failures();
  if (const auto best = evaluator.best_index()) {
    const EvaluationRecord& b = evaluator.history()[*best];
    result.best_x = b.x;
    result.best_f = b.f;
    result.best_failed = b.failed;
  }
  result.history = evaluator.release_history();
  return result;
}

}  // namespace

OptimizationResult optimize(const SearchSpace& space, const Objective& objective, const OptimizerOptions& options,
                            const std::optional<std::vector<double>>& x0, const Evaluator::Observer& observer) {
  check(space, options, x0);
  Evaluator evaluator(space, objective, options.stop, options.failure_penalty, observer);
  return run(evaluator, options, x0);
}

OptimizationResult optimize(const SearchSpace& space, const BatchObjective& objective, const OptimizerOptions& options,
                            const std::optional<std::vector<double>>& x0, const Evaluator::Observer& observer) {
  check(space, options, x0);
  Evaluator evaluator(space, objective, options.stop, options.failure_penalty, observer);
  return run(evaluator, options, x0);
}

}  // namespace pma::optimizer
