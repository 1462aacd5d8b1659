#include "controller/core/ipi.hpp"

#include <gtest/gtest.h>

#include <array>
#include <limits>
#include <stdexcept>

namespace pma {
namespace {

TEST(Ipi, FirstStepsByHand) {
  IpiController c(1, IpiParams{2.0, 3.0, 4.0, 0.1});
  std::array<double, 1> u{};
  c.update(0, std::array{0.5}, std::array{1.0}, u);
  // F = 0, y*' = 0, e = 0.5, sum e h = 0.05: u = -(1.5 + 0.2) / 2
  EXPECT_NEAR(u[0], -0.85, 1e-15);
  c.update(1, std::array{0.6}, std::array{0.9}, u);
  // F = (0.9 - 1)/0.1 - 2(-0.85) = 0.7, y*' = 1, e = 0.3, sum = 0.08: u = -(0.7 - 1 + 0.9 + 0.32) / 2
  EXPECT_NEAR(u[0], -0.46, 1e-14);
}

TEST(Ipi, ForwardReferenceDerivativeLooksOneSampleAhead) {
  IpiParams p{2.0, 3.0, 4.0, 0.1};
  p.reference_derivative = ReferenceDerivative::forward;
  Eigen::MatrixXd ahead(1, 3);
  ahead << 0.5, 0.6, 0.8;
  IpiController c(1, p, ahead);
  std::array<double, 1> u{};
  c.update(0, std::array{0.5}, std::array{1.0}, u);
  // As FirstStepsByHand, with y*'_0 = (0.6 - 0.5) / 0.1 = 1: u = -(0 - 1 + 1.5 + 0.2) / 2
  EXPECT_NEAR(u[0], -0.35, 1e-14);
  c.update(1, std::array{0.6}, std::array{0.9}, u);
  // F = (0.9 - 1)/0.1 - 2(-0.35) = -0.3, y*'_1 = (0.8 - 0.6)/0.1 = 2, e = 0.3, sum = 0.08:
  // u = -(-0.3 - 2 + 0.9 + 0.32) / 2
  EXPECT_NEAR(u[0], 0.54, 1e-14);
  c.update(2, std::array{0.8}, std::array{0.9}, u);
  // The last sample: the backward difference (0.8 - 0.6)/0.1 = 2; F = 0 - 2(0.54) = -1.08, e = 0.1, sum = 0.09:
  // u = -(-1.08 - 2 + 0.3 + 0.36) / 2
  EXPECT_NEAR(u[0], 1.21, 1e-13);
}

TEST(Ipi, ForwardWithoutTheWholeReferenceIsRefused) {
  IpiParams p;
  p.reference_derivative = ReferenceDerivative::forward;
  EXPECT_THROW(IpiController(1, p), std::invalid_argument);
  EXPECT_THROW(IpiController(2, p, Eigen::MatrixXd::Zero(1, 5)), std::invalid_argument);
  Eigen::MatrixXd bad = Eigen::MatrixXd::Zero(1, 5);
  bad(0, 2) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(IpiController(1, p, bad), std::invalid_argument);
  EXPECT_NO_THROW(IpiController(1, IpiParams{}));  // backward needs none
}

TEST(Ipi, RejectsZeroAlpha) {
  EXPECT_THROW(IpiController(1, IpiParams{0.0, 1.0, 0.0, 0.1}), std::invalid_argument);
  EXPECT_THROW(IpiController(1, IpiParams{1.0, 1.0, 0.0, -0.1}), std::invalid_argument);
}

}  // namespace
}  // namespace pma
