// The PMA tuning objective and the default strategy on the shipped scenario (docs/math.md §6).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>

#include "optimizer/core/optimize.hpp"
#include "optimizer/tuning/pma_objective.hpp"
#include "optimizer/tuning/tuning_config.hpp"
#include "scenario/scenario.hpp"

namespace pma::optimizer {
namespace {

const std::vector<PmaGain> kAllGains{PmaGain::kp, PmaGain::ki, PmaGain::k_alpha, PmaGain::k_beta};

Scenario reference_1() { return load_scenario("scenarios/03_pma_reference_1.yaml"); }

TEST(PmaObjective, IseOfTheScenarioGainsIsTheSimulatedOne) {
  const PmaTuningObjective objective(reference_1(), kAllGains);
  EXPECT_EQ(objective.scenario_values(), (std::vector<double>{1.0, 20.0, 100.0, 0.1}));
  // docs/math.md §2: the sanity gains give ISE about 3.1e-4.
  EXPECT_NEAR(objective.ise(objective.scenario_values()), 3.1028e-4, 1e-7);
}

TEST(PmaObjective, UntunedGainsKeepTheScenarioValues) {
  const PmaTuningObjective objective(reference_1(), {PmaGain::k_alpha});
  EXPECT_EQ(objective.scenario_values(), std::vector<double>{100.0});
  const Scenario s = objective.with_gains(std::vector<double>{285.0});
  ASSERT_EQ(std::get<PmaParams>(s.controller).gains.size(), 1u);
  EXPECT_EQ(std::get<PmaParams>(s.controller).gains[0], (PmaGains{1.0, 20.0, 285.0, 0.1}));
  EXPECT_THROW((void)objective.ise(std::vector<double>{1.0, 2.0}), std::invalid_argument);
}

TEST(PmaObjective, PerAxisGainsAreTunedOnEveryAxis) {
  Scenario s = reference_1();
  std::get<PmaParams>(s.controller).gains = {PmaGains{1.0, 20.0, 100.0, 0.1}, PmaGains{2.0, 30.0, 50.0, 0.2}};
  const PmaTuningObjective objective(s, {PmaGain::kp});
  const Scenario tuned = objective.with_gains(std::vector<double>{5.0});
  EXPECT_EQ(std::get<PmaParams>(tuned.controller).gains[0], (PmaGains{5.0, 20.0, 100.0, 0.1}));
  EXPECT_EQ(std::get<PmaParams>(tuned.controller).gains[1], (PmaGains{5.0, 30.0, 50.0, 0.2}));
}

TEST(PmaObjective, DivergingEpisodeIsAFailureWithThePenalty) {
  const PmaTuningObjective objective(reference_1(), kAllGains);
  // Far above the stability edge (kp ki ~ 1e5 with k_alpha 1e4): the state leaves every bound.
  const std::vector<double> wild{100.0, 2000.0, 1e4, 1e-3};
  EXPECT_TRUE(objective.run(wild).diverged);
  EXPECT_EQ(objective.ise(wild), std::numeric_limits<double>::infinity());

  const SearchSpace space({{"kp", 50.0, 100.0, true},
                           {"ki", 1000.0, 2000.0, true},
                           {"k_alpha", 5e3, 1e4, true},
                           {"k_beta", 1e-3, 2e-3, true}});
  OptimizerOptions o;
  o.stop.max_evaluations = 20;
  const OptimizationResult r = optimize(space, objective.objective(), o);
  ASSERT_EQ(r.evaluations, 20);
  EXPECT_EQ(r.failures, 20);
  EXPECT_TRUE(r.best_failed);
  for (const EvaluationRecord& e : r.history) {
    EXPECT_TRUE(e.failed);
    EXPECT_EQ(e.f, kDefaultFailurePenalty);
  }
}

TEST(PmaObjective, RejectsAScenarioWithoutThePma) {
  try {
    PmaTuningObjective objective(load_scenario("scenarios/02_clf.yaml"), kAllGains);
    FAIL() << "expected an exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("expected controller.type pma"), std::string::npos) << e.what();
  }
  EXPECT_THROW(PmaTuningObjective(reference_1(), {}), std::invalid_argument);
  EXPECT_THROW(PmaTuningObjective(reference_1(), {PmaGain::kp, PmaGain::kp}), std::invalid_argument);
}

/// The acceptance test: the default strategy over all four gains, log-scaled bounds, at most 300
/// evaluations, the scenario's gains as the start point (as `pma optimize` does), beats the hand gains' ISE
/// (3.1028e-4) by at least 10x. The best ISE in these bounds' good basin is 3.0319e-5 (a 10.23x improvement; a
/// 100 000-evaluation multistart finds nothing lower outside a razor-thin ridge at the stability edge), so 10x means
/// "within 2.3% of it". Measured with this code: seeds 1-100 all pass, seeds 101-200 95 of 100 (the misses end in
/// the valley's flat far end, k_alpha ~ 1e3-1e4, ISE ~3.2e-5); the default seed 1 reaches 3.0321e-5.
TuningConfig acceptance_config(std::uint64_t seed) {
  TuningConfig c = default_tuning_config();
  c.options.stop.max_evaluations = 300;
  c.options.seed = seed;
  return c;
}

OptimizationResult tune_reference_1(const PmaTuningObjective& objective, std::uint64_t seed) {
  const TuningConfig c = acceptance_config(seed);
  return optimize(SearchSpace(c.parameters), objective.objective(), c.options, objective.scenario_values());
}

TEST(PmaTuning, DefaultStrategyBeatsTheHandGainsTenfold) {
  const PmaTuningObjective objective(reference_1(), kAllGains);
  const double hand = objective.ise(objective.scenario_values());
  const OptimizationResult r = tune_reference_1(objective, 1);
  EXPECT_EQ(r.algorithm, Algorithm::multistart_bfo);
  EXPECT_LE(r.evaluations, 300);
  EXPECT_FALSE(r.best_failed);
  EXPECT_LE(r.best_f, hand / 10.0) << "improvement only " << hand / r.best_f << "x";
  // The margin: seed 1 lands at the basin's floor, not just under the line.
  EXPECT_LE(r.best_f, 3.04e-5);
  // best_x is what the objective says it is.
  EXPECT_EQ(objective.ise(r.best_x), r.best_f);
}

TEST(PmaTuning, DefaultStrategyIsRobustAcrossSeeds) {
  const PmaTuningObjective objective(reference_1(), kAllGains);
  const double hand = objective.ise(objective.scenario_values());
  int passed = 0;
  const int seeds = 40;
  for (int seed = 1; seed <= seeds; ++seed) {
    const OptimizationResult r = tune_reference_1(objective, static_cast<std::uint64_t>(seed));
    if (r.best_f <= hand / 10.0) ++passed;
  }
  // Measured: 40 of 40; a strategy that stalls in the valley's far end a tenth of the time fails this.
  EXPECT_GE(passed, 37) << passed << " of " << seeds << " seeds beat the hand gains 10x";
}

TEST(PmaTuning, OneStartedLocalSearchIsNotEnoughFromOnes) {
  // Why the default is global (the measurement): from gains (1, 1, 1, 1) a single local search stalls on
  // the plateau k_alpha ~ 1 far above the optimum, while the multistart does not care where it starts.
  const PmaTuningObjective objective(reference_1(), kAllGains);
  TuningConfig c = acceptance_config(1);
  const std::vector<double> ones(4, 1.0);
  c.options.algorithm = Algorithm::ln_sbplx;
  const OptimizationResult local = optimize(SearchSpace(c.parameters), objective.objective(), c.options, ones);
  c.options.algorithm = Algorithm::multistart_bfo;
  const OptimizationResult global = optimize(SearchSpace(c.parameters), objective.objective(), c.options, ones);
  EXPECT_GT(local.best_f, 100.0 * global.best_f);
  EXPECT_LE(global.best_f, 3.1028e-5);
}

TEST(PmaTuning, SameSeedSameHistory) {
  const PmaTuningObjective objective(reference_1(), kAllGains);
  const OptimizationResult a = tune_reference_1(objective, 9);
  const OptimizationResult b = tune_reference_1(objective, 9);
  ASSERT_EQ(a.history.size(), b.history.size());
  for (std::size_t i = 0; i < a.history.size(); ++i) ASSERT_EQ(a.history[i], b.history[i]) << i;
}

}  // namespace
}  // namespace pma::optimizer
