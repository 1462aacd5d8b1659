// Every solver on bounded analytic functions with a known minimum, plus the properties every run must have:
// reproducible for a seed, inside the bounds at every evaluation, failures recorded with the penalty.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "optimizer/core/optimize.hpp"

namespace pma::optimizer {
namespace {

/// f(x) = sum (x_i - c_i)^2 on [-5, 5]^4, minimum 0 at c (off-centre, so the box centre is no answer).
const std::vector<double> kSphereCentre{1.3, -2.1, 0.4, 3.2};
double shifted_sphere(std::span<const double> x) {
  double f = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) f += (x[i] - kSphereCentre[i]) * (x[i] - kSphereCentre[i]);
  return f;
}
SearchSpace sphere_space() {
  std::vector<Parameter> p;
  for (int i = 0; i < 4; ++i) p.push_back({"x" + std::to_string(i), -5.0, 5.0, false});
  return SearchSpace(p);
}

/// f(x) = sum_{i<3} 100 (x_{i+1} - x_i^2)^2 + (1 - x_i)^2 on [-2, 2]^4: minimum 0 at (1, 1, 1, 1), a curved valley,
/// and a second local minimum near (-0.78, 0.61, 0.38, 0.15) (f ~ 3.7).
double rosenbrock(std::span<const double> x) {
  double f = 0.0;
  for (std::size_t i = 0; i + 1 < x.size(); ++i) {
    f += 100.0 * (x[i + 1] - x[i] * x[i]) * (x[i + 1] - x[i] * x[i]) + (1.0 - x[i]) * (1.0 - x[i]);
  }
  return f;
}
SearchSpace rosenbrock_space() {
  std::vector<Parameter> p;
  for (int i = 0; i < 4; ++i) p.push_back({"x" + std::to_string(i), -2.0, 2.0, false});
  return SearchSpace(p);
}

struct Case {
  Algorithm algorithm;
  std::int64_t sphere_budget;      ///< evaluations allowed on the sphere
  std::int64_t rosenbrock_budget;  ///< and on Rosenbrock
};

// Budgets: about twice what each solver needs to reach the tolerance (measured with seed 1), so that a regression
// shows. Rosenbrock's curved valley is slow for NLopt's Sbplx (it lingers in one subspace, NLopt issue #577: ~40 000
// evaluations to f < 1e-6 here) and for COBYLA's linear models (~29 000); G_MLSL_LDS runs Sbplx as its local solver,
// each search limited to max_evaluations / 10 by default (so on the sphere it needs a budget that lets one converge).
const std::vector<Case> kCases{
    {Algorithm::multistart_bfo, 600, 6000}, {Algorithm::bfo, 400, 11000},        {Algorithm::ln_sbplx, 400, 80000},
    {Algorithm::ln_bobyqa, 100, 500},       {Algorithm::ln_cobyla, 200, 60000},  {Algorithm::ln_neldermead, 300, 1000},
    {Algorithm::gn_direct_l, 1000, 5000},   {Algorithm::gn_crs2_lm, 3000, 6000}, {Algorithm::g_mlsl_lds, 3000, 80000},
};

OptimizerOptions options_for(Algorithm a, std::int64_t budget, std::uint64_t seed = 1) {
  OptimizerOptions o;
  o.algorithm = a;
  o.seed = seed;
  o.stop.max_evaluations = budget;
  o.stop.x_rel_tol = 1e-7;
  return o;
}

class EveryAlgorithm : public ::testing::TestWithParam<Case> {};

std::string name_of(const ::testing::TestParamInfo<Case>& info) { return std::string(to_string(info.param.algorithm)); }

TEST_P(EveryAlgorithm, FindsTheShiftedSphereMinimum) {
  const Case c = GetParam();
  const SearchSpace space = sphere_space();
  const OptimizationResult r = optimize(space, shifted_sphere, options_for(c.algorithm, c.sphere_budget));
  EXPECT_LE(r.evaluations, c.sphere_budget);
  EXPECT_LT(r.best_f, 1e-6) << "after " << r.evaluations << " evaluations";
  for (std::size_t i = 0; i < 4; ++i) EXPECT_NEAR(r.best_x[i], kSphereCentre[i], 1e-3) << "x" << i;
}

TEST_P(EveryAlgorithm, FindsTheRosenbrockMinimum) {
  const Case c = GetParam();
  const SearchSpace space = rosenbrock_space();
  OptimizerOptions o = options_for(c.algorithm, c.rosenbrock_budget);
  o.nlopt.local_max_evaluations = 60000;  // G_MLSL_LDS: room for one Sbplx search to converge
  const OptimizationResult r = optimize(space, rosenbrock, o);
  EXPECT_LE(r.evaluations, c.rosenbrock_budget);
  EXPECT_LT(r.best_f, 1e-6) << "after " << r.evaluations << " evaluations";
  for (std::size_t i = 0; i < 4; ++i) EXPECT_NEAR(r.best_x[i], 1.0, 1e-2) << "x" << i;
}

TEST_P(EveryAlgorithm, NeverEvaluatesOutsideTheBounds) {
  const Case c = GetParam();
  // The minimum lies outside the box, in a corner, so the solvers push against the bounds all the time.
  const SearchSpace space(
      {{"a", -1.0, 1.0, false}, {"b", 0.5, 2.0, false}, {"c", 1e-3, 1e3, true}, {"d", 2.0, 3.0, false}});
  std::int64_t outside = 0;
  const Objective f = [&](std::span<const double> x) {
    if (!space.contains(x)) ++outside;
    return (x[0] - 3.0) * (x[0] - 3.0) + (x[1] + 1.0) * (x[1] + 1.0) + std::pow(std::log10(x[2]) - 5.0, 2) - x[3];
  };
  const OptimizationResult r = optimize(space, f, options_for(c.algorithm, 400));
  EXPECT_EQ(outside, 0);
  for (const EvaluationRecord& e : r.history) ASSERT_TRUE(space.contains(e.x)) << "evaluation " << e.id;
  // And the corner is found: a = 1, b = 0.5, c = 1e3, d = 3.
  EXPECT_NEAR(r.best_x[0], 1.0, 1e-2);
  EXPECT_NEAR(r.best_x[1], 0.5, 1e-2);
  EXPECT_NEAR(std::log10(r.best_x[2]), 3.0, 1e-2);
  EXPECT_NEAR(r.best_x[3], 3.0, 1e-2);
}

TEST_P(EveryAlgorithm, SameSeedSameHistory) {
  const Case c = GetParam();
  const SearchSpace space = rosenbrock_space();
  const OptimizationResult a = optimize(space, rosenbrock, options_for(c.algorithm, 300, 42));
  const OptimizationResult b = optimize(space, rosenbrock, options_for(c.algorithm, 300, 42));
  ASSERT_EQ(a.history.size(), b.history.size());
  for (std::size_t i = 0; i < a.history.size(); ++i) ASSERT_EQ(a.history[i], b.history[i]) << "evaluation " << i;
  EXPECT_EQ(a.best_x, b.best_x);
}

TEST_P(EveryAlgorithm, BatchObjectiveGivesTheSameHistoryAndNumbersEveryRequest) {
  // A pool answers out of order; the evaluator records in id order, so the run is the one of the plain objective.
  const Case c = GetParam();
  const SearchSpace space = rosenbrock_space();
  const OptimizationResult plain = optimize(space, rosenbrock, options_for(c.algorithm, 250, 7));
  std::int64_t next_id = 0;
  std::size_t largest_batch = 0;
  const BatchObjective batch = [&](std::int64_t first_id, const std::vector<std::vector<double>>& xs) {
    EXPECT_EQ(first_id, next_id);  // ids are consecutive, never reused
    next_id += static_cast<std::int64_t>(xs.size());
    largest_batch = std::max(largest_batch, xs.size());
    std::vector<double> values(xs.size());
    for (std::size_t i = xs.size(); i-- > 0;) values[i] = rosenbrock(xs[i]);  // answered last first
    return values;
  };
  const OptimizationResult batched = optimize(space, batch, options_for(c.algorithm, 250, 7));
  ASSERT_EQ(plain.history.size(), batched.history.size());
  for (std::size_t i = 0; i < plain.history.size(); ++i) ASSERT_EQ(plain.history[i], batched.history[i]) << i;
  EXPECT_EQ(next_id, static_cast<std::int64_t>(batched.history.size()));
  // The multistart's exploration (start + Latin hypercube of 6n points) goes out as one batch.
  if (c.algorithm == Algorithm::multistart_bfo) {
    EXPECT_EQ(largest_batch, 24u);
  }
}

TEST_P(EveryAlgorithm, RecordsFailuresWithThePenalty) {
  const Case c = GetParam();
  const SearchSpace space = sphere_space();
  // NaN on one half-space, +inf on a slab: the failures must come back as the penalty, marked failed.
  const Objective f = [](std::span<const double> x) {
    if (x[0] > 3.0) return std::numeric_limits<double>::quiet_NaN();
    if (x[1] < -4.0) return std::numeric_limits<double>::infinity();
    return shifted_sphere(x);
  };
  OptimizerOptions o = options_for(c.algorithm, 400);
  o.failure_penalty = 1234.5;
  const OptimizationResult r = optimize(space, f, o);
  std::int64_t failed = 0;
  for (const EvaluationRecord& e : r.history) {
    EXPECT_TRUE(std::isfinite(e.f));
    EXPECT_TRUE(std::isfinite(e.best));
    const bool should_fail = e.x[0] > 3.0 || e.x[1] < -4.0;
    EXPECT_EQ(e.failed, should_fail) << "evaluation " << e.id;
    if (e.failed) {
      EXPECT_EQ(e.f, 1234.5);
      ++failed;
    }
  }
  EXPECT_EQ(r.failures, failed);
  EXPECT_FALSE(r.best_failed);
  EXPECT_LT(r.best_f, 1234.5);
}

INSTANTIATE_TEST_SUITE_P(Solvers, EveryAlgorithm, ::testing::ValuesIn(kCases), name_of);

TEST(History, BestIsTheRunningMinimumAndIdsCount) {
  const OptimizationResult r = optimize(rosenbrock_space(), rosenbrock, options_for(Algorithm::multistart_bfo, 500));
  ASSERT_EQ(r.history.size(), 500u);
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < r.history.size(); ++i) {
    EXPECT_EQ(r.history[i].id, static_cast<std::int64_t>(i));
    best = std::min(best, r.history[i].f);
    EXPECT_EQ(r.history[i].best, best);
  }
  EXPECT_EQ(r.best_f, best);
  EXPECT_EQ(r.stop_reason, StopReason::max_evaluations);
}

