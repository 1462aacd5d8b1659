#pragma once
/// @file
/// Seeded randomness with the same numbers on every platform: std::mt19937_64 is specified bit for bit by the
/// standard, but the std::*_distribution classes are not, so the transforms to uniform and normal numbers are ours.

#include <cstdint>
#include <random>
#include <vector>

namespace pma::optimizer {

class SeededRandom {
 public:
  explicit SeededRandom(std::uint64_t seed) : engine_(seed) {}

  /// Uniform in [0, 1): the top 53 bits of one raw draw, times 2^-53.
  double uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }
  /// Standard normal by Marsaglia's polar method (only +, *, log and sqrt: no trigonometric function whose last
  /// bit could differ between math libraries). The second variate of each pair is kept for the next call.
  double normal();
  /// Uniform integer in [0, n), n > 0, by rejection (no modulo bias).
  std::uint64_t below(std::uint64_t n);
  /// A seed for an independent stream (e.g. one per start), drawn from this one.
  std::uint64_t fork() { return engine_(); }

 private:
  std::mt19937_64 engine_;
  double spare_ = 0.0;
  bool has_spare_ = false;
};

/// n orthonormal vectors of R^n (rows), by modified Gram-Schmidt on standard normal vectors (a Haar-distributed
/// basis up to signs). If `first` is non-zero its direction is the first row, the others complete it. Rows that
/// come out numerically dependent are redrawn.
std::vector<std::vector<double>> random_orthonormal_basis(std::size_t n, SeededRandom& random,
                                                          const std::vector<double>& first = {});

/// `count` points of [0, 1]^n stratified as a Latin hypercube: along every axis, each of the `count` equal cells holds
/// exactly one point, cells paired across axes by independent random permutations, each point uniform in its cell.
std::vector<std::vector<double>> latin_hypercube(std::size_t count, std::size_t n, SeededRandom& random);

}  // namespace pma::optimizer
