#pragma once
/// @file
/// The default strategy, "multistart_bfo": a seeded exploration of the box, then BFO-style searches from the best,
/// mutually distant, points found, raced against each other, then restarts from the best point.
///
/// Why not one local search: the PMA's ISE landscape is multi-modal (from gains (1, 1, 1, 1) local searches, BFO
/// included, stall 5-100 000x above the best value a dense grid finds). Why a race rather than many equal searches:
/// its good region is a long, narrow valley whose floor falls by only ~6% towards the optimum, so a search needs
/// 100-300 evaluations to follow it, and a budget of a few hundred affords one such search, not several.

#include <cstdint>
#include <optional>
#include <vector>

#include "optimizer/core/bfo_search.hpp"
#include "optimizer/core/evaluator.hpp"
#include "optimizer/core/random.hpp"

namespace pma::optimizer {

struct MultistartOptions {
  /// Searches raced (at most: fewer when the candidates are too close together).
  std::size_t starts = 2;
  /// Latin-hypercube exploration points, the start candidates (0: 6 per dimension, at most a third of the budget).
  std::size_t samples = 0;
  /// A candidate closer than this (unit-cube Euclidean distance over sqrt(n)) to one already taken is skipped.
  double min_distance = 0.1;
  /// Evaluations each search makes in the first race round (0: 10 per dimension). Each round doubles it and keeps
  /// the better half of the searches (by their best value) until one is left; it gets the rest of the budget.
  std::int64_t round_evaluations = 0;
  /// The searches' options.
  BfoOptions local;
};

/// Throws std::invalid_argument naming the field for starts = 0, min_distance outside [0, 1), a negative round
/// budget or invalid local options.
void validate(const MultistartOptions& options);

/// The exploration size used for n dimensions and the budget.
std::size_t exploration_samples(const MultistartOptions& options, std::size_t n, std::int64_t max_evaluations);

/// Runs the strategy:
/// 1. evaluates u0 if given (e.g. the scenario's hand-tuned gains), then a Latin hypercube of samples (one batch:
///    independent points, which a pool of workers could evaluate in parallel);
/// 2. takes up to `starts` candidates in order of value (u0 competes like the others), skipping any within
///    min_distance of one taken;
/// 3. races a BfoSearch from each (every search with its own seeded stream): rounds of round_evaluations, doubling,
///    the worse half dropped after each round; the last one runs until the budget is spent or it converges;
/// 4. while budget is left, restarts a search from the best point, its first step shrunk (x shrink) each time a
///    restart finds nothing better, down to the tolerance.
/// Ends by BudgetExhausted when the budget runs out, or returns when the restarts' step reaches the tolerance.
void multistart_bfo(Evaluator& evaluator, const std::optional<std::vector<double>>& u0,
                    const MultistartOptions& options, SeededRandom& random);

}  // namespace pma::optimizer
