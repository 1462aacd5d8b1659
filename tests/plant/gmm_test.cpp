#include "plant/core/gmm.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <stdexcept>
#include <string>

namespace pma {
namespace {

using ::testing::HasSubstr;

/// Standard normal draws by Box-Muller from the raw mt19937_64 output (reproducible on every platform).
class NormalSource {
 public:
  explicit NormalSource(std::uint64_t seed) : rng_(seed) {}
  double next() {
    const double u1 = static_cast<double>((rng_() >> 11) + 1) * 0x1.0p-53;  // (0, 1]
    const double u2 = static_cast<double>(rng_() >> 11) * 0x1.0p-53;
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
  }

 private:
  std::mt19937_64 rng_;
};

/// Two well-separated 2-D Gaussian clusters: 600 samples of N((-4, 1), S_a), then 1400 of N((5, -2), S_b).
struct TwoClusters {
  static constexpr Eigen::Index kCountA = 600;
  static constexpr Eigen::Index kCountB = 1400;
  Eigen::Vector2d mean_a{-4.0, 1.0};
  Eigen::Vector2d mean_b{5.0, -2.0};
  Eigen::Matrix2d cov_a{{1.0, 0.5}, {0.5, 2.0}};
  Eigen::Matrix2d cov_b{{0.5, -0.2}, {-0.2, 0.3}};
  Eigen::MatrixXd data{2, kCountA + kCountB};

