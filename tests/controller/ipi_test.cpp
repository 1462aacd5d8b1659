#include "controller/core/ipi.hpp"

#include <gtest/gtest.h>

#include <array>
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

TEST(Ipi, RejectsZeroAlpha) {
  EXPECT_THROW(IpiController(1, IpiParams{0.0, 1.0, 0.0, 0.1}), std::invalid_argument);
  EXPECT_THROW(IpiController(1, IpiParams{1.0, 1.0, 0.0, -0.1}), std::invalid_argument);
}

}  // namespace
}  // namespace pma
