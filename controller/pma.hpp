#pragma once

#include <vector>

#include "controller/controller.hpp"

namespace pma {

/// One axis's para-model gains {K_p, K_i, k_alpha, k_beta} (SPEC section 2).
struct PmaGains {
  double kp = 1.0;
  double ki = 20.0;
  double k_alpha = 100.0;
  double k_beta = 0.1;
  friend bool operator==(const PmaGains&, const PmaGains&) = default;
};

/// s_k in exp(-k_beta s_k): the paper's step index (default) or the author's code's time t_k = k h.
enum class PmaDecayClock { step, time };
/// How S_k integrates eps: Riemann sum (default) or trapezoidal rule.
enum class IntegralRule { riemann, trapezoidal };

struct PmaParams {
  /// One entry for every axis, or exactly one entry that applies to all axes.
  std::vector<PmaGains> gains{PmaGains{}};
  double h = 0.01;
  PmaDecayClock decay_clock = PmaDecayClock::step;
  IntegralRule integral = IntegralRule::riemann;
  /// u_k is divided by this (> 0).
  double output_scale = 1.0;
  /// 0: u_k from xi_k (default). 1: the literal reading, u_k from xi_{k-1} and xi*_k, with u_0 = 0.
  int measurement_delay = 0;
};

/// The para-model agent (SPEC section 2), one decoupled SISO loop per axis, y = xi_j, eps_k = y*_k - y_k:
///     S_k = S_{k-1} + h K_i eps_k                              (Riemann; trapezoid: h K_i (eps_k + eps_{k-1}) / 2)
///     U_k = U_{k-1} + K_p (k_alpha exp(-k_beta s_k) - y_k)
///     u_k = S_k U_k / output_scale,                              S_{-1} = U_{-1} = 0, eps_{-1} = 0.
class PmaController final : public Controller {
 public:
  /// Throws std::invalid_argument for dim 0, a gains list of another size than 1 or dim, a non-finite gain,
  /// h or output_scale not finite and > 0, or a measurement delay other than 0 or 1.
  PmaController(std::size_t dim, PmaParams params);

  [[nodiscard]] std::string_view name() const override { return "pma"; }
  [[nodiscard]] const PmaParams& params() const { return params_; }

  /// Replaces the gains (tunable at runtime); the next update uses them, the internal states S and U are kept.
  /// Validated as in the constructor; on error nothing changes.
  void set_gains(std::vector<PmaGains> gains);

 protected:
  void compute(std::int64_t k, std::span<const double> reference, std::span<const double> measurement,
               std::span<double> u) override;
  void reset_state() override;

 private:
  static std::vector<PmaGains> expand_gains(std::vector<PmaGains> gains, std::size_t dim);

  PmaParams params_;
  std::vector<PmaGains> axis_gains_;  // always dim() entries
  std::vector<double> s_;             // S_{k-1}
  std::vector<double> u_internal_;    // U_{k-1}
  std::vector<double> eps_prev_;      // eps_{k-1}, for the trapezoidal rule
  std::vector<double> y_prev_;        // xi_{k-1}, for measurement_delay 1
  bool have_prev_ = false;
};

}  // namespace pma
