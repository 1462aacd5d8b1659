#pragma once

#include <limits>
#include <vector>

#include "controller/core/controller.hpp"

namespace pma {

struct PidParams {
  double kp = 10.0;
  double ki = 0.0;
  double kd = 0.0;
  double u_min = -std::numeric_limits<double>::infinity();
  double u_max = std::numeric_limits<double>::infinity();
  double h = 0.01;
};

/// PID per axis on e = y* - y with output limits and anti-windup by conditional integration:
///     u = sat(K_p e_k + I_k + K_d (e_k - e_{k-1}) / h),  I_k = I_{k-1} + K_i h e_k,  e_{-1} = e_0,
/// where the integration step is undone when the output saturates and e_k pushes further into the limit.
class PidController final : public Controller {
 public:
  PidController(std::size_t dim, PidParams params);
  [[nodiscard]] std::string_view name() const override { return "pid"; }
  [[nodiscard]] const PidParams& params() const { return params_; }

 protected:
  void compute(std::int64_t k, std::span<const double> reference, std::span<const double> measurement,
               std::span<double> u) override;
  void reset_state() override;

 private:
  PidParams params_;
  std::vector<double> integral_, e_prev_;
  bool started_ = false;
};

}  // namespace pma
