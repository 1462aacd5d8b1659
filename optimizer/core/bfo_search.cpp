#include "optimizer/core/bfo_search.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace pma::optimizer {

void validate(const BfoOptions& o) {
  const auto require = [](bool ok, const char* what) {
    if (!ok) throw std::invalid_argument(std::string("bfo: ") + what);
  };
  require(std::isfinite(o.initial_step) && o.initial_step > 0.0 && o.initial_step <= 1.0,
          "initial_step: expected a number in (0, 1]");
  require(std::isfinite(o.max_step) && o.max_step > 0.0 && o.max_step <= 1.0, "max_step: expected a number in (0, 1]");
  require(std::isfinite(o.expand) && o.expand > 1.0, "expand: expected a number > 1");
  require(std::isfinite(o.shrink) && o.shrink > 0.0 && o.shrink < 1.0, "shrink: expected a number in (0, 1)");
  require(o.stall_bases >= 1, "stall_bases: expected an integer >= 1");
}

BfoSearch::BfoSearch(std::span<const double> u0, double f0, const BfoOptions& options, std::uint64_t seed)
    : options_(options), random_(seed), u_(u0.begin(), u0.end()), f_(f0) {
  validate(options_);
  if (u_.empty()) throw std::invalid_argument("bfo: expected a start point");
  for (double& x : u_) x = std::clamp(x, 0.0, 1.0);
  step_ = std::min(options_.initial_step, options_.max_step);
}

void BfoSearch::new_basis() {
  const std::size_t n = u_.size();
  std::vector<double> inertia;
  if (!recent_.empty()) {
    inertia.assign(n, 0.0);
    for (const auto& s : recent_) {
      for (std::size_t i = 0; i < n; ++i) inertia[i] += s[i];
    }
  }
  basis_ = random_orthonormal_basis(n, random_, inertia);
  next_trial_ = 0;
}

void BfoSearch::trial_point(std::size_t t, std::vector<double>& trial) const {
  const std::size_t n = u_.size();
  std::size_t direction = t / 2;
  double sign = t % 2 == 0 ? 1.0 : -1.0;
  if (!recent_.empty()) {
    // +b_1, +b_2, -b_2, ..., +b_n, -b_n, -b_1.
    if (t == 0) {
      direction = 0;
    } else if (t == 2 * n - 1) {
      direction = 0;
      sign = -1.0;
    } else {
      direction = (t + 1) / 2;
      sign = t % 2 == 1 ? 1.0 : -1.0;
    }
  }
  for (std::size_t i = 0; i < n; ++i) {
    trial[i] = std::clamp(u_[i] + sign * step_ * basis_[direction][i], 0.0, 1.0);  // projection onto the bounds
  }
}

void BfoSearch::end_poll(bool success) {
  basis_.clear();
  if (success) {
    step_ = std::min(step_ * options_.expand, options_.max_step);
    stalled_ = 0;
    return;
  }
  // Only polls at the floor count towards convergence: a failure above it first shrinks the step.
  if (step_ <= run_floor_ && ++stalled_ >= options_.stall_bases) converged_ = true;
  step_ = std::max(step_ * options_.shrink, run_floor_);
}

std::int64_t BfoSearch::run(Evaluator& evaluator, std::int64_t max_evaluations) {
  const std::size_t n = u_.size();
  if (evaluator.space().dim() != n) {
    throw std::invalid_argument("bfo: expected a start point of " + std::to_string(evaluator.space().dim()) +
                                " values, got " + std::to_string(n));
  }
  run_floor_ = evaluator.stop().x_rel_tol;
  const double f_rel_tol = evaluator.stop().f_rel_tol;
  std::int64_t made = 0;
  std::vector<double> trial(n);
  while (!converged_ && made < max_evaluations) {
    if (basis_.empty()) new_basis();
    if (next_trial_ == 2 * n) {
      end_poll(false);
      continue;
    }
    trial_point(next_trial_++, trial);
    if (trial == u_) continue;  // projected back onto x: nothing to evaluate
    const double f = evaluator.evaluate(trial);
    ++made;
    ++evaluations_;
    if (f < f_ - f_rel_tol * std::abs(f_)) {
      if (options_.inertia > 0) {
        std::vector<double> taken(n);
        for (std::size_t i = 0; i < n; ++i) taken[i] = trial[i] - u_[i];
        recent_.push_back(std::move(taken));
        if (recent_.size() > options_.inertia) recent_.erase(recent_.begin());
      }
      u_ = trial;
      f_ = f;
      end_poll(true);
    }
  }
  // A poll whose last trial was the slice's last evaluation is closed now, so that convergence shows at once.
  if (!converged_ && !basis_.empty() && next_trial_ == 2 * n) end_poll(false);
  return made;
}

LocalSearchResult bfo_search(Evaluator& evaluator, std::span<const double> u0, std::optional<double> f0,
                             const BfoOptions& options, std::uint64_t seed, std::int64_t max_evaluations) {
  LocalSearchResult r;
  double start = 0.0;
  if (f0) {
    start = *f0;
  } else {
    start = evaluator.evaluate(u0);
    r.evaluations = 1;
  }
  BfoSearch search(u0, start, options, seed);
  r.evaluations += search.run(evaluator, max_evaluations - r.evaluations);
  r.u = search.u();
  r.f = search.f();
  r.converged = search.converged();
  return r;
}

}  // namespace pma::optimizer
