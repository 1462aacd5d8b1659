#include "sim/episode.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>

#include "controller/open_loop.hpp"
#include "controller/pma.hpp"
#include "plant/linear_ds.hpp"
#include "reference/reference.hpp"

namespace pma {
namespace {

struct Sanity {
  std::shared_ptr<const LinearDs> model =
      std::make_shared<const LinearDs>(-2.0 * Eigen::MatrixXd::Identity(2, 2), Eigen::Vector2d(0.6, 0.2));
  Eigen::Vector2d target{1.0, 0.6};
  DsPlant plant{model, 0.01, 1.0, Eigen::Vector2d::Zero()};
  Eigen::MatrixXd reference =
      exact_ds_reference(LinearDs(-2.0 * Eigen::MatrixXd::Identity(2, 2), target), Eigen::Vector2d::Zero(), 0.01, 300);
  DisturbanceSchedule none{2, 0.01};
};

TEST(Episode, OpenLoopMatchesTheSpecSanityFigure) {
  Sanity s;
  OpenLoopController c(2);
  const EpisodeResult r = run_episode(s.plant, c, s.reference, s.none, s.target);
  EXPECT_NEAR(r.metrics.ise, 0.725, 5e-4);  // SPEC section 2: open-loop ISE 0.725
  EXPECT_EQ(r.metrics.samples, 301);
  EXPECT_EQ(r.trajectory.samples(), 301);
  EXPECT_FALSE(r.diverged);
  // converges to xi_a, so it ends |xi_a - xi_f| = 0.4 sqrt(2) away
  EXPECT_NEAR(r.metrics.final_error, 0.4 * std::sqrt(2.0), 5e-3);
}

TEST(Episode, PmaMatchesTheSpecSanityFigure) {
  Sanity s;
  PmaParams p;
  p.gains = {PmaGains{1.0, 20.0, 100.0, 0.1}};
  PmaController c(2, p);
  const EpisodeResult r = run_episode(s.plant, c, s.reference, s.none, s.target);
  EXPECT_NEAR(r.metrics.ise, 3.1e-4, 0.05e-4);  // SPEC section 2: about 3.1e-4
}

TEST(Episode, RecordsInTheDocumentedOrder) {
  Sanity s;
  PmaParams p;
  PmaController c(2, p);
  const EpisodeResult r = run_episode(s.plant, c, s.reference, s.none, s.target);
  // Replaying the recorded u through a fresh plant reproduces the recorded states bit for bit.
  DsPlant replay(s.model, 0.01, 1.0, Eigen::Vector2d::Zero());
  for (Eigen::Index k = 0; k < 300; ++k) {
    ASSERT_EQ(Eigen::Vector2d(replay.state()[0], replay.state()[1]), r.trajectory.xi.col(k)) << k;
    replay.step({r.trajectory.u.col(k).data(), 2}, {r.trajectory.d.col(k).data(), 2});
  }
  EXPECT_EQ(r.trajectory.u.col(300), Eigen::Vector2d::Zero());  // u_N is never applied
  // metrics.ise equals h sum |xi - xi*|^2 over the recorded samples
  EXPECT_NEAR(r.metrics.ise, 0.01 * (r.trajectory.xi - r.trajectory.reference).squaredNorm(), 1e-15);
}

TEST(Episode, DisturbanceIsAppliedAtItsSteps) {
  Sanity s;
  DisturbanceSchedule d(2, 0.01);
  d.add(DisturbanceEvent{step_window(1.74, 1.81, 0.01, WindowMode::strict), LinearProfile{}, {1}});
  OpenLoopController c(2);
  const EpisodeResult r = run_episode(s.plant, c, s.reference, d, s.target);
  EXPECT_EQ(r.trajectory.d(1, 174), 0.0);
  EXPECT_DOUBLE_EQ(r.trajectory.d(1, 175), 0.1);
  EXPECT_DOUBLE_EQ(r.trajectory.d(1, 180), 0.6);
  EXPECT_EQ(r.trajectory.d(1, 181), 0.0);
  EXPECT_EQ(r.trajectory.d.row(0).norm(), 0.0);
}

TEST(Episode, DivergenceStopsTheRunWithFiniteMetrics) {
  Sanity s;
  PmaParams p;
  p.gains = {PmaGains{50.0, 2000.0, 1000.0, 0.0}};
  PmaController c(2, p);
  EpisodeOptions o;
  o.divergence_bound = 10.0;
  const EpisodeResult r = run_episode(s.plant, c, s.reference, s.none, s.target, o);
  ASSERT_TRUE(r.diverged);
  ASSERT_TRUE(r.diverged_at.has_value());
  EXPECT_EQ(r.trajectory.samples(), *r.diverged_at);
  EXPECT_TRUE(std::isfinite(r.metrics.ise));
  EXPECT_TRUE(r.trajectory.xi.allFinite());
}

TEST(Episode, MetricsOnlyModeGivesTheSameNumbers) {
  Sanity s;
  PmaController c(2, PmaParams{});
  const EpisodeResult full = run_episode(s.plant, c, s.reference, s.none, s.target);
  const EpisodeResult lean = run_episode(s.plant, c, s.reference, s.none, s.target, EpisodeOptions{1e6, false});
  EXPECT_EQ(full.metrics.ise, lean.metrics.ise);
  EXPECT_EQ(lean.trajectory.samples(), 0);
}

TEST(Episode, RejectsDimensionMismatch) {
  Sanity s;
  OpenLoopController c(3);
  EXPECT_THROW(run_episode(s.plant, c, s.reference, s.none, s.target), std::invalid_argument);
}

}  // namespace
}  // namespace pma
