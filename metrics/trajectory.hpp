#pragma once
/// @file
/// The record of one run: the per-step samples every producer of a run (the in-process episode, the monitor)
/// hands to the metrics and the output writers.

#include <Eigen/Core>
#include <cstdint>

namespace pma {

/// Per-step samples, column k for step k = 0..N: xi_k, xi*_k, u_k, d_k. u_N and d_N are never applied and are 0.
struct Trajectory {
  Eigen::MatrixXd xi, reference, u, d;
  [[nodiscard]] std::int64_t samples() const { return xi.cols(); }
};

}  // namespace pma
