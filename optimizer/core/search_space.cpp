#include "optimizer/core/search_space.hpp"

#include <algorithm>
#include <cmath>
#include <set>
#include <sstream>
#include <stdexcept>

namespace pma::optimizer {
namespace {

std::string number(double x) {
  std::ostringstream s;
  s << x;
  return s.str();
}

}  // namespace

SearchSpace::SearchSpace(std::vector<Parameter> parameters) : parameters_(std::move(parameters)) {
  if (parameters_.empty()) throw std::invalid_argument("search space: expected at least one parameter to tune");
  std::set<std::string, std::less<>> names;
  for (const Parameter& p : parameters_) {
    if (p.name.empty()) throw std::invalid_argument("search space: expected every parameter to have a name");
    const std::string what = "parameter '" + p.name + "': ";
    if (!names.insert(p.name).second) throw std::invalid_argument(what + "given twice");
    if (!std::isfinite(p.lower) || !std::isfinite(p.upper)) {
      throw std::invalid_argument(what + "expected finite bounds, got [" + number(p.lower) + ", " + number(p.upper) +
                                  "]");
    }
    if (!(p.lower < p.upper)) {
      throw std::invalid_argument(what + "expected lower bound < upper bound, got lower " + number(p.lower) +
                                  " >= upper " + number(p.upper));
    }
    if (p.log && p.lower <= 0.0) {
      throw std::invalid_argument(what + "a log-scaled parameter needs a lower bound > 0, got " + number(p.lower));
    }
    const double lo = p.log ? std::log10(p.lower) : p.lower;
    const double hi = p.log ? std::log10(p.upper) : p.upper;
    s_lower_.push_back(lo);
    s_span_.push_back(hi - lo);
  }
}

std::vector<double> SearchSpace::to_unit(std::span<const double> x) const {
  if (x.size() != dim())
    throw std::invalid_argument("search space: expected a point of " + std::to_string(dim()) + " values, got " +
                                std::to_string(x.size()));
  std::vector<double> u(dim());
  for (std::size_t i = 0; i < dim(); ++i) {
    const Parameter& p = parameters_[i];
    const double xi = std::clamp(x[i], p.lower, p.upper);
    const double s = p.log ? std::log10(xi) : xi;
    u[i] = std::clamp((s - s_lower_[i]) / s_span_[i], 0.0, 1.0);
  }
  return u;
}

void SearchSpace::from_unit(std::span<const double> u, std::span<double> x) const {
  if (u.size() != dim() || x.size() != dim()) {
    throw std::invalid_argument("search space: expected a point of " + std::to_string(dim()) + " values");
  }
  for (std::size_t i = 0; i < dim(); ++i) {
    const Parameter& p = parameters_[i];
    const double ui = std::clamp(u[i], 0.0, 1.0);
    double xi = 0.0;
    if (ui == 0.0) {
      xi = p.lower;
    } else if (ui == 1.0) {
      xi = p.upper;
    } else {
      const double s = s_lower_[i] + ui * s_span_[i];
      xi = p.log ? std::pow(10.0, s) : s;
    }
    x[i] = std::clamp(xi, p.lower, p.upper);
  }
}

std::vector<double> SearchSpace::from_unit(std::span<const double> u) const {
  std::vector<double> x(dim());
  from_unit(u, x);
  return x;
}

bool SearchSpace::contains(std::span<const double> x) const {
  if (x.size() != dim()) return false;
  for (std::size_t i = 0; i < dim(); ++i) {
    if (!(x[i] >= parameters_[i].lower && x[i] <= parameters_[i].upper)) return false;
  }
  return true;
}

std::vector<double> SearchSpace::centre() const { return std::vector<double>(dim(), 0.5); }

}  // namespace pma::optimizer
