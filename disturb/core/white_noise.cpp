#include "disturb/core/white_noise.hpp"

#include <cmath>
#include <numbers>

namespace pma {

std::uint64_t splitmix64(std::uint64_t x) {
  std::uint64_t z = x + 0x9e3779b97f4a7c15ULL;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

double white_noise(std::uint64_t seed, std::int64_t k, std::size_t axis) {
  constexpr double kTwoToMinus53 = 0x1p-53;
  const std::uint64_t counter = splitmix64(splitmix64(seed) ^ static_cast<std::uint64_t>(k));
  const std::uint64_t a = splitmix64(counter ^ (std::uint64_t{2} * axis));
  const std::uint64_t b = splitmix64(counter ^ (std::uint64_t{2} * axis + 1));
  // The top 53 bits make every uniform an exact double; u1 > 0 keeps ln(u1) finite.
  const double u1 = static_cast<double>((a >> 11) + 1) * kTwoToMinus53;
  const double u2 = static_cast<double>(b >> 11) * kTwoToMinus53;
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
}

}  // namespace pma
