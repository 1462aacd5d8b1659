#pragma once

#include <Eigen/Core>

#include <vector>

#include "controller/core/controller.hpp"

namespace pma {

/// How the iPI differentiates the reference: backward (causal: only the samples received so far) or forward
/// (y*_{k+1} - y*_k, for a reference known ahead; docs/math.md §4).
enum class ReferenceDerivative { backward, forward };

struct IpiParams {
  double alpha = 1.0;  ///< the ultra-local model's input gain (non-zero)
  double kp = 10.0;
  double ki = 0.0;
  double h = 0.01;
  ReferenceDerivative reference_derivative = ReferenceDerivative::backward;
};

/// Intelligent PI of model-free control (Fliess & Join; docs/math.md §4), per axis, ultra-local model
/// y' = F + alpha u, e = y - y*:
///     F_hat_k = (y_k - y_{k-1}) / h - alpha u_{k-1}
///     u_k = -(F_hat_k - y*'_k + K_P e_k + K_I sum_{i<=k} e_i h) / alpha
/// with y*'_k = (y*_k - y*_{k-1}) / h by default (the reference arrives one sample at a time), y_{-1} = y_0,
/// y*_{-1} = y*_0, u_{-1} = 0; or, forward, y*'_k = (y*_{k+1} - y*_k) / h from the whole reference given at
/// construction, the backward difference at its last sample.
class IpiController final : public Controller {
 public:
  /// `reference_ahead`: y*_0..y*_N as the columns of a dim x (N + 1) matrix, needed (and only taken) when the
  /// derivative is forward; std::invalid_argument when it is missing, of another dimension or not finite.
  IpiController(std::size_t dim, IpiParams params, Eigen::MatrixXd reference_ahead = {});
  [[nodiscard]] std::string_view name() const override { return "ipi"; }
  [[nodiscard]] const IpiParams& params() const { return params_; }

 protected:
  void compute(std::int64_t k, std::span<const double> reference, std::span<const double> measurement,
               std::span<double> u) override;
  void reset_state() override;

 private:
  IpiParams params_;
  Eigen::MatrixXd ahead_;  // forward: y*_0..y*_N
  std::vector<double> y_prev_, r_prev_, u_prev_, e_sum_;
  bool started_ = false;
};

}  // namespace pma
