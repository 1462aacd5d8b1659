#include "optimizer/core/multistart.hpp"

#include <algorithm>
#include <cmath>
#include <memory>
#include <span>
#include <stdexcept>

namespace pma::optimizer {
namespace {

double scaled_distance(std::span<const double> a, std::span<const double> b) {
  double sum = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) sum += (a[i] - b[i]) * (a[i] - b[i]);
  return std::sqrt(sum / static_cast<double>(a.size()));
}

struct Candidate {
  std::vector<double> u;
  double f = 0.0;
};

}  // namespace

void validate(const MultistartOptions& o) {
  if (o.starts == 0) throw std::invalid_argument("multistart: starts: expected an integer >= 1");
  if (!(o.min_distance >= 0.0 && o.min_distance < 1.0)) {
    throw std::invalid_argument("multistart: min_distance: expected a number in [0, 1)");
  }
  if (o.round_evaluations < 0) throw std::invalid_argument("multistart: round_evaluations: expected an integer >= 0");
  validate(o.local);
}

std::size_t exploration_samples(const MultistartOptions& o, std::size_t n, std::int64_t max_evaluations) {
  if (o.samples > 0) return o.samples;
  const auto wanted = static_cast<std::int64_t>(6 * n);
  return static_cast<std::size_t>(std::max<std::int64_t>(1, std::min(wanted, max_evaluations / 3)));
}

void multistart_bfo(Evaluator& evaluator, const std::optional<std::vector<double>>& u0, const MultistartOptions& o,
                    SeededRandom& random) {
  validate(o);
  const std::size_t n = evaluator.space().dim();
  const double floor = evaluator.stop().x_rel_tol;
  const std::size_t samples = exploration_samples(o, n, evaluator.stop().max_evaluations);

  // 1. Exploration: the start and the Latin hypercube, one batch (a worker pool evaluates it concurrently).
  std::vector<Candidate> candidates;
  std::vector<std::vector<double>> points;
  if (u0) points.push_back(*u0);
  for (auto& p : latin_hypercube(samples, n, random)) points.push_back(std::move(p));
  const auto values = evaluator.evaluate_batch(points);
  for (std::size_t i = 0; i < points.size(); ++i) candidates.push_back({points[i], values[i]});
  // Stable: equal values keep the order of evaluation, so the run is reproducible.
  std::stable_sort(candidates.begin(), candidates.end(),
                   [](const Candidate& a, const Candidate& b) { return a.f < b.f; });

  // 2. Starts.
  std::vector<std::unique_ptr<BfoSearch>> racing;
  for (const Candidate& c : candidates) {
    if (racing.size() == o.starts) break;
    const bool near = std::any_of(racing.begin(), racing.end(),
                                  [&](const auto& s) { return scaled_distance(s->u(), c.u) < o.min_distance; });
    if (!near) racing.push_back(std::make_unique<BfoSearch>(c.u, c.f, o.local, random.fork()));
  }

  // 3. The race; ties in value keep the earlier start (stable sort), for reproducibility.
  std::int64_t round = o.round_evaluations > 0 ? o.round_evaluations : static_cast<std::int64_t>(10 * n);
  while (racing.size() > 1) {
    for (const auto& search : racing) (void)search->run(evaluator, round);
    std::stable_sort(racing.begin(), racing.end(), [](const auto& a, const auto& b) { return a->f() < b->f(); });
    racing.resize((racing.size() + 1) / 2);
    round *= 2;
  }
  BfoSearch& leader = *racing.front();
  (void)leader.run(evaluator, evaluator.remaining_evaluations());

  // 4. Restarts from the best point: a fresh basis sequence at a smaller scale is cheap and a converged search's
  // last bases may have been unlucky.
  std::vector<double> best_u = leader.u();
  double best_f = leader.f();
  double step = o.local.initial_step * o.local.shrink;
  while (step > floor) {
    BfoOptions restart = o.local;
    restart.initial_step = step;
    BfoSearch search(best_u, best_f, restart, random.fork());
    (void)search.run(evaluator, evaluator.remaining_evaluations());
    if (search.f() < best_f) {
      best_u = search.u();
      best_f = search.f();
    } else {
      step *= o.local.shrink;
    }
  }
}

}  // namespace pma::optimizer
