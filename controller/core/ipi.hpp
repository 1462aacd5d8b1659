#pragma once

#include <vector>

#include "controller/core/controller.hpp"

namespace pma {

struct IpiParams {
  double alpha = 1.0;  ///< the ultra-local model's input gain (non-zero)
  double kp = 10.0;
  double ki = 0.0;
  double h = 0.01;
};

/// Intelligent PI of model-free control (Fliess & Join; docs/math.md §4), per axis, ultra-local model
/// y' = F + alpha u, e = y - y*:
///     F_hat_k = (y_k - y_{k-1}) / h - alpha u_{k-1}
///     u_k = -(F_hat_k - y*'_k + K_P e_k + K_I sum_{i<=k} e_i h) / alpha
/// with y*'_k = (y*_k - y*_{k-1}) / h (the reference arrives one sample at a time) and y_{-1} = y_0,
/// y*_{-1} = y*_0, u_{-1} = 0.
class IpiController final : public Controller {
 public:
  IpiController(std::size_t dim, IpiParams params);
  [[nodiscard]] std::string_view name() const override { return "ipi"; }
  [[nodiscard]] const IpiParams& params() const { return params_; }

 protected:
  void compute(std::int64_t k, std::span<const double> reference, std::span<const double> measurement,
               std::span<double> u) override;
  void reset_state() override;

 private:
  IpiParams params_;
  std::vector<double> y_prev_, r_prev_, u_prev_, e_sum_;
  bool started_ = false;
};

}  // namespace pma
