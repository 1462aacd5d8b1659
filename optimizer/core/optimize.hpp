#pragma once
/// @file
/// One entry point for every solver: optimize() builds the Evaluator, runs the chosen algorithm, and returns the
/// best point with the full evaluation history. Pure: no I/O (progress goes to an optional observer).

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "optimizer/core/algorithm.hpp"
#include "optimizer/core/bfo_search.hpp"
#include "optimizer/core/evaluator.hpp"
#include "optimizer/core/multistart.hpp"
#include "optimizer/core/nlopt_solver.hpp"
#include "optimizer/core/search_space.hpp"

namespace pma::optimizer {

/// Default failure penalty: far above any ISE of a run that stays bounded on the shipped scenarios (open loop 0.725),
/// so the solvers move away from diverging gains, and finite, so that NLopt's models and the history stay numbers.
inline constexpr double kDefaultFailurePenalty = 1e6;

struct OptimizerOptions {
  Algorithm algorithm = Algorithm::multistart_bfo;
  /// Seeds every stochastic part: the exploration, the bases of the BFO-style search, NLopt's generator.
  std::uint64_t seed = 1;
  StopCriteria stop;
  double failure_penalty = kDefaultFailurePenalty;
  BfoOptions bfo;                ///< algorithm bfo
  MultistartOptions multistart;  ///< algorithm multistart_bfo
  NloptOptions nlopt;            ///< the NLopt algorithms
};

/// Throws std::invalid_argument naming the field of the first invalid option.
void validate(const OptimizerOptions& options);

struct OptimizationResult {
  Algorithm algorithm = Algorithm::multistart_bfo;
  std::uint64_t seed = 0;
  std::vector<double> best_x;  ///< problem units
  double best_f = 0.0;
  bool best_failed = false;  ///< even the best evaluation failed (every one did)
  std::int64_t evaluations = 0;
  std::int64_t failures = 0;
  double wall_time_s = 0.0;
  StopReason stop_reason = StopReason::converged;
  std::vector<EvaluationRecord> history;
};

/// Minimises `objective` over `space`. x0 (problem units, projected into the box) is the local solvers' start and
/// one of multistart_bfo's candidates; without it they start from the box centre. Throws std::invalid_argument for
/// invalid options or a start point of the wrong size; exceptions from the objective propagate.
OptimizationResult optimize(const SearchSpace& space, const Objective& objective, const OptimizerOptions& options,
                            const std::optional<std::vector<double>>& x0 = std::nullopt,
                            const Evaluator::Observer& observer = {});
/// The same through a batch objective (e.g. a pool of workers): independent points are evaluated concurrently,
/// and the result is the same as with the equivalent Objective, whatever order the answers come in.
OptimizationResult optimize(const SearchSpace& space, const BatchObjective& objective, const OptimizerOptions& options,
                            const std::optional<std::vector<double>>& x0 = std::nullopt,
                            const Evaluator::Observer& observer = {});

}  // namespace pma::optimizer
