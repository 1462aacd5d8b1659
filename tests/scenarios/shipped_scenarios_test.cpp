// Regression and outcome tests for every shipped scenario (docs/math.md §7): each scenario's ISE is pinned, and
// each experiment shows what the paper's figure shows.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <map>

#include "episode/episode.hpp"
#include "scenario/scenario.hpp"

namespace pma {
namespace {

const std::filesystem::path kScenarios = std::filesystem::path(PMA_SOURCE_DIR) / "scenarios";

EpisodeResult run(const Scenario& s) {
  DsPlant plant = make_plant(s);
  auto controller = make_controller(s);
  EpisodeOptions o;
  o.divergence_bound = s.plant.divergence_bound;
  return run_episode(plant, *controller, s.reference_samples, *s.schedule, s.target, o);
}

EpisodeResult run_open_loop(Scenario s) {
  s.controller = OpenLoopParams{};
  return run(s);
}

Scenario load(const std::string& name) { return load_scenario(kScenarios / (name + ".yaml")); }

// Pinned on Debian 12 x86_64 (GCC 12, glibc 2.36). Relative tolerance 1e-9: the runs are deterministic, and only a
// different libm exp/log could move the last bits; anything larger is a change of behaviour.
const std::map<std::string, double> kPinnedIse{
    {"01_open_loop", 0.7247391323523705},
    {"02_clf", 0.2058222564206432},
    {"03_pma_reference_1", 0.0003102805813559757},
    {"04_pma_reference_2", 0.0003936269873033603},
    {"05_pma_tuned_reference_1", 3.031939858597309e-05},
    {"05_pma_tuned_reference_2", 3.9185098327505194e-05},
    {"06_disturbance_linear", 0.0003259936712159072},
    {"07_disturbance_log", 0.0015830011503344375},
};

TEST(ShippedScenarios, EveryScenarioIsPinnedAndReproducesItsIse) {
  std::size_t seen = 0;
  for (const auto& entry : std::filesystem::directory_iterator(kScenarios)) {
    if (entry.path().extension() != ".yaml") continue;
    ++seen;
    const Scenario s = load_scenario(entry.path());
    const auto pinned = kPinnedIse.find(s.name);
    ASSERT_NE(pinned, kPinnedIse.end()) << s.name << " has no pinned ISE";
    const EpisodeResult r = run(s);
    EXPECT_FALSE(r.diverged) << s.name;
    EXPECT_NEAR(r.metrics.ise, pinned->second, 1e-9 * pinned->second) << s.name;
  }
  EXPECT_EQ(seen, kPinnedIse.size());
}

TEST(ShippedScenarios, OpenLoopEndsAwayFromTarget) {
  const Scenario s = load("01_open_loop");
  const EpisodeResult r = run(s);
  // converges to xi_a = (0.6, 0.2): |xi_a - xi_f| = 0.566
  EXPECT_GT(r.metrics.final_error, 0.5);
  EXPECT_NEAR(r.metrics.ise, 0.725, 5e-4);  // docs/math.md §2 sanity figure
}

TEST(ShippedScenarios, ClfDecreasesVEveryStepAndEndsTenTimesCloserThanOpenLoop) {
  const Scenario s = load("02_clf");
  const EpisodeResult r = run(s);
  const Eigen::MatrixXd& xi = r.trajectory.xi;
  double v_prev = INFINITY;
  for (Eigen::Index k = 0; k < xi.cols(); ++k) {
    const Eigen::VectorXd e = xi.col(k) - s.target;
    const double v = e.dot(std::get<ClfParams>(s.controller).p * e);
    ASSERT_LT(v, v_prev) << "V did not decrease at step " << k;
    v_prev = v;
  }
  const double open_loop_final = run_open_loop(s).metrics.final_error;
  EXPECT_LE(r.metrics.final_error * 10.0, open_loop_final);
}

TEST(ShippedScenarios, PmaIseIsTenTimesBelowOpenLoopOnBothReferences) {
  for (const std::string name :
       {"03_pma_reference_1", "04_pma_reference_2", "05_pma_tuned_reference_1", "05_pma_tuned_reference_2"}) {
    const Scenario s = load(name);
    const double pma_ise = run(s).metrics.ise;
    const double open_ise = run_open_loop(s).metrics.ise;
    EXPECT_LE(pma_ise * 10.0, open_ise) << name;
  }
  EXPECT_EQ(reference_type(load("03_pma_reference_1").reference), "exact_ds");
  EXPECT_EQ(reference_type(load("04_pma_reference_2").reference), "minimum_jerk");
}

TEST(ShippedScenarios, TunedGainsBeatTheHandGains) {
  EXPECT_LT(run(load("05_pma_tuned_reference_1")).metrics.ise * 5.0, run(load("03_pma_reference_1")).metrics.ise);
  EXPECT_LT(run(load("05_pma_tuned_reference_2")).metrics.ise * 5.0, run(load("04_pma_reference_2")).metrics.ise);
}

TEST(ShippedScenarios, DisturbanceIsRejectedAfterTheWindow) {
  for (const std::string name : {"06_disturbance_linear", "07_disturbance_log"}) {
    const Scenario s = load(name);
    const EpisodeResult r = run(s);
    ASSERT_FALSE(r.diverged) << name;
    EXPECT_TRUE(r.trajectory.xi.allFinite() && r.trajectory.u.allFinite()) << name;
    // the window (1.74, 1.81) is k = 175..180 for h = 0.01
    const auto& window = s.schedule->events().at(0).window;
    EXPECT_EQ(window.first, 175);
    EXPECT_EQ(window.last, 180);
    EXPECT_NE(r.trajectory.d(0, 175), 0.0);
    const auto k_beta = static_cast<Eigen::Index>(std::llround(1.81 / s.h));
    const Eigen::Index k_final = r.trajectory.samples() - 1;
    const double error_at_beta = (r.trajectory.xi.col(k_beta) - r.trajectory.reference.col(k_beta)).norm();
    const double error_at_final = (r.trajectory.xi.col(k_final) - r.trajectory.reference.col(k_final)).norm();
    EXPECT_LT(error_at_final, error_at_beta) << name;
    // the disturbed run deviates from the undisturbed one, so the disturbance really acted
    Scenario clean = s;
    clean.schedule = std::make_shared<DisturbanceSchedule>(s.dim(), s.h);
    EXPECT_GT(r.metrics.ise, run(clean).metrics.ise) << name;
  }
}

}  // namespace
}  // namespace pma
