#include "disturb/core/white_noise.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>

namespace pma {
namespace {

TEST(WhiteNoise, SplitMix64KnownOutputs) {
  // The first outputs of the reference SplitMix64 generator seeded with 0 and 1 (its state advances by the
  // golden gamma before mixing, as splitmix64(x) does here).
  EXPECT_EQ(splitmix64(0), 0xe220a8397b1dcdafULL);
  EXPECT_EQ(splitmix64(1), 0x910a2dec89025cc1ULL);
}

TEST(WhiteNoise, MatchesTheDocumentedAlgorithm) {
  // Computed with an independent Python transcription of the algorithm in white_noise.hpp.
  EXPECT_NEAR(white_noise(42, 175, 0), 1.8756659825927977, 1e-14);
  EXPECT_NEAR(white_noise(42, 175, 1), -0.6631827512945608, 1e-14);
  EXPECT_NEAR(white_noise(42, 176, 0), -0.06615690807253277, 1e-14);
  EXPECT_NEAR(white_noise(42, 176, 1), 1.66169783059974, 1e-14);
  EXPECT_NEAR(white_noise(42, 177, 0), -0.04316179454168117, 1e-14);
  EXPECT_NEAR(white_noise(42, 177, 1), 0.13496413383427347, 1e-14);
}

TEST(WhiteNoise, IsAPureFunctionOfItsCounter) {
  const double first = white_noise(7, 1000, 2);
  for (std::int64_t k = 0; k < 100; ++k) (void)white_noise(7, k, 2);
  EXPECT_EQ(white_noise(7, 1000, 2), first);
  EXPECT_NE(white_noise(8, 1000, 2), first);
  EXPECT_NE(white_noise(7, 1001, 2), first);
  EXPECT_NE(white_noise(7, 1000, 3), first);
}

TEST(WhiteNoise, AlwaysFinite) {
  for (std::int64_t k = 0; k < 100000; ++k) ASSERT_TRUE(std::isfinite(white_noise(3, k, 0))) << "k = " << k;
}

}  // namespace
}  // namespace pma
