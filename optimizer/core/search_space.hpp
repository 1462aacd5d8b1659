#pragma once
/// @file
/// The bounded box the optimizer searches, and its map to the unit cube every solver works in.

#include <span>
#include <string>
#include <vector>

namespace pma::optimizer {

/// One tuned parameter: a name (for messages and outputs), its bounds, and whether the solvers see log10 of it.
struct Parameter {
  std::string name;
  double lower = 0.0;
  double upper = 1.0;
  /// Solve over log10(x) instead of x: for gains that span decades (k_alpha ~ 1..1e4). Needs lower > 0.
  bool log = false;
  friend bool operator==(const Parameter&, const Parameter&) = default;
};

/// The box prod_i [lower_i, upper_i], mapped affinely (in x, or in log10 x for log parameters) onto [0, 1]^n:
///     u_i = (s(x_i) - s(lower_i)) / (s(upper_i) - s(lower_i)),   s = log10 for log parameters, else identity.
/// Every solver works in u, so one step length means the same fraction of every parameter's range, and the bounds
/// are the constant box [0, 1]^n.
class SearchSpace {
 public:
  /// Throws std::invalid_argument, naming the parameter, for: no parameters, an empty or duplicate name, a
  /// non-finite bound, lower >= upper, or a log parameter with lower <= 0.
  explicit SearchSpace(std::vector<Parameter> parameters);

  [[nodiscard]] std::size_t dim() const { return parameters_.size(); }
  [[nodiscard]] const std::vector<Parameter>& parameters() const { return parameters_; }

  /// x (problem units) -> u in [0, 1]^n; x is clamped into the box first (so a start point outside it is projected).
  [[nodiscard]] std::vector<double> to_unit(std::span<const double> x) const;
  /// u -> x, u clamped into [0, 1]^n first. The result lies in the box exactly: u_i = 0 and 1 give the bounds
  /// themselves, and rounding of 10^(...) never leaves [lower_i, upper_i].
  [[nodiscard]] std::vector<double> from_unit(std::span<const double> u) const;
  void from_unit(std::span<const double> u, std::span<double> x) const;
  /// True when lower_i <= x_i <= upper_i for every i (and x has dim() entries).
  [[nodiscard]] bool contains(std::span<const double> x) const;
  /// The box centre in u (0.5, ...), i.e. the geometric mean of the bounds for log parameters.
  [[nodiscard]] std::vector<double> centre() const;

 private:
  std::vector<Parameter> parameters_;
  std::vector<double> s_lower_, s_span_;  // s(lower_i), s(upper_i) - s(lower_i)
};

}  // namespace pma::optimizer