  TwoClusters() {
    NormalSource normal(42);
    const Eigen::Matrix2d l_a = cov_a.llt().matrixL();
    const Eigen::Matrix2d l_b = cov_b.llt().matrixL();
    for (Eigen::Index i = 0; i < data.cols(); ++i) {
      const Eigen::Vector2d z(normal.next(), normal.next());
      data.col(i) = i < kCountA ? Eigen::Vector2d(mean_a + l_a * z) : Eigen::Vector2d(mean_b + l_b * z);
    }
  }
  Eigen::MatrixXd a() const { return data.leftCols(kCountA); }
  Eigen::MatrixXd b() const { return data.rightCols(kCountB); }
};

Eigen::VectorXd sample_mean(const Eigen::MatrixXd& x) { return x.rowwise().mean(); }
Eigen::MatrixXd sample_cov(const Eigen::MatrixXd& x) {  // biased (1/n), the ML estimate EM converges to
  const Eigen::MatrixXd c = x.colwise() - sample_mean(x);
  return c * c.transpose() / static_cast<double>(x.cols());
}

GmmFitOptions two_components() {
  GmmFitOptions options;
  options.components = 2;
  return options;
}

std::string invalid_argument_message(const Eigen::MatrixXd& data, const GmmFitOptions& options) {
  try {
    (void)fit_gmm(data, options);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "no std::invalid_argument thrown";
}

TEST(FitGmm, OneComponentIsTheSampleMomentsPlusRegularisation) {
  const Eigen::MatrixXd data{{1.0, 2.0, 3.0, 4.0}};
  GmmFitOptions options;
  options.components = 1;
  const GaussianMixture g = fit_gmm(data, options);
  ASSERT_EQ(g.weights.size(), 1u);
  EXPECT_DOUBLE_EQ(g.weights[0], 1.0);
  EXPECT_NEAR(g.means[0][0], 2.5, 1e-15);
  // variance (1.5^2 + 0.5^2 + 0.5^2 + 1.5^2) / 4 = 1.25, lambda = 1e-8 * 1.25 / 1
  EXPECT_NEAR(g.covariances[0](0, 0), 1.25 * (1.0 + 1e-8), 1e-15);
  EXPECT_DOUBLE_EQ(gmm_regularization(data, 1e-8), 1.25e-8);
}

TEST(FitGmm, RecoversTwoSeparatedClusters) {
  const TwoClusters clusters;
  const GaussianMixture g = fit_gmm(clusters.data, two_components());
  ASSERT_EQ(g.weights.size(), 2u);
  const std::size_t ia = g.means[0][0] < g.means[1][0] ? 0 : 1;
  const std::size_t ib = 1 - ia;
  // 9 standard deviations apart: the responsibilities are 0/1 to within exp(-40), so EM's fixed point is the
  // per-cluster sample moments (+ lambda = 1e-8 trace(cov)/2, about 1e-7 here) to far better than 1e-6.
  EXPECT_NEAR(g.weights[ia], 0.3, 1e-9);
  EXPECT_NEAR(g.weights[ib], 0.7, 1e-9);
  EXPECT_TRUE(g.means[ia].isApprox(sample_mean(clusters.a()), 1e-9));
  EXPECT_TRUE(g.means[ib].isApprox(sample_mean(clusters.b()), 1e-9));
  EXPECT_LT((g.covariances[ia] - sample_cov(clusters.a())).cwiseAbs().maxCoeff(), 1e-6);
  EXPECT_LT((g.covariances[ib] - sample_cov(clusters.b())).cwiseAbs().maxCoeff(), 1e-6);
  // Against the generating parameters: sampling error, about sigma / sqrt(600) = 0.06 for the means.
  EXPECT_LT((g.means[ia] - clusters.mean_a).norm(), 0.2);
  EXPECT_LT((g.means[ib] - clusters.mean_b).norm(), 0.1);
  EXPECT_LT((g.covariances[ia] - clusters.cov_a).norm(), 0.25 * clusters.cov_a.norm());
  EXPECT_LT((g.covariances[ib] - clusters.cov_b).norm(), 0.15 * clusters.cov_b.norm());
}

TEST(FitGmm, SameSeedIsBitIdentical) {
  const TwoClusters clusters;
  GmmFitOptions options;
  options.components = 5;  // more components than clusters: a fit that really depends on the initialisation
  options.seed = 7;
  const GaussianMixture g1 = fit_gmm(clusters.data, options);
  const GaussianMixture g2 = fit_gmm(clusters.data, options);
  ASSERT_EQ(g1.weights.size(), g2.weights.size());
  for (std::size_t k = 0; k < g1.weights.size(); ++k) {
    EXPECT_EQ(g1.weights[k], g2.weights[k]);
    EXPECT_TRUE(g1.means[k] == g2.means[k]);
    EXPECT_TRUE(g1.covariances[k] == g2.covariances[k]);
  }
  options.seed = 8;
  const GaussianMixture g3 = fit_gmm(clusters.data, options);
  bool differs = g3.weights.size() != g1.weights.size();
  for (std::size_t k = 0; !differs && k < g1.weights.size(); ++k) differs = g3.weights[k] != g1.weights[k];
  EXPECT_TRUE(differs) << "the seed does not reach the initialisation";
}

TEST(FitGmm, WeightsSumToOneAndCovariancesArePositiveDefinite) {
  const TwoClusters clusters;
  GmmFitOptions options;
  options.components = 6;
  const GaussianMixture g = fit_gmm(clusters.data, options);
  double sum = 0.0;
  for (std::size_t k = 0; k < g.weights.size(); ++k) {
    EXPECT_GT(g.weights[k], 0.0);
    sum += g.weights[k];
    EXPECT_EQ(g.covariances[k].llt().info(), Eigen::Success);
    EXPECT_TRUE(g.covariances[k].isApprox(g.covariances[k].transpose(), 0.0));
  }
  EXPECT_NEAR(sum, 1.0, 1e-12);
}

TEST(FitGmm, DropsComponentsThatCannotHoldPoints) {
  // Two distinct points, three components requested: the third k-means cluster stays empty and is dropped.
  const Eigen::MatrixXd data{{0.0, 1.0, 0.0, 1.0, 0.0, 1.0}};
  GmmFitOptions options;
  options.components = 3;
  const GaussianMixture g = fit_gmm(data, options);
  ASSERT_EQ(g.weights.size(), 2u);
  const std::size_t i0 = g.means[0][0] < 0.5 ? 0 : 1;
  EXPECT_NEAR(g.weights[i0], 0.5, 1e-12);
  EXPECT_NEAR(g.means[i0][0], 0.0, 1e-12);
  EXPECT_NEAR(g.means[1 - i0][0], 1.0, 1e-12);
  // Each cluster has zero spread: its covariance is lambda = 1e-8 * 0.25 (the data variance) alone.
  EXPECT_NEAR(g.covariances[i0](0, 0), 2.5e-9, 1e-20);
}

TEST(FitGmm, ResponsibilitiesByHand) {
  GaussianMixture g;
  g.weights = {0.25, 0.75};
  g.means = {Eigen::VectorXd::Constant(1, 0.0), Eigen::VectorXd::Constant(1, 2.0)};
  g.covariances = {Eigen::MatrixXd::Constant(1, 1, 1.0), Eigen::MatrixXd::Constant(1, 1, 4.0)};
  const Eigen::MatrixXd r = gmm_responsibilities(g, Eigen::MatrixXd::Constant(1, 1, 1.0));
  // At z = 1: 0.25 N(1; 0, 1) ~ 0.25 e^-0.5,  0.75 N(1; 2, 4) ~ 0.75 e^-0.125 / 2  (common 1/sqrt(2 pi) dropped)
  const double p0 = 0.25 * std::exp(-0.5);
  const double p1 = 0.375 * std::exp(-0.125);
  EXPECT_NEAR(r(0, 0), p0 / (p0 + p1), 1e-15);
  EXPECT_NEAR(r(1, 0), p1 / (p0 + p1), 1e-15);
}

TEST(FitGmm, RejectsBadOptionsNamingThem) {
  const TwoClusters clusters;
  GmmFitOptions o = two_components();
  o.components = 0;
  EXPECT_THAT(invalid_argument_message(clusters.data, o), HasSubstr("components"));
  o = two_components();
  o.max_iterations = 0;
  EXPECT_THAT(invalid_argument_message(clusters.data, o), HasSubstr("max_iterations"));
  o = two_components();
  o.tolerance = 0.0;
  EXPECT_THAT(invalid_argument_message(clusters.data, o), HasSubstr("tolerance"));
  o.tolerance = std::nan("");
  EXPECT_THAT(invalid_argument_message(clusters.data, o), HasSubstr("tolerance"));
  o = two_components();
  o.regularization = -1e-8;
  EXPECT_THAT(invalid_argument_message(clusters.data, o), HasSubstr("regularization"));
  o.regularization = std::numeric_limits<double>::infinity();
  EXPECT_THAT(invalid_argument_message(clusters.data, o), HasSubstr("regularization"));
  o = two_components();
  o.kmeans_iterations = -1;
  EXPECT_THAT(invalid_argument_message(clusters.data, o), HasSubstr("kmeans_iterations"));
}

TEST(FitGmm, RejectsBadData) {
  const GmmFitOptions o = two_components();
  EXPECT_THAT(invalid_argument_message(Eigen::MatrixXd(0, 5), o), HasSubstr("row"));
  EXPECT_THAT(invalid_argument_message(Eigen::MatrixXd{{1.0}}, o), HasSubstr("at least"));
  Eigen::MatrixXd nan_data{{1.0, 2.0, 3.0}};
  nan_data(0, 1) = std::nan("");
  EXPECT_THAT(invalid_argument_message(nan_data, o), HasSubstr("finite"));
  EXPECT_THAT(invalid_argument_message(Eigen::MatrixXd::Ones(2, 4), o), HasSubstr("zero variance"));
}

TEST(FitGmm, KmeansOnlyInitialisationStillFits) {
  const TwoClusters clusters;
  GmmFitOptions options = two_components();
  options.kmeans_iterations = 0;
  const GaussianMixture g = fit_gmm(clusters.data, options);
  ASSERT_EQ(g.weights.size(), 2u);
  const std::size_t ia = g.means[0][0] < g.means[1][0] ? 0 : 1;
  EXPECT_NEAR(g.weights[ia], 0.3, 1e-9);
}

TEST(FitGmm, PinnedResultsForFixedSeeds) {
  // Regression pins of this implementation (k-means++ draws from the raw mt19937_64 stream, Lloyd, EM): they change
  // if the random stream, its use or the algorithm changes, which would break reproducibility of saved scenarios.
  // First the component order for seeds 1..8 (the first k-means++ centre lands in cluster b with probability 0.7).
  const TwoClusters clusters;
  std::string order;
  for (std::uint64_t seed = 1; seed <= 8; ++seed) {
    GmmFitOptions o = two_components();
    o.seed = seed;
    order += fit_gmm(clusters.data, o).means[0][0] < 0.0 ? 'a' : 'b';
  }
  EXPECT_EQ(order, "abbbbbbb");
  // Then a 5-component fit of the 2 clusters, whose split of each cluster depends on the initialisation; 1e-6
  // leaves room for floating-point differences between compilers.
  GmmFitOptions o;
  o.components = 5;
  o.seed = 7;
  const GaussianMixture g = fit_gmm(clusters.data, o);
  ASSERT_EQ(g.weights.size(), 5u);
  const double pinned[5][3] = {{0.27885883918800436, 5.3185743137204398, -2.3031011685933729},
                               {0.11898020308816729, -3.8218591036784386, 2.026404001207895},
                               {0.1645831012879205, -4.0422180847699893, 0.39402596303985155},
                               {0.42114116081199277, 4.7936116478052959, -1.831991402890061},
                               {0.016436695623915056, -5.1827075839677921, -1.3439268134542846}};
  for (std::size_t k = 0; k < 5; ++k) {
    EXPECT_NEAR(g.weights[k], pinned[k][0], 1e-6) << "component " << k;
    EXPECT_NEAR(g.means[k][0], pinned[k][1], 1e-6) << "component " << k;
    EXPECT_NEAR(g.means[k][1], pinned[k][2], 1e-6) << "component " << k;
  }
}

}  // namespace
}  // namespace pma
