#pragma once
/// @file
/// The NLopt backend: NLopt's derivative-free solvers over the unit cube of a SearchSpace, every evaluation going
/// through the Evaluator (so the budget, the penalty and the history are the same as for the BFO-style search).

#include <cstdint>
#include <span>

#include "optimizer/core/algorithm.hpp"
#include "optimizer/core/evaluator.hpp"

namespace pma::optimizer {

struct NloptOptions {
  /// The local solvers' initial step, fraction of each parameter's range.
  double initial_step = 0.1;
  /// G_MLSL_LDS's local solver (an LN_* algorithm).
  Algorithm local_algorithm = Algorithm::ln_sbplx;
  /// G_MLSL_LDS: evaluations per local search (0: max(20 n, max_evaluations / 10)). MLSL starts local searches
  /// until the global budget is spent, so each one needs a bound of its own.
  std::int64_t local_max_evaluations = 0;
  /// GN_CRS2_LM and G_MLSL_LDS population (0: NLopt's default, 10 (n + 1) for CRS2, 4 for MLSL).
  unsigned population = 0;
};

/// Throws std::invalid_argument naming the field (a local algorithm that is not LN_*, a step outside (0, 1], a
/// negative evaluation bound).
void validate(const NloptOptions& options);

/// Runs `algorithm` (is_nlopt) from u0 (unit cube; the global solvers ignore it) until NLopt's tolerances
/// (StopCriteria, x_rel_tol as an absolute tolerance in the unit cube) or the budget stop it. `seed` seeds NLopt's
/// generator (nlopt::srand, process-wide) for the stochastic ones. Returns the reason it stopped. An exception thrown
/// by the objective is rethrown unchanged; a problem NLopt refuses (e.g. BOBYQA in one dimension) gives
/// std::invalid_argument naming the algorithm.
StopReason run_nlopt(Algorithm algorithm, Evaluator& evaluator, std::span<const double> u0, const NloptOptions& options,
                     std::uint64_t seed);

}  // namespace pma::optimizer
