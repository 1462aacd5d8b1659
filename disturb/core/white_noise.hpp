#pragma once
/// @file
/// Counter-based white Gaussian noise: a sample is a pure function of (seed, step, axis), so a run is
/// reproducible whatever the order or the number of samples drawn, and the integer part of the generator is
/// bit-identical on every platform (std::normal_distribution is implementation-defined, hence not used).

#include <cstddef>
#include <cstdint>

namespace pma {

/// The SplitMix64 output function (Steele, Lea, Flood 2014), a bijection on 64-bit words:
///     z = x + 0x9e3779b97f4a7c15;  z = (z ^ z>>30) * 0xbf58476d1ce4e5b9;  z = (z ^ z>>27) * 0x94d049bb133111eb;
///     return z ^ z>>31.
[[nodiscard]] std::uint64_t splitmix64(std::uint64_t x);

/// A standard normal sample z(seed, k, axis) by Box-Muller on two counter-derived uniforms:
///     c  = splitmix64(splitmix64(seed) ^ k)
///     a  = splitmix64(c ^ 2 axis),      u1 = ((a >> 11) + 1) 2^-53   in (0, 1]
///     b  = splitmix64(c ^ (2 axis + 1)), u2 = (b >> 11) 2^-53        in [0, 1)
///     z  = sqrt(-2 ln u1) cos(2 pi u2)
/// u1, u2 are exact on every platform; z then carries the accuracy of the C library's log and cos.
[[nodiscard]] double white_noise(std::uint64_t seed, std::int64_t k, std::size_t axis);

}  // namespace pma
