#include "plant/core/ds_plant.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "plant/core/linear_ds.hpp"

namespace pma {
namespace {

std::shared_ptr<const LinearDs> sanity_model() {
  return std::make_shared<const LinearDs>(-2.0 * Eigen::MatrixXd::Identity(2, 2), Eigen::Vector2d(0.6, 0.2));
}

TEST(DsPlant, FirstStepsByHandWithMu) {
  DsPlant plant(sanity_model(), 0.01, 0.9, Eigen::Vector2d(1.0, -1.0));
  const std::array<double, 2> u{0.5, 0.0};
  const std::array<double, 2> d{0.0, 0.25};
  ASSERT_TRUE(plant.step(u, d));
  // xi_1 = mu xi_0 + h (A (xi_0 - xi_a) + u + d)
  //   axis 0: 0.9*1 + 0.01*(-2*(1-0.6) + 0.5)   = 0.9 + 0.01*(-0.3) = 0.897
  //   axis 1: 0.9*(-1) + 0.01*(-2*(-1-0.2) + 0.25) = -0.9 + 0.01*2.65 = -0.8735
  EXPECT_NEAR(plant.state()[0], 0.897, 1e-15);
  EXPECT_NEAR(plant.state()[1], -0.8735, 1e-15);
  ASSERT_TRUE(plant.step(u, d));
  //   axis 0: 0.9*0.897 + 0.01*(-2*(0.897-0.6) + 0.5) = 0.8073 + 0.01*(-0.094) = 0.80636
  EXPECT_NEAR(plant.state()[0], 0.80636, 1e-15);
  plant.reset();
  EXPECT_EQ(plant.state()[0], 1.0);
  EXPECT_EQ(plant.state()[1], -1.0);
}

TEST(DsPlant, PlainEulerConvergesToAttractor) {
  DsPlant plant(sanity_model(), 0.01, 1.0, Eigen::Vector2d::Zero());
  const std::array<double, 2> zero{0.0, 0.0};
  for (int k = 0; k < 2000; ++k) ASSERT_TRUE(plant.step(zero, zero));
  EXPECT_NEAR(plant.state()[0], 0.6, 1e-12);
  EXPECT_NEAR(plant.state()[1], 0.2, 1e-12);
}

TEST(DsPlant, ReportsNonFiniteState) {
  DsPlant plant(sanity_model(), 0.01, 1.0, Eigen::Vector2d::Zero());
  const std::array<double, 2> zero{0.0, 0.0};
  const std::array<double, 2> inf{std::numeric_limits<double>::infinity(), 0.0};
  EXPECT_FALSE(plant.step(inf, zero));
}

TEST(DsPlant, ValidatesConstruction) {
  EXPECT_THROW(DsPlant(nullptr, 0.01, 1.0, Eigen::Vector2d::Zero()), std::invalid_argument);
  EXPECT_THROW(DsPlant(sanity_model(), 0.0, 1.0, Eigen::Vector2d::Zero()), std::invalid_argument);
  EXPECT_THROW(DsPlant(sanity_model(), std::nan(""), 1.0, Eigen::Vector2d::Zero()), std::invalid_argument);
  EXPECT_THROW(DsPlant(sanity_model(), 0.01, 1.5, Eigen::Vector2d::Zero()), std::invalid_argument);
  EXPECT_THROW(DsPlant(sanity_model(), 0.01, -0.1, Eigen::Vector2d::Zero()), std::invalid_argument);
  EXPECT_THROW(DsPlant(sanity_model(), 0.01, 1.0, Eigen::Vector3d::Zero()), std::invalid_argument);
}

}  // namespace
}  // namespace pma
