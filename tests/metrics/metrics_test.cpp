#include "metrics/metrics.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>

namespace pma {
namespace {

TEST(Metrics, HandComputedTwoSamples) {
  MetricsAccumulator m(0.5, Eigen::Vector2d(1.0, 1.0));
  m.add(0, std::array{0.0, 0.0}, std::array{3.0, 4.0});  // e = (-3, -4): |e| = 5
  m.add(1, std::array{1.0, 1.0}, std::array{1.0, 2.0});  // e = (0, -1): |e| = 1
  const Metrics r = m.result();
  EXPECT_DOUBLE_EQ(r.ise, 0.5 * (25.0 + 1.0));
  EXPECT_DOUBLE_EQ(r.ise_axis[0], 0.5 * 9.0);
  EXPECT_DOUBLE_EQ(r.ise_axis[1], 0.5 * 17.0);
  EXPECT_DOUBLE_EQ(r.iae, 0.5 * 6.0);
  EXPECT_DOUBLE_EQ(r.itae, 0.5 * (0.0 * 5.0 + 0.5 * 1.0));  // t_1 = h
  EXPECT_DOUBLE_EQ(r.max_error, 5.0);
  EXPECT_DOUBLE_EQ(r.final_error, 0.0);  // xi_N = xi_f
  EXPECT_EQ(r.samples, 2);
}

TEST(Metrics, RejectsBadConstruction) {
  EXPECT_THROW(MetricsAccumulator(0.0, Eigen::Vector2d::Zero()), std::invalid_argument);
  EXPECT_THROW(MetricsAccumulator(0.1, Eigen::VectorXd()), std::invalid_argument);
  EXPECT_THROW(MetricsAccumulator(0.1, Eigen::Vector2d(0.0, std::nan(""))), std::invalid_argument);
}

}  // namespace
}  // namespace pma
