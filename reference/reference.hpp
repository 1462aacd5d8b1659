#pragma once
/// @file
/// Time-indexed references xi*(t_k), k = 0..N, from xi_0 to xi_f (docs/math.md §3). Each generator returns a
/// d x (N+1) matrix whose column k is xi*_k. Pure: files are read by the callers.

#include <Eigen/Core>
#include <cstdint>

#include "plant/core/dynamical_system.hpp"

namespace pma {

/// (a) The exact DS rolled out with the plant's step: r_0 = xi_0, r_{k+1} = mu r_k + h f(r_k).
Eigen::MatrixXd exact_ds_reference(const DynamicalSystem& f, const Eigen::VectorXd& xi0, double h, std::int64_t steps,
                                   double mu = 1.0);

/// (b) Minimum-jerk point-to-point curve r(t) = xi_0 + (xi_f - xi_0) (10 s^3 - 15 s^4 + 6 s^5), s = min(t/T, 1):
/// zero velocity and acceleration at both ends, then it holds xi_f.
Eigen::MatrixXd minimum_jerk_reference(const Eigen::VectorXd& xi0, const Eigen::VectorXd& xi_f, double duration,
                                       double h, std::int64_t steps);

/// (c), (d) A sampled path (times t, strictly increasing, positions d x n) resampled to t_k = t_0 + k h by linear
/// interpolation; past the last sample it holds the last position.
Eigen::MatrixXd resampled_reference(const Eigen::VectorXd& t, const Eigen::MatrixXd& positions, double h,
                                    std::int64_t steps);

}  // namespace pma
