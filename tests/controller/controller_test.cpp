#include <gtest/gtest.h>

#include <array>
#include <memory>

#include "controller/core/open_loop.hpp"
#include "controller/core/pma.hpp"
#include "plant/core/ds_plant.hpp"
#include "plant/core/linear_ds.hpp"

namespace pma {
namespace {

TEST(OpenLoop, AlwaysZero) {
  OpenLoopController c(3);
  std::array<double, 3> u{1.0, 2.0, 3.0};
  c.update(5, std::array{1.0, 1.0, 1.0}, std::array{0.0, 0.0, 0.0}, u);
  EXPECT_EQ(u, (std::array<double, 3>{0.0, 0.0, 0.0}));
}

// docs/math.md §6 invariant: with K_i = 0 the integral term S stays 0, so u = S U is identically 0 along a run.
TEST(Pma, ZeroIntegralGainGivesZeroCommandAlongARun) {
  auto model = std::make_shared<const LinearDs>(-2.0 * Eigen::MatrixXd::Identity(2, 2), Eigen::Vector2d(0.6, 0.2));
  DsPlant plant(model, 0.01, 1.0, Eigen::Vector2d::Zero());
  PmaParams p;
  p.gains = {PmaGains{5.0, 0.0, 100.0, 0.1}};
  PmaController c(2, p);
  std::array<double, 2> u{};
  const std::array<double, 2> zero{};
  for (int k = 0; k < 300; ++k) {
    const std::array<double, 2> ref{0.01 * k, -0.02 * k};
    c.update(k, ref, plant.state(), u);
    ASSERT_EQ(u[0], 0.0) << "k=" << k;
    ASSERT_EQ(u[1], 0.0) << "k=" << k;
    plant.step(u, zero);
  }
}

}  // namespace
}  // namespace pma
