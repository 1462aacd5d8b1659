#include "plant/core/linear_ds.hpp"

#include <gtest/gtest.h>

#include <array>
#include <stdexcept>

namespace pma {
namespace {

TEST(LinearDs, EvaluatesAffineField) {
  Eigen::MatrixXd a(2, 2);
  a << -2.0, 1.0, 0.0, -3.0;
  const LinearDs ds(a, Eigen::Vector2d(0.6, 0.2));
  const std::array<double, 2> xi{1.0, 0.6};
  std::array<double, 2> out{};
  ds.evaluate(xi, out);
  // A (xi - xi_a) = [-2*0.4 + 1*0.4, -3*0.4] by hand.
  EXPECT_DOUBLE_EQ(out[0], -0.4);
  EXPECT_DOUBLE_EQ(out[1], -1.2);
}

TEST(LinearDs, WorksInOneDimension) {
  const LinearDs ds(Eigen::MatrixXd::Constant(1, 1, -0.5), Eigen::VectorXd::Constant(1, 2.0));
  const std::array<double, 1> xi{0.0};
  std::array<double, 1> out{};
  ds.evaluate(xi, out);
  EXPECT_DOUBLE_EQ(out[0], 1.0);
}

TEST(LinearDs, RejectsNonHurwitz) {
  Eigen::MatrixXd a(2, 2);
  a << -1.0, 0.0, 0.0, 0.0;  // marginally stable: eigenvalue 0
  EXPECT_THROW(LinearDs(a, Eigen::Vector2d::Zero()), std::invalid_argument);
  a << 0.0, 1.0, -1.0, 0.0;  // pure rotation: eigenvalues +-i
  EXPECT_THROW(LinearDs(a, Eigen::Vector2d::Zero()), std::invalid_argument);
}

TEST(LinearDs, RejectsBadShapesAndNonFinite) {
  EXPECT_THROW(LinearDs(Eigen::MatrixXd(2, 3), Eigen::Vector2d::Zero()), std::invalid_argument);
  EXPECT_THROW(LinearDs(-Eigen::MatrixXd::Identity(2, 2), Eigen::Vector3d::Zero()), std::invalid_argument);
  EXPECT_THROW(LinearDs(Eigen::MatrixXd(0, 0), Eigen::VectorXd(0)), std::invalid_argument);
  EXPECT_THROW(LinearDs(-Eigen::MatrixXd::Identity(2, 2), Eigen::Vector2d(0.0, std::nan(""))), std::invalid_argument);
}

}  // namespace
}  // namespace pma
