#include "optimizer/core/random.hpp"

#include <cmath>
#include <limits>
#include <numeric>
#include <utility>

namespace pma::optimizer {

double SeededRandom::normal() {
  if (has_spare_) {
    has_spare_ = false;
    return spare_;
  }
  double a = 0.0;
  double b = 0.0;
  double r2 = 0.0;
  do {
    a = 2.0 * uniform() - 1.0;
    b = 2.0 * uniform() - 1.0;
    r2 = a * a + b * b;
  } while (r2 >= 1.0 || r2 == 0.0);
  const double scale = std::sqrt(-2.0 * std::log(r2) / r2);
  spare_ = b * scale;
  has_spare_ = true;
  return a * scale;
}

std::uint64_t SeededRandom::below(std::uint64_t n) {
  // The largest multiple of n that fits, so that every residue is equally likely.
  const std::uint64_t limit = std::numeric_limits<std::uint64_t>::max() - std::numeric_limits<std::uint64_t>::max() % n;
  std::uint64_t r = 0;
  do {
    r = engine_();
  } while (r >= limit);
  return r % n;
}

std::vector<std::vector<double>> random_orthonormal_basis(std::size_t n, SeededRandom& random,
                                                          const std::vector<double>& first) {
  std::vector<std::vector<double>> basis;
  basis.reserve(n);
  // Accepts v as the next row if, after removing its components along the rows so far, enough of it is left.
  const auto try_add = [&basis](std::vector<double> v) {
    const double original = std::sqrt(std::inner_product(v.begin(), v.end(), v.begin(), 0.0));
    if (!(original > 0.0) || !std::isfinite(original)) return false;
    for (int pass = 0; pass < 2; ++pass) {  // twice is enough (Kahan: "twice is enough" re-orthogonalisation)
      for (const auto& q : basis) {
        const double dot = std::inner_product(v.begin(), v.end(), q.begin(), 0.0);
        for (std::size_t i = 0; i < v.size(); ++i) v[i] -= dot * q[i];
      }
    }
    const double norm = std::sqrt(std::inner_product(v.begin(), v.end(), v.begin(), 0.0));
    if (norm < 1e-6 * original) return false;
    for (double& x : v) x /= norm;
    basis.push_back(std::move(v));
    return true;
  };
  if (first.size() == n) (void)try_add(first);
  while (basis.size() < n) {
    std::vector<double> v(n);
    for (double& x : v) x = random.normal();
    (void)try_add(std::move(v));
  }
  return basis;
}

std::vector<std::vector<double>> latin_hypercube(std::size_t count, std::size_t n, SeededRandom& random) {
  std::vector<std::vector<double>> points(count, std::vector<double>(n));
  std::vector<std::size_t> cells(count);
  for (std::size_t axis = 0; axis < n; ++axis) {
    std::iota(cells.begin(), cells.end(), std::size_t{0});
    for (std::size_t i = count; i > 1; --i) std::swap(cells[i - 1], cells[random.below(i)]);  // Fisher-Yates
    for (std::size_t p = 0; p < count; ++p) {
      points[p][axis] = (static_cast<double>(cells[p]) + random.uniform()) / static_cast<double>(count);
    }
  }
  return points;
}

}  // namespace pma::optimizer