TEST(History, AllFailedRunReportsTheFailure) {
  const Objective nan = [](std::span<const double>) { return std::numeric_limits<double>::quiet_NaN(); };
  const OptimizationResult r = optimize(sphere_space(), nan, options_for(Algorithm::bfo, 50));
  EXPECT_TRUE(r.best_failed);
  EXPECT_EQ(r.failures, r.evaluations);
  EXPECT_EQ(r.best_f, kDefaultFailurePenalty);
}

TEST(Stop, MaxTimeEndsTheRun) {
  OptimizerOptions o = options_for(Algorithm::multistart_bfo, 1'000'000'000);
  o.stop.max_time_s = 0.2;
  const Objective slow = [](std::span<const double> x) {
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
    return rosenbrock(x);
  };
  const OptimizationResult r = optimize(rosenbrock_space(), slow, o);
  EXPECT_EQ(r.stop_reason, StopReason::max_time);
  EXPECT_GE(r.wall_time_s, 0.2);
  EXPECT_LT(r.wall_time_s, 1.0);
  EXPECT_LT(r.evaluations, 250);
}

TEST(Stop, ToleranceEndsALocalSearch) {
  OptimizerOptions o = options_for(Algorithm::bfo, 100000);
  o.stop.x_rel_tol = 1e-3;
  const OptimizationResult r = optimize(sphere_space(), shifted_sphere, o);
  EXPECT_EQ(r.stop_reason, StopReason::converged);
  EXPECT_LT(r.evaluations, 2000);
  EXPECT_LT(r.best_f, 1e-3);
}

TEST(Stop, MaxEvaluationsIsExact) {
  for (const Algorithm a : all_algorithms()) {
    const OptimizationResult r = optimize(rosenbrock_space(), rosenbrock, options_for(a, 77));
    EXPECT_EQ(r.evaluations, 77) << to_string(a);
    EXPECT_EQ(r.stop_reason, StopReason::max_evaluations) << to_string(a);
  }
}

TEST(StartPoint, LocalSolversStartThere) {
  // Started at the minimum, a local solver's first evaluation is the start itself.
  for (const Algorithm a : {Algorithm::bfo, Algorithm::ln_sbplx, Algorithm::ln_bobyqa, Algorithm::ln_cobyla,
                            Algorithm::ln_neldermead, Algorithm::multistart_bfo}) {
    const OptimizationResult r =
        optimize(sphere_space(), shifted_sphere, options_for(a, 50), std::vector<double>(kSphereCentre));
    ASSERT_FALSE(r.history.empty());
    EXPECT_NEAR(shifted_sphere(r.history.front().x), 0.0, 1e-20) << to_string(a);
    EXPECT_EQ(r.best_f, r.history.front().f) << to_string(a);
  }
}

TEST(Options, UnknownAlgorithmNamesTheKnownOnes) {
  try {
    (void)parse_algorithm("LN_FOO");
    FAIL() << "expected an exception";
  } catch (const std::invalid_argument& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("unknown algorithm 'LN_FOO'"), std::string::npos) << m;
    EXPECT_NE(m.find("multistart_bfo"), std::string::npos) << m;
    EXPECT_NE(m.find("G_MLSL_LDS"), std::string::npos) << m;
  }
  EXPECT_EQ(parse_algorithm("ln_sbplx"), Algorithm::ln_sbplx);
  EXPECT_EQ(parse_algorithm("MULTISTART_BFO"), Algorithm::multistart_bfo);
  for (const Algorithm a : all_algorithms()) EXPECT_EQ(parse_algorithm(to_string(a)), a);
}

