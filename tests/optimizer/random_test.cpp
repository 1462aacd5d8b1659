#include "optimizer/core/random.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numeric>
#include <set>

namespace pma::optimizer {
namespace {

TEST(SeededRandom, UniformIsTheTop53BitsOfMt19937_64) {
  // std::mt19937_64 is specified bit for bit: its first output for the default seed 5489 is 14514284786278117030.
  SeededRandom r(5489);
  EXPECT_EQ(r.uniform(), static_cast<double>(14514284786278117030ULL >> 11) * 0x1.0p-53);
}

TEST(SeededRandom, SameSeedSameStreamOtherSeedOtherStream) {
  SeededRandom a(7), b(7), c(8);
  for (int i = 0; i < 100; ++i) {
    const double x = a.normal();
    EXPECT_EQ(x, b.normal());
    EXPECT_NE(x, c.normal());
  }
}

TEST(SeededRandom, MomentsAndRanges) {
  SeededRandom r(1);
  double sum = 0.0, sum_sq = 0.0;
  const int n = 200000;
  for (int i = 0; i < n; ++i) {
    const double u = r.uniform();
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    const double z = r.normal();
    sum += z;
    sum_sq += z * z;
  }
  EXPECT_NEAR(sum / n, 0.0, 0.01);
  EXPECT_NEAR(sum_sq / n, 1.0, 0.01);
  std::set<std::uint64_t> seen;
  for (int i = 0; i < 1000; ++i) {
    const auto k = r.below(7);
    ASSERT_LT(k, 7u);
    seen.insert(k);
  }
  EXPECT_EQ(seen.size(), 7u);
}

TEST(OrthonormalBasis, IsOrthonormalAndStartsWithTheGivenDirection) {
  SeededRandom r(3);
  for (const std::size_t n : {1u, 2u, 4u, 7u}) {
    std::vector<double> first(n, 0.0);
    first[0] = 3.0;
    if (n > 1) first[n - 1] = -4.0;
    const auto b = random_orthonormal_basis(n, r, first);
    ASSERT_EQ(b.size(), n);
    for (std::size_t i = 0; i < n; ++i) {
      for (std::size_t j = 0; j < n; ++j) {
        const double dot = std::inner_product(b[i].begin(), b[i].end(), b[j].begin(), 0.0);
        EXPECT_NEAR(dot, i == j ? 1.0 : 0.0, 1e-12) << n << ": " << i << "," << j;
      }
    }
    const double norm = n > 1 ? 5.0 : 3.0;
    for (std::size_t i = 0; i < n; ++i) EXPECT_NEAR(b[0][i], first[i] / norm, 1e-12);
  }
  // A zero direction is no direction: the basis is fully random.
  EXPECT_EQ(random_orthonormal_basis(3, r, std::vector<double>(3, 0.0)).size(), 3u);
}

TEST(LatinHypercube, OnePointPerCellOnEveryAxis) {
  SeededRandom r(11);
  const std::size_t count = 24, n = 4;
  const auto points = latin_hypercube(count, n, r);
  ASSERT_EQ(points.size(), count);
  for (std::size_t axis = 0; axis < n; ++axis) {
    std::set<std::size_t> cells;
    for (const auto& p : points) {
      ASSERT_GE(p[axis], 0.0);
      ASSERT_LT(p[axis], 1.0);
      cells.insert(static_cast<std::size_t>(p[axis] * count));
    }
    EXPECT_EQ(cells.size(), count) << "axis " << axis;
  }
}

}  // namespace
}  // namespace pma::optimizer
