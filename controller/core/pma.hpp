#pragma once

#include <cmath>
#include <cstdint>
#include <span>
#include <vector>

#include "controller/core/controller.hpp"

namespace pma {

/// One axis's para-model gains {K_p, K_i, k_alpha, k_beta} (docs/math.md §2).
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

/// What one PMA step needs besides the gains, derived once from PmaParams (PmaController::step_config()).
struct PmaStepConfig {
  double h = 0.01;
  /// s_k = k * clock_scale: 1 for PmaDecayClock::step (exact: k * 1.0 == k), h for PmaDecayClock::time.
  double clock_scale = 1.0;
  /// 1 / output_scale.
  double inv_scale = 1.0;
  IntegralRule integral = IntegralRule::riemann;
};

/// One axis's internal states: S_{k-1}, U_{k-1} and eps_{k-1} (the trapezoidal rule's memory).
struct PmaAxisState {
  double s = 0.0;
  double u_internal = 0.0;
  double eps_prev = 0.0;
  friend bool operator==(const PmaAxisState&, const PmaAxisState&) = default;
};

/// s_k of exp(-k_beta s_k): the step index k, or t_k = k h (PmaDecayClock).
inline double pma_decay_clock(const PmaStepConfig& c, std::int64_t k) { return static_cast<double>(k) * c.clock_scale; }

/// The decay term exp(-k_beta s_k) of one axis (docs/math.md §2), the input `decay` of pma_axis_step. Kept apart
/// so that a caller can make every axis's libm call first and then run the arithmetic with nothing to spill.
inline double pma_decay(const PmaGains& g, double s_k) { return std::exp(-g.k_beta * s_k); }

/// One step of one axis (docs/math.md §2), y = xi_j the measurement the law uses, eps_k = y*_k - y_k,
/// decay = pma_decay(g, s_k) = exp(-k_beta s_k):
///     S_k = S_{k-1} + h K_i eps_k                       (trapezoid: S_{k-1} + h K_i (eps_k + eps_{k-1}) / 2)
///     U_k = U_{k-1} + K_p (k_alpha decay - y_k)
///     returns u_k = S_k U_k / output_scale, and advances st to (S_k, U_k, eps_k).
/// The one implementation of the law: PmaController::compute and the episode runner's fast path both call it, so
/// they produce the same bits.
inline double pma_axis_step(const PmaGains& g, const PmaStepConfig& c, PmaAxisState& st, double reference, double y,
                            double decay) {
  const double eps = reference - y;
  st.s += c.integral == IntegralRule::trapezoidal ? c.h * g.ki * 0.5 * (eps + st.eps_prev) : c.h * g.ki * eps;
  st.u_internal += g.kp * (g.k_alpha * decay - y);
  st.eps_prev = eps;
  return st.s * st.u_internal * c.inv_scale;
}

/// The para-model agent (docs/math.md §2), one decoupled SISO loop per axis, y = xi_j, eps_k = y*_k - y_k:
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

  /// The per-step configuration pma_axis_step takes, derived from params().
  [[nodiscard]] const PmaStepConfig& step_config() const { return config_; }
  /// The gains of every axis (dim() entries: a single gain set of params() is repeated).
  [[nodiscard]] std::span<const PmaGains> axis_gains() const { return axis_gains_; }
  /// The internal states of every axis (dim() entries).
  [[nodiscard]] std::span<const PmaAxisState> axis_states() const { return axes_; }
  /// Replaces the internal states (dim() entries, else std::invalid_argument), e.g. after an episode runner stepped
  /// pma_axis_step in its own locals.
  void restore_axis_states(std::span<const PmaAxisState> states);

 protected:
  void compute(std::int64_t k, std::span<const double> reference, std::span<const double> measurement,
               std::span<double> u) override;
  void reset_state() override;

 private:
  static std::vector<PmaGains> expand_gains(std::vector<PmaGains> gains, std::size_t dim);

  PmaParams params_;
  PmaStepConfig config_;
  std::vector<PmaGains> axis_gains_;  // always dim() entries
  std::vector<PmaAxisState> axes_;    // always dim() entries
  std::vector<double> y_prev_;        // xi_{k-1}, for measurement_delay 1
  std::vector<double> ref_prev_;      // xi*_{k-1}, for measurement_delay 1
  bool have_prev_ = false;
};

}  // namespace pma
