#pragma once
/// @file
/// Demonstrations of a reaching motion (docs/math.md §1): the samples the "gmr" model is learned from. Pure: no I/O
/// (files are read by scenario/demonstration_io.hpp).

#include <Eigen/Core>
#include <cstddef>
#include <vector>

#include "plant/core/dynamical_system.hpp"

namespace pma {

/// One demonstration: n samples of the position xi(t_j) and velocity xi_dot(t_j) in R^d, one sample per column.
struct Demonstration {
  Eigen::MatrixXd pos;  ///< d x n
  Eigen::MatrixXd vel;  ///< d x n
  Eigen::VectorXd t;    ///< n, strictly increasing
};

/// Throws std::invalid_argument unless d >= 1, n >= 2, pos and vel are both d x n, t has n entries and is strictly
/// increasing, and every entry is finite.
void validate_demonstration(const Demonstration& demo);

/// Noiseless demonstrations of ds: from each start xi_0, plain Euler xi_{j+1} = xi_j + dt f(xi_j), storing
/// pos_j = xi_j, vel_j = f(xi_j) and t_j = j dt for j = 0..samples-1.
/// Throws std::invalid_argument unless dt is finite and > 0, samples >= 2, and every start is finite of size
/// ds.dim().
[[nodiscard]] std::vector<Demonstration> rollout_demonstrations(const DynamicalSystem& ds,
                                                                const std::vector<Eigen::VectorXd>& starts, double dt,
                                                                std::size_t samples);

}  // namespace pma
