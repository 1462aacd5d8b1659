#include "plant/core/gmr_ds.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

#include "plant/core/demonstration.hpp"
#include "plant/core/linear_ds.hpp"

// Counts every heap allocation of the process while g_count_allocations is set: this test binary interposes malloc
// (glibc), which operator new and Eigen's aligned_malloc both end in, so it sees every kind of allocation.
extern "C" void* __libc_malloc(std::size_t size);  // NOLINT: glibc's own malloc, which this one forwards to
namespace {
std::atomic<bool> g_count_allocations{false};
std::atomic<long> g_allocations{0};
void* volatile g_sink = nullptr;  // keeps the probe allocation below from being optimised away
}  // namespace
extern "C" void* malloc(std::size_t size) noexcept {  // NOLINT: interposition, see above
  if (g_count_allocations.load(std::memory_order_relaxed)) g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_malloc(size);
}

namespace pma {
namespace {

using ::testing::HasSubstr;

/// A 1-component joint mixture in d = 1: mu = (mu_x, mu_dot), S = [[s_x, s_dx], [s_dx, s_dd]].
GaussianMixture one_component_1d(double mu_x, double mu_dot, double s_x, double s_dx, double s_dd) {
  GaussianMixture g;
  g.weights = {1.0};
  g.means = {Eigen::Vector2d(mu_x, mu_dot)};
  g.covariances = {Eigen::Matrix2d{{s_x, s_dx}, {s_dx, s_dd}}};
  return g;
}

std::string invalid_argument_message(const GaussianMixture& g, std::size_t d) {
  try {
    const GmrDs ds(g, d);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "no std::invalid_argument thrown";
}

TEST(GmrDs, OneComponentIsTheConditionalMean1d) {
  const GmrDs ds(one_component_1d(1.0, 2.0, 4.0, 2.0, 3.0), 1);
  EXPECT_EQ(ds.dim(), 1u);
  EXPECT_EQ(ds.components(), 1u);
  const std::array<double, 1> xi{3.0};
  std::array<double, 1> out{};
  ds.evaluate(xi, out);
  // mu_dot + s_dx / s_x (xi - mu_x) = 2 + (2/4)(3 - 1) = 3
  EXPECT_NEAR(out[0], 3.0, 1e-15);
}

TEST(GmrDs, OneComponentIsTheConditionalMean2d) {
  GaussianMixture g;
  g.weights = {1.0};
  g.means = {Eigen::Vector4d(0.5, -0.5, 1.0, -1.0)};
  Eigen::Matrix4d s;
  s << 2.0, 1.0, 1.0, 0.0,  //
      1.0, 2.0, 0.0, 3.0,   //
      1.0, 0.0, 10.0, 0.0,  //
      0.0, 3.0, 0.0, 10.0;
  g.covariances = {s};
  const GmrDs ds(g, 2);
  const std::array<double, 2> xi{1.0, 2.0};
  std::array<double, 2> out{};
  ds.evaluate(xi, out);
  // S_x^-1 = [[2, -1], [-1, 2]] / 3, A = S_dx S_x^-1 = [[1, 0], [0, 3]] S_x^-1 = [[2, -1], [-3, 6]] / 3.
  // xi - mu_x = (0.5, 2.5): A (xi - mu_x) = (1 - 2.5, -1.5 + 15) / 3 = (-0.5, 4.5); plus mu_dot = (0.5, 3.5).
  EXPECT_NEAR(out[0], 0.5, 1e-14);
  EXPECT_NEAR(out[1], 3.5, 1e-14);
}

TEST(GmrDs, TwoComponentsMixingWeightsByHand) {
  GaussianMixture g;
  g.weights = {0.25, 0.75};
  g.means = {Eigen::Vector2d(0.0, 1.0), Eigen::Vector2d(2.0, -1.0)};
  g.covariances = {Eigen::Matrix2d{{1.0, 0.5}, {0.5, 1.0}}, Eigen::Matrix2d{{4.0, 2.0}, {2.0, 4.0}}};
  const GmrDs ds(g, 1);
  const std::array<double, 1> xi{1.0};
  // h_k ~ pi_k N(1; mu_x^k, S_x^k): 0.25 e^{-1/2} / 1 and 0.75 e^{-1/8} / 2 (common 1/sqrt(2 pi) dropped)
  const double p0 = 0.25 * std::exp(-0.5);
  const double p1 = 0.75 * std::exp(-0.125) / 2.0;
  const double h0 = p0 / (p0 + p1);  // = 0.3142...
  std::array<double, 2> h{};
  ds.mixing_weights(xi, h);
  EXPECT_NEAR(h[0], h0, 1e-15);
  EXPECT_NEAR(h[1], 1.0 - h0, 1e-15);
  EXPECT_NEAR(h0, 0.31422, 1e-5);
  // Local regressions: 1 + 0.5 (1 - 0) = 1.5 and -1 + (2/4)(1 - 2) = -1.5.
  std::array<double, 1> out{};
  ds.evaluate(xi, out);
  EXPECT_NEAR(out[0], 1.5 * h0 - 1.5 * (1.0 - h0), 1e-15);
}

TEST(GmrDs, StaysFiniteFarFromEveryComponent) {
  GaussianMixture g;
  g.weights = {0.5, 0.5};
  g.means = {Eigen::Vector2d(0.0, 1.0), Eigen::Vector2d(1.0, -1.0)};
  g.covariances = {Eigen::Matrix2d{{1e-4, 0.0}, {0.0, 1.0}}, Eigen::Matrix2d{{1e-4, 0.0}, {0.0, 1.0}}};
  const GmrDs ds(g, 1);
  // At xi = 1e3 every Gaussian underflows to 0 (exp(-5e9)); with max-subtraction the nearer one gets h = 1.
  const std::array<double, 1> xi{1e3};
  std::array<double, 1> out{};
  ds.evaluate(xi, out);
  EXPECT_EQ(out[0], -1.0);
}

TEST(GmrDs, RejectsMalformedMixtures) {
  const GaussianMixture good = one_component_1d(0.0, 0.0, 1.0, 0.0, 1.0);
  EXPECT_THAT(invalid_argument_message(good, 0), HasSubstr("d must be >= 1"));
  EXPECT_THAT(invalid_argument_message(good, 2), HasSubstr("expected 2d"));
  GaussianMixture g = good;
  g.weights = {0.5};
  EXPECT_THAT(invalid_argument_message(g, 1), HasSubstr("sum to 1"));
  g.weights = {-1.0};
  EXPECT_THAT(invalid_argument_message(g, 1), HasSubstr("weight"));
  g = good;
  g.covariances[0](0, 0) = -1.0;
  EXPECT_THAT(invalid_argument_message(g, 1), HasSubstr("positive definite"));
  g = good;
  g.covariances[0](0, 1) = 0.5;  // not symmetric
  EXPECT_THAT(invalid_argument_message(g, 1), HasSubstr("symmetric"));
  g = good;
  g.means[0][1] = std::nan("");
  EXPECT_THAT(invalid_argument_message(g, 1), HasSubstr("finite"));
  g = good;
  g.means.clear();
  EXPECT_THAT(invalid_argument_message(g, 1), HasSubstr("as many means"));
  EXPECT_THAT(invalid_argument_message(GaussianMixture{}, 1), HasSubstr("components"));
  g = good;
  for (std::size_t k = 0; k < GmrDs::kMaxComponents; ++k) {
    g.weights.push_back(1.0);
    g.means.push_back(g.means[0]);
    g.covariances.push_back(g.covariances[0]);
  }
  for (double& w : g.weights) w = 1.0 / static_cast<double>(g.weights.size());
  EXPECT_THAT(invalid_argument_message(g, 1), HasSubstr("257"));
}

/// The scenario of the required invariant: a non-symmetric Hurwitz A (eigenvalues -2.5 +- 0.87i, so trajectories
/// spiral and each component's data spans 2-D), attractor (0.6, 0.2), 8 starts on a circle of radius 0.5.
struct LinearScenario {
  Eigen::Matrix2d a{{-2.0, 1.0}, {-1.0, -3.0}};
  Eigen::Vector2d attractor{0.6, 0.2};
  LinearDs exact{a, attractor};
  std::vector<Demonstration> demos;

  LinearScenario() {
    std::vector<Eigen::VectorXd> starts;
    for (int s = 0; s < 8; ++s) {
      const double angle = 2.0 * std::numbers::pi * s / 8.0 + 0.3;
      starts.emplace_back(attractor + 0.5 * Eigen::Vector2d(std::cos(angle), std::sin(angle)));
    }
    demos = rollout_demonstrations(exact, starts, 0.01, 300);
  }
};

/// |f_gmr(x) - f(x)| / |f(x)|, or -1 where |f(x)| <= 1e-3 (relative error meaningless at the attractor).
double relative_error(const GmrDs& gmr, const LinearDs& exact, const Eigen::Vector2d& x) {
  Eigen::Vector2d f;
  Eigen::Vector2d f_hat;
  exact.evaluate({x.data(), 2}, {f.data(), 2});
  gmr.evaluate({x.data(), 2}, {f_hat.data(), 2});
  if (f.norm() <= 1e-3) return -1.0;
  return (f_hat - f).norm() / f.norm();
}

TEST(GmrDs, RecoversLinearDsFromItsOwnDemonstrations) {
  const LinearScenario sc;
  GmmFitOptions options;
  options.components = 7;
  const GmrDs gmr = GmrDs::fit(sc.demos, options);
  ASSERT_EQ(gmr.dim(), 2u);
  EXPECT_EQ(gmr.components(), 7u);
  // Noiseless data of xi_dot = A xi + b: every component's weighted moments satisfy S_dx = A S_x and
  // mu_dot = A mu_x + b, so every local regression is exactly (A, b) and so is their convex combination.
  double worst = 0.0;
  int checked = 0;
  for (std::size_t s = 0; s < sc.demos.size(); ++s) {
    const Demonstration& demo = sc.demos[s];
    const Demonstration& next = sc.demos[(s + 1) % sc.demos.size()];
    for (Eigen::Index j = 0; j < demo.pos.cols(); ++j) {
      const Eigen::Vector2d sample = demo.pos.col(j);
      const Eigen::Vector2d midpoint = 0.5 * (demo.pos.col(j) + next.pos.col(j));
      for (const Eigen::Vector2d& x : {sample, midpoint}) {
        const double e = relative_error(gmr, sc.exact, x);
        if (e < 0.0) continue;
        ++checked;
        worst = std::max(worst, e);
        ASSERT_LT(e, 1e-4) << "demo " << s << " sample " << j << " at (" << x.transpose() << ")";
      }
    }
  }
  EXPECT_GT(checked, 3000);  // most of the 2 x 8 x 300 points are away from the attractor
  char worst_text[32];
  std::snprintf(worst_text, sizeof worst_text, "%.3e", worst);
  RecordProperty("worst_relative_error", worst_text);  // about 1e-12 with the unregularised S_x, 1e-3 without
  // Far outside the demonstrations the gating still normalises and the regression is still exact.
  const double far = relative_error(gmr, sc.exact, Eigen::Vector2d(30.0, -20.0));
  EXPECT_GE(far, 0.0);
  EXPECT_LT(far, 1e-4);
}

TEST(GmrDs, FitIsReproducibleAndKeepsTheMixture) {
  const LinearScenario sc;
  GmmFitOptions options;
  options.components = 3;
  const GmrDs g1 = GmrDs::fit(sc.demos, options);
  const GmrDs g2 = GmrDs::fit(sc.demos, options);
  ASSERT_EQ(g1.components(), g2.components());
  double sum = 0.0;
  for (std::size_t k = 0; k < g1.components(); ++k) {
    EXPECT_EQ(g1.mixture().weights[k], g2.mixture().weights[k]);
    EXPECT_TRUE(g1.mixture().means[k] == g2.mixture().means[k]);
    EXPECT_EQ(g1.mixture().means[k].size(), 4);
    // The joint covariance stays positive definite (lambda remains on the S_dd diagonal).
    EXPECT_EQ(g1.mixture().covariances[k].llt().info(), Eigen::Success);
    sum += g1.mixture().weights[k];
  }
  EXPECT_NEAR(sum, 1.0, 1e-12);
}

TEST(GmrDs, StraightLineDemonstrationsStillGiveTheLineVelocity) {
  // A = -2 I from starts on one line through the attractor: 1-D data in R^2, every raw S_x singular, so fit keeps
  // S_x + lambda I; on the line the velocity is still exact up to the relative lambda, about 1e-8.
  const LinearDs exact(-2.0 * Eigen::MatrixXd::Identity(2, 2), Eigen::Vector2d(0.6, 0.2));
  const std::vector<Eigen::VectorXd> starts{Eigen::Vector2d(1.1, 0.7), Eigen::Vector2d(0.1, -0.3)};
  const std::vector<Demonstration> demos = rollout_demonstrations(exact, starts, 0.01, 200);
  GmmFitOptions options;
  options.components = 3;
  const GmrDs gmr = GmrDs::fit(demos, options);
  for (const Demonstration& demo : demos) {
    for (Eigen::Index j = 0; j < demo.pos.cols(); j += 7) {
      const double e = relative_error(gmr, exact, demo.pos.col(j));
      if (e >= 0.0) {
        EXPECT_LT(e, 1e-4) << "sample " << j;
      }
    }
  }
}

TEST(GmrDs, EvaluateDoesNotAllocate) {
  const LinearScenario sc;
  GmmFitOptions options;
  options.components = 7;
  const GmrDs gmr = GmrDs::fit(sc.demos, options);
  const std::array<double, 2> xi{0.9, 0.1};
  std::array<double, 2> out{};
  std::array<double, 7> h{};
  g_allocations = 0;
  g_count_allocations = true;
  for (int i = 0; i < 100; ++i) {
    gmr.evaluate(xi, out);
    gmr.mixing_weights(xi, h);
  }
  g_count_allocations = false;
  EXPECT_EQ(g_allocations.load(), 0);
  // The counter works: operator new ends in malloc.
  g_count_allocations = true;
  g_sink = ::operator new(64);
  g_count_allocations = false;
  ::operator delete(g_sink);
  EXPECT_GE(g_allocations.load(), 1);
}

TEST(GmrDs, FitRejectsBadDemonstrations) {
  const LinearScenario sc;
  const GmmFitOptions options;
  EXPECT_THROW((void)GmrDs::fit({}, options), std::invalid_argument);
  std::vector<Demonstration> demos = sc.demos;
  demos[1].vel.resize(2, 3);
  try {
    (void)GmrDs::fit(demos, options);
    ADD_FAILURE() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("demonstration 1"));
  }
  demos = sc.demos;
  demos[2] =
      Demonstration{Eigen::MatrixXd::Zero(3, 4), Eigen::MatrixXd::Zero(3, 4), Eigen::VectorXd::LinSpaced(4, 0.0, 3.0)};
  try {
    (void)GmrDs::fit(demos, options);
    ADD_FAILURE() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("dimension 3"));
  }
}

TEST(Demonstration, RolloutIsPlainEulerByHand) {
  const LinearDs ds(-2.0 * Eigen::MatrixXd::Identity(2, 2), Eigen::Vector2d(0.6, 0.2));
  const std::vector<Demonstration> demos = rollout_demonstrations(ds, {Eigen::Vector2d(1.0, 0.0)}, 0.1, 3);
  ASSERT_EQ(demos.size(), 1u);
  const Demonstration& d = demos[0];
  ASSERT_EQ(d.pos.cols(), 3);
  // xi_0 = (1, 0), f = -2 (xi - xi_a) = (-0.8, 0.4); xi_1 = xi_0 + 0.1 f = (0.92, 0.04); f_1 = (-0.64, 0.32);
  // xi_2 = (0.856, 0.072), f_2 = (-0.512, 0.256).
  EXPECT_NEAR(d.pos(0, 1), 0.92, 1e-15);
  EXPECT_NEAR(d.pos(1, 1), 0.04, 1e-15);
  EXPECT_NEAR(d.vel(0, 1), -0.64, 1e-15);
  EXPECT_NEAR(d.pos(0, 2), 0.856, 1e-15);
  EXPECT_NEAR(d.vel(1, 2), 0.256, 1e-15);
  EXPECT_DOUBLE_EQ(d.t[2], 0.2);
  EXPECT_NO_THROW(validate_demonstration(d));
}

TEST(Demonstration, RolloutRejectsBadArguments) {
  const LinearDs ds(-Eigen::MatrixXd::Identity(2, 2), Eigen::Vector2d::Zero());
  EXPECT_THROW((void)rollout_demonstrations(ds, {Eigen::Vector2d::Zero()}, 0.0, 10), std::invalid_argument);
  EXPECT_THROW((void)rollout_demonstrations(ds, {Eigen::Vector2d::Zero()}, 0.01, 1), std::invalid_argument);
  EXPECT_THROW((void)rollout_demonstrations(ds, {Eigen::Vector3d::Zero()}, 0.01, 10), std::invalid_argument);
}

TEST(Demonstration, ValidateRejectsEachDefect) {
  const Demonstration good{Eigen::MatrixXd::Zero(2, 3), Eigen::MatrixXd::Zero(2, 3), Eigen::Vector3d(0.0, 0.1, 0.2)};
  EXPECT_NO_THROW(validate_demonstration(good));
  Demonstration d = good;
  d.vel = Eigen::MatrixXd::Zero(2, 2);
  EXPECT_THROW(validate_demonstration(d), std::invalid_argument);
  d = good;
  d.t = Eigen::Vector2d(0.0, 0.1);
  EXPECT_THROW(validate_demonstration(d), std::invalid_argument);
  d = good;
  d.t[2] = 0.1;  // not strictly increasing
  EXPECT_THROW(validate_demonstration(d), std::invalid_argument);
  d = good;
  d.pos(1, 1) = std::nan("");
  EXPECT_THROW(validate_demonstration(d), std::invalid_argument);
  d = Demonstration{Eigen::MatrixXd::Zero(2, 1), Eigen::MatrixXd::Zero(2, 1), Eigen::VectorXd::Zero(1)};
  EXPECT_THROW(validate_demonstration(d), std::invalid_argument);  // n = 1 < 2
}

}  // namespace
}  // namespace pma
