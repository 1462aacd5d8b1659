// Tuning quality benchmark (not a test): the best ISE of a dense log-spaced grid over the tuning box, then, for every
// algorithm and several seeds, how many evaluations it needs to come within 1% of that grid best, starting from the
// scenario's own gains (the paper's (1, 20, 100, 0.1)) or --start. In-process, as the `inproc` backend evaluates: the
// numbers do not depend on the workers (see tests/system/campaign_test.cpp). Run it with scripts/bench_campaign.sh.
#include <fmt/format.h>
#include <fmt/ranges.h>
#include <CLI/CLI.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iostream>
#include <limits>
#include <thread>
#include <vector>

#include "optimizer/core/optimize.hpp"
#include "optimizer/tuning/pma_objective.hpp"
#include "optimizer/tuning/tuning_config.hpp"
#include "scenario/scenario.hpp"

using namespace pma;
using namespace pma::optimizer;

namespace {

struct Grid {
  double best = std::numeric_limits<double>::infinity();
  std::vector<double> x;
  std::int64_t points = 0;
  std::int64_t failed = 0;
  double seconds = 0.0;
};

/// Every point of a g^n grid, log-spaced per log parameter (linear otherwise), both ends included; split over
/// threads by the first coordinate.
Grid dense_grid(const PmaTuningObjective& objective, const std::vector<Parameter>& params, int g, int threads) {
  const std::size_t n = params.size();
  auto coordinate = [&](std::size_t i, int k) {
    const Parameter& p = params[i];
    const double t = static_cast<double>(k) / (g - 1);
    return p.log ? std::pow(10.0, std::log10(p.lower) + t * (std::log10(p.upper) - std::log10(p.lower)))
                 : p.lower + t * (p.upper - p.lower);
  };
  std::int64_t total = 1;
  for (std::size_t i = 0; i < n; ++i) total *= g;
  std::vector<Grid> partial(static_cast<std::size_t>(threads));
  const auto start = std::chrono::steady_clock::now();
  std::vector<std::thread> pool;
  for (int t = 0; t < threads; ++t) {
    pool.emplace_back([&, t] {
      Grid& mine = partial[static_cast<std::size_t>(t)];
      std::vector<double> x(n);
      for (std::int64_t index = t; index < total; index += threads) {
        std::int64_t rest = index;
        for (std::size_t i = 0; i < n; ++i) {
          x[i] = coordinate(i, static_cast<int>(rest % g));
          rest /= g;
        }
        const double f = objective.ise(x);
        ++mine.points;
        if (!std::isfinite(f)) {
          ++mine.failed;
        } else if (f < mine.best) {
          mine.best = f;
          mine.x = x;
        }
      }
    });
  }
  for (auto& th : pool) th.join();
  Grid all;
  for (const Grid& p : partial) {
    all.points += p.points;
    all.failed += p.failed;
    if (p.best < all.best) {
      all.best = p.best;
      all.x = p.x;
    }
  }
  all.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return all;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Evaluations each tuning algorithm needs to come within 1% of a dense grid's best ISE"};
  std::string scenario_file = std::string(PMA_SOURCE_DIR) + "/scenarios/03_pma_reference_1.yaml";
  int g = 24;
  int seeds = 5;
  std::int64_t budget = 1000;
  double tolerance = 0.01;
  int threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  std::vector<double> start;
  app.add_option("--scenario", scenario_file, "PMA scenario")->capture_default_str();
  app.add_option("--grid", g, "Grid points per parameter (g^4 episodes)")->capture_default_str();
  app.add_option("--seeds", seeds, "Seeds per algorithm (1..N)")->capture_default_str();
  app.add_option("--budget", budget, "Evaluations per run")->capture_default_str();
  app.add_option("--tolerance", tolerance, "Relative distance to the grid best")->capture_default_str();
  app.add_option("--threads", threads, "Threads for the grid")->capture_default_str();
  app.add_option("--start", start, "Start gains kp,ki,k_alpha,k_beta (default: the scenario's)")
      ->delimiter(',')
      ->expected(4);
  CLI11_PARSE(app, argc, argv);

  const Scenario scenario = load_scenario(scenario_file);
  const TuningConfig defaults = default_tuning_config();
  const PmaTuningObjective objective(scenario, tuned_gains(defaults.parameters, "bench"));
  if (start.empty()) start = objective.scenario_values();
  const Grid grid = dense_grid(objective, defaults.parameters, g, threads);
  std::cout << fmt::format("scenario {}: dense grid {}^{} = {} episodes ({} diverged) in {:.1f} s: best ISE {:.6e} at",
                           scenario.name, g, defaults.parameters.size(), grid.points, grid.failed, grid.seconds,
                           grid.best);
  for (std::size_t i = 0; i < grid.x.size(); ++i)
    std::cout << fmt::format(" {}={:.4g}", defaults.parameters[i].name, grid.x[i]);
  const double target = grid.best * (1.0 + tolerance);
  std::cout << fmt::format(
      "\ntarget: ISE <= {:.6e} ({:.0f}% above the grid best); start gains ({}); budget {} "
      "evaluations, seeds 1..{}\n\n",
      target, 100 * tolerance, fmt::join(start, ", "), budget, seeds);

  std::cout << "| algorithm | runs reaching the target | evaluations to the target (median, min-max) | within 300 | "
               "best ISE after 300 (median) | best / grid best after 1000 (median) |\n|---|---|---|---|---|---|\n";
  const std::vector<Algorithm> algorithms{Algorithm::multistart_bfo, Algorithm::bfo,        Algorithm::ln_sbplx,
                                          Algorithm::ln_bobyqa,      Algorithm::ln_cobyla,  Algorithm::ln_neldermead,
                                          Algorithm::gn_direct_l,    Algorithm::gn_crs2_lm, Algorithm::g_mlsl_lds};
  for (const Algorithm a : algorithms) {
    std::vector<std::int64_t> reached;
    std::vector<double> at300;
    std::vector<double> final_ratio;
    int within300 = 0;
    for (int seed = 1; seed <= seeds; ++seed) {
      OptimizerOptions o = defaults.options;
      o.algorithm = a;
      o.seed = static_cast<std::uint64_t>(seed);
      o.stop.max_evaluations = budget;
      const OptimizationResult r = optimize(SearchSpace(defaults.parameters), objective.objective(), o, start);
      std::int64_t first = -1;
      double best300 = std::numeric_limits<double>::infinity();
      for (const EvaluationRecord& e : r.history) {
        if (first < 0 && e.best <= target) first = e.id + 1;
        if (e.id < 300) best300 = e.best;
      }
      if (first > 0) reached.push_back(first);
      if (first > 0 && first <= 300) ++within300;
      at300.push_back(best300);
      final_ratio.push_back(r.best_f / grid.best);
    }
    std::sort(reached.begin(), reached.end());
    std::sort(at300.begin(), at300.end());
    std::sort(final_ratio.begin(), final_ratio.end());
    const std::string evals =
        reached.empty() ? "-" : fmt::format("{} ({}-{})", reached[reached.size() / 2], reached.front(), reached.back());
    std::cout << fmt::format("| {} | {}/{} | {} | {}/{} | {:.4e} | {:.3f} |\n", to_string(a), reached.size(), seeds,
                             evals, within300, seeds, at300[at300.size() / 2], final_ratio[final_ratio.size() / 2]);
  }
  return 0;
}
