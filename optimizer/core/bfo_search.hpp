#pragma once
/// @file
/// A BFO-style direct search (docs/math.md §6, after Porcelli & Toint's Brute Force Optimizer), over the unit cube
/// of a SearchSpace.

#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "optimizer/core/evaluator.hpp"
#include "optimizer/core/random.hpp"

namespace pma::optimizer {

struct BfoOptions {
  double initial_step = 0.25;  ///< Delta_0, as a fraction of every parameter's (scaled) range
  double expand = 1.42;        ///< Delta *= expand after a successful poll
  double shrink = 0.2;         ///< Delta *= shrink after a poll without success
  double max_step = 0.5;       ///< Delta never exceeds this
  /// The first poll direction is the mean of the last `inertia` successful steps (0: every basis fully random).
  /// 6 rather than 3: on the PMA's narrow ISE valley the longer memory aims better along it (measured from the
  /// hand gains of 03_pma_reference_1: 95th percentile of evaluations to ISE 3.1e-5 over 60 seeds 196, not 296).
  std::size_t inertia = 6;
  /// Polls along this many fresh bases must fail at the smallest step (StopCriteria::x_rel_tol) before the search
  /// declares convergence: one failed basis at a small step can be bad luck, several are a local minimum.
  int stall_bases = 3;
};

/// Throws std::invalid_argument naming the field for a value out of range (steps in (0, 1], expand > 1,
/// shrink in (0, 1), stall_bases >= 1).
void validate(const BfoOptions& options);

/// The search as a resumable object: run() can be called with any slices of budget and makes exactly the
/// evaluations one uninterrupted run would (the multistart races several searches this way).
///
/// One iteration (a poll) draws an orthonormal basis b_1..b_n whose b_1 is the inertia direction, the mean of the
/// last successful steps, and the rest random (random_orthonormal_basis); it then tries x + Delta b_1, x +- Delta b_2,
/// ..., x +- Delta b_n and last x - Delta b_1 (going back against the recent motion is the least likely to descend;
/// without inertia the order is +b_1, -b_1, +b_2, ...). Trial points are projected onto the cube [0, 1]^n (one
/// the projection does not move is skipped). The first trial with f < f(x) - f_rel_tol |f(x)| is taken
/// (opportunistic polling) and Delta grows by `expand`, up to max_step; when none is, Delta shrinks by `shrink`,
/// down to the floor x_rel_tol, and after `stall_bases` failed polls at the floor the search has converged.
class BfoSearch {
 public:
  /// u0 in [0, 1]^n (projected), f0 its value (already evaluated); `seed` drives the bases.
  BfoSearch(std::span<const double> u0, double f0, const BfoOptions& options, std::uint64_t seed);

  /// Makes at most max_evaluations evaluations (fewer once converged); returns how many it made. The evaluator's
  /// budget ends it by BudgetExhausted (the search stays consistent and can report its best point).
  std::int64_t run(Evaluator& evaluator, std::int64_t max_evaluations);

  [[nodiscard]] const std::vector<double>& u() const { return u_; }
  [[nodiscard]] double f() const { return f_; }
  [[nodiscard]] double step() const { return step_; }
  [[nodiscard]] bool converged() const { return converged_; }
  [[nodiscard]] std::int64_t evaluations() const { return evaluations_; }

 private:
  void new_basis();
  /// The point of trial t of the current poll (before projection): +b_1, +-b_2, ..., -b_1.
  void trial_point(std::size_t t, std::vector<double>& trial) const;
  void end_poll(bool success);

  BfoOptions options_;
  SeededRandom random_;
  std::vector<double> u_;
  double f_;
  double step_;
  double run_floor_ = 0.0;  // StopCriteria::x_rel_tol of the evaluator run() was given
  int stalled_ = 0;
  bool converged_ = false;
  std::int64_t evaluations_ = 0;
  std::vector<std::vector<double>> recent_;  // the last successful steps, oldest first
  std::vector<std::vector<double>> basis_;   // the current poll's directions; empty: a new poll starts
  std::size_t next_trial_ = 0;               // the next trial of the current poll, 0..2n-1
};

struct LocalSearchResult {
  std::vector<double> u;  ///< best point found, unit cube
  double f = 0.0;
  std::int64_t evaluations = 0;  ///< made by this search (the start's included when f0 was not given)
  bool converged = false;        ///< stopped by the tolerances, not by max_evaluations
};

/// One BfoSearch from u0 (evaluated first unless f0 is given), for at most max_evaluations evaluations in all.
LocalSearchResult bfo_search(Evaluator& evaluator, std::span<const double> u0, std::optional<double> f0,
                             const BfoOptions& options, std::uint64_t seed, std::int64_t max_evaluations);

}  // namespace pma::optimizer