TEST(Options, InvalidOptionsThrowNamingTheField) {
  const auto message = [](const OptimizerOptions& o) {
    try {
      (void)optimize(sphere_space(), shifted_sphere, o);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no exception");
  };
  OptimizerOptions o;
  o.stop.max_evaluations = 0;
  EXPECT_NE(message(o).find("max_evaluations"), std::string::npos) << message(o);
  o = {};
  o.stop.x_rel_tol = 0.0;
  EXPECT_NE(message(o).find("x_rel_tol"), std::string::npos) << message(o);
  o = {};
  o.stop.max_time_s = -1.0;
  EXPECT_NE(message(o).find("max_time"), std::string::npos) << message(o);
  o = {};
  o.failure_penalty = std::numeric_limits<double>::infinity();
  EXPECT_NE(message(o).find("failure_penalty"), std::string::npos) << message(o);
  o = {};
  o.bfo.shrink = 1.5;
  EXPECT_NE(message(o).find("shrink"), std::string::npos) << message(o);
  o = {};
  o.multistart.starts = 0;
  EXPECT_NE(message(o).find("starts"), std::string::npos) << message(o);
  o = {};
  o.nlopt.local_algorithm = Algorithm::gn_direct_l;
  EXPECT_NE(message(o).find("local_algorithm"), std::string::npos) << message(o);
}

TEST(Options, MlslUsesTheConfiguredLocalSolver) {
  for (const Algorithm local : {Algorithm::ln_bobyqa, Algorithm::ln_neldermead}) {
    OptimizerOptions o = options_for(Algorithm::g_mlsl_lds, 4000);
    o.nlopt.local_algorithm = local;
    const OptimizationResult r = optimize(sphere_space(), shifted_sphere, o);
    EXPECT_LT(r.best_f, 1e-6) << to_string(local);
  }
}

TEST(Options, StartPointOfTheWrongSizeThrows) {
  EXPECT_THROW((void)optimize(sphere_space(), shifted_sphere, {}, std::vector<double>{1.0, 2.0}),
               std::invalid_argument);
}

TEST(Options, ExceptionsFromTheObjectivePropagate) {
  const Objective throws = [](std::span<const double>) -> double { throw std::runtime_error("model exploded"); };
  for (const Algorithm a : {Algorithm::multistart_bfo, Algorithm::ln_sbplx, Algorithm::g_mlsl_lds}) {
    try {
      (void)optimize(sphere_space(), throws, options_for(a, 100));
      FAIL() << "expected an exception from " << to_string(a);
    } catch (const std::runtime_error& e) {
      EXPECT_STREQ(e.what(), "model exploded") << to_string(a);
    }
  }
}

}  // namespace
}  // namespace pma::optimizer
