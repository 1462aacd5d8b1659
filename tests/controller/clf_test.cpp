#include "controller/core/clf.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <memory>
#include <stdexcept>

#include "plant/core/ds_plant.hpp"
#include "plant/core/linear_ds.hpp"

namespace pma {
namespace {

std::shared_ptr<const LinearDs> sanity_model() {
  return std::make_shared<const LinearDs>(-2.0 * Eigen::MatrixXd::Identity(2, 2), Eigen::Vector2d(0.6, 0.2));
}

ClfParams defaults() {
  ClfParams p;
  p.target = Eigen::Vector2d(1.0, 0.6);
  return p;
}

TEST(Clf, FirstStepAtTheWrongAttractorByHand) {
  ClfController c(sanity_model(), defaults());
  std::array<double, 2> u{};
  c.update(0, std::array{0.0, 0.0}, std::array{0.6, 0.2}, u);
  // f_hat = 0, e = (-0.4, -0.4), grad V = (-0.8, -0.8), |grad V|^2 = 1.28, Vdot = 0,
  // rho = (1 - e^{-0.1*0.32}) sqrt(1.28) = 0.03563073499926611, u = rho/1.28 * (0.8, 0.8)
  EXPECT_NEAR(u[0], 0.02226920937454132, 1e-15);
  EXPECT_NEAR(u[1], 0.02226920937454132, 1e-15);
}

TEST(Clf, NoCorrectionWhenTheFlowAlreadyDecreasesV) {
  ClfController c(sanity_model(), defaults());
  std::array<double, 2> u{1.0, 1.0};
  // at the origin: Vdot = (-2, -1.2).(1.2, 0.4) = -2.88, rho = 0.2966..: Vdot + rho < 0
  c.update(0, std::array{0.0, 0.0}, std::array{0.0, 0.0}, u);
  EXPECT_EQ(u[0], 0.0);
  EXPECT_EQ(u[1], 0.0);
  c.update(1, std::array{0.0, 0.0}, std::array{1.0, 0.6}, u);  // at the target: nothing to correct
  EXPECT_EQ(u[0], 0.0);
}

double run_clf(ClfParams params, double h, bool* decreasing) {
  auto model = sanity_model();
  params.h = h;
  ClfController c(model, params);
  DsPlant plant(model, h, 1.0, Eigen::Vector2d::Zero());
  const auto steps = static_cast<int>(3.0 / h);
  std::array<double, 2> u{};
  const std::array<double, 2> zero{};
  double v_prev = c.lyapunov(plant.state());
  *decreasing = true;
  for (int k = 0; k < steps; ++k) {
    c.update(k, zero, plant.state(), u);
    plant.step(u, zero);
    const double v = c.lyapunov(plant.state());
    *decreasing = *decreasing && v < v_prev;
    v_prev = v;
  }
  return std::sqrt(v_prev);  // P = I: sqrt(V) is the distance to xi_f
}

TEST(Clf, LyapunovStrictlyDecreasesAndReachesTarget) {
  ClfParams p = defaults();
  p.rho0 = 10.0;
  p.kappa0 = 10.0;
  bool decreasing = false;
  const double final_distance = run_clf(p, 0.01, &decreasing);
  EXPECT_TRUE(decreasing);
  // docs/math.md §4 measured 3.4e-3; open loop ends 0.566 away (at xi_a).
  EXPECT_NEAR(final_distance, 3.4e-3, 0.2e-3);
  bool small_h_decreasing = false;
  run_clf(defaults(), 0.001, &small_h_decreasing);
  EXPECT_TRUE(small_h_decreasing);
}

TEST(Clf, DefaultsApproachSlowly) {
  bool decreasing = false;
  EXPECT_NEAR(run_clf(defaults(), 0.01, &decreasing), 0.54, 0.01);  // docs/math.md §4: 0.54
}

TEST(Clf, RescaleKeepsEveryStepDecreasingWithLargeGains) {
  ClfParams p = defaults();
  p.rho0 = 200.0;
  p.kappa0 = 50.0;
  p.rescale = true;
  bool decreasing = false;
  run_clf(p, 0.01, &decreasing);
  EXPECT_TRUE(decreasing);
}

TEST(Clf, RejectsBadParams) {
  ClfParams p = defaults();
  EXPECT_THROW(ClfController(nullptr, p), std::invalid_argument);
  p.target = Eigen::Vector3d::Zero();
  EXPECT_THROW(ClfController(sanity_model(), p), std::invalid_argument);
  p = defaults();
  p.p = Eigen::Matrix2d{{1.0, 2.0}, {2.0, 1.0}};  // symmetric, indefinite
  EXPECT_THROW(ClfController(sanity_model(), p), std::invalid_argument);
  p = defaults();
  p.rho0 = -1.0;
  EXPECT_THROW(ClfController(sanity_model(), p), std::invalid_argument);
}

}  // namespace
}  // namespace pma
