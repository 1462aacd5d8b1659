// The controllers' parameter tables (docs/math.md §2, §4): one per law, binding the law's own Params struct.
#include <Eigen/Cholesky>
#include <array>
#include <cmath>
#include <stdexcept>
#include <string_view>

#include "scenario/gains_check.hpp"
#include "scenario/pma_gains.hpp"
#include "scenario/schemas.hpp"

namespace pma {
namespace {

using schema::Access;
using schema::Length;
using schema::Range;

// The file's names of the alternatives of ControllerSpec, in the variant's order.
constexpr std::array<std::string_view, 5> kControllerTypes{"pma", "clf", "ipi", "pid", "open_loop"};
static_assert(kControllerTypes.size() == std::variant_size_v<ControllerSpec>);

template <class A>
std::string type_of() {
  return std::string(kControllerTypes[ControllerSpec(A{}).index()]);
}

// The keys, descriptions and ranges are those of kPmaGains, the one list of the gains.
schema::Table<PmaGains> gains_table() {
  schema::Table<PmaGains> t("PMA gains", "One gain set {K_p, K_i, k_alpha, k_beta} (docs/math.md §2).");
  for (const PmaGainInfo& g : kPmaGains) {
    t.number(std::string(g.key), g.field).describe(std::string(g.describe)).tunable().range(g.allowed);
  }
  return t;
}

const schema::Table<PmaGains>& pma_gains_table() {
  static const schema::Table<PmaGains> table = gains_table();
  return table;
}

schema::Table<PmaParams> make_pma_table() {
  schema::Table<PmaParams> t("the para-model agent (PMA)",
                             "u_k = S_k U_k / output_scale, one loop per axis (docs/math.md §2).");
  // The shared gains are the keys of the controller mapping itself; per_axis entries start from them.
  t.embed(pma_gains_table(), Access<PmaParams, PmaGains>([](const PmaParams& p) { return p.gains.front(); },
                                                         [](PmaParams& p, PmaGains g) { p.gains = {g}; }));
  schema::ListOptions<PmaParams, PmaGains> per_axis;
  per_axis.prototype = [](const PmaParams& p) { return p.gains.front(); };
  per_axis.empty_keeps = true;
  const Access<PmaParams, std::vector<PmaGains>> every_axis(
      [](const PmaParams& p) { return p.gains; },
      [](PmaParams& p, std::vector<PmaGains> g) { p.gains = std::move(g); });
  t.list("per_axis", pma_gains_table(), every_axis, per_axis)
      .describe("one gain set per axis; a key left out takes the shared value")
      .default_text("the shared gains on every axis")
      .length(Length::dim())
      .expected("a list of {d} gain sets (one per axis)")
      .written_when([](const PmaParams& p) { return p.gains.size() > 1; });
  t.choice("decay_clock", &PmaParams::decay_clock, {{"step", PmaDecayClock::step}, {"time", PmaDecayClock::time}})
      .describe("s_k of exp(-k_beta s_k): the step index k (the paper's) or the time k h");
  t.choice("integral", &PmaParams::integral,
           {{"riemann", IntegralRule::riemann}, {"trapezoidal", IntegralRule::trapezoidal}})
      .describe("how S_k integrates eps: Riemann sum or trapezoidal rule");
  t.number("output_scale", &PmaParams::output_scale).describe("u_k is divided by it").range(Range::above(0.0));
  t.integer("measurement_delay", &PmaParams::measurement_delay)
      .describe("0: u_k from xi_k; 1: from xi_{k-1}, the paper's literal reading")
      .range(Range::closed(0.0, 1.0))
      .expected("0 or 1");
  return t;
}

/// The check ClfController makes of P, made where the key is read so that the error names the key.
bool symmetric_positive_definite(const Eigen::MatrixXd& p) {
  return p.allFinite() && p.isApprox(p.transpose()) && p.llt().info() == Eigen::Success;
}

schema::Table<ClfParams> clf_table() {
  schema::Table<ClfParams> t("control-Lyapunov-function stabilisation (CLF)",
                             "V = e^T P e, u keeps Vdot <= -rho (docs/math.md §4); drives xi to the target.");
  t.number("rho0", &ClfParams::rho0)
      .describe("rho0 of rho = rho0 (1 - exp(-kappa0 |e|^2)) |grad V|")
      .range(Range::at_least(0.0));
  t.number("kappa0", &ClfParams::kappa0).describe("kappa0 of rho").range(Range::at_least(0.0));
  t.matrix("p", &ClfParams::p,
           [](const schema::Context& ctx) {
             const auto d = static_cast<Eigen::Index>(ctx.dim);
             return Eigen::MatrixXd(Eigen::MatrixXd::Identity(d, d));
           })
      .describe("P of V = e^T P e")
      .default_text("I")
      .length(Length::dim())
      .check([](const ClfParams& c) { return symmetric_positive_definite(c.p); },
             "a symmetric positive definite matrix");
  t.boolean("rescale", &ClfParams::rescale)
      .describe("halve the commanded velocity until one Euler step decreases V (CLF-DM)");
  return t;
}

schema::Table<IpiParams> ipi_table() {
  schema::Table<IpiParams> t("intelligent PI (iPI)",
                             "Model-free control with the ultra-local model y' = F + alpha u (docs/math.md §4).");
  t.number("alpha", &IpiParams::alpha)
      .describe("alpha, the ultra-local model's input gain")
      .check([](const IpiParams& p) { return p.alpha != 0.0; }, "a non-zero number");
  // The error obeys e' = -K_P e - K_I integral(e) (docs/math.md §4): a negative gain makes it grow.
  t.number("kp", &IpiParams::kp).describe("K_P").range(Range::at_least(0));
  t.number("ki", &IpiParams::ki).describe("K_I").range(Range::at_least(0));
  t.choice("reference_derivative", &IpiParams::reference_derivative,
           {{"backward", ReferenceDerivative::backward}, {"forward", ReferenceDerivative::forward}})
      .describe("y*'_k: (y*_k - y*_{k-1}) / h, causal; or (y*_{k+1} - y*_k) / h, for a reference known ahead");
  return t;
}

schema::Table<PidParams> pid_table() {
  schema::Table<PidParams> t("PID", "Per axis on e = y* - y, with output limits and anti-windup (docs/math.md §4).");
  // u drives xi towards xi* only with gains >= 0 on e = y* - y (docs/math.md §4): a negative one is positive feedback.
  t.number("kp", &PidParams::kp).describe("K_p").range(Range::at_least(0));
  t.number("ki", &PidParams::ki).describe("K_i").range(Range::at_least(0));
  t.number("kd", &PidParams::kd).describe("K_d").range(Range::at_least(0));
  // The unbounded defaults are infinite, which a file cannot hold: they are left out of the resolved JSON.
  t.number("u_min", &PidParams::u_min)
      .describe("the lower output limit")
      .default_text("unbounded")
      .written_when([](const PidParams& p) { return std::isfinite(p.u_min); });
  t.number("u_max", &PidParams::u_max)
      .describe("the upper output limit")
      .default_text("unbounded")
      .check([](const PidParams& p) { return p.u_min < p.u_max; }, "a number above u_min")
      .written_when([](const PidParams& p) { return std::isfinite(p.u_max); });
  return t;
}

schema::Table<OpenLoopParams> open_loop_table() {
  return schema::Table<OpenLoopParams>("open loop", "u = 0: the plant follows f_hat alone (docs/math.md §4).");
}

schema::Table<ControllerSpec> make_controller_table() {
  schema::Table<ControllerSpec> t("controller", "The control law and its parameters.");
  t.variant("type", schema::itself<ControllerSpec>(),
            {schema::alternative<ControllerSpec>(type_of<PmaParams>(), pma_table()),
             schema::alternative<ControllerSpec>(type_of<ClfParams>(), clf_table()),
             schema::alternative<ControllerSpec>(type_of<IpiParams>(), ipi_table()),
             schema::alternative<ControllerSpec>(type_of<PidParams>(), pid_table()),
             schema::alternative<ControllerSpec>(type_of<OpenLoopParams>(), open_loop_table())})
      .describe("the control law");
  return t;
}

}  // namespace

const schema::Table<PmaParams>& pma_table() {
  static const schema::Table<PmaParams> table = make_pma_table();
  return table;
}

const schema::Table<ControllerSpec>& controller_table() {
  static const schema::Table<ControllerSpec> table = make_controller_table();
  return table;
}

std::string controller_type(const ControllerSpec& controller) {
  return std::string(kControllerTypes[controller.index()]);
}

void check_pma_gains(const Scenario& scenario, const std::vector<PmaGains>& gains) {
  const auto* params = std::get_if<PmaParams>(&scenario.controller);
  if (params == nullptr) {
    throw std::invalid_argument("the run's controller is " + controller_type(scenario.controller) + ", not pma");
  }
  // The number of sets and finite values, as the live controller checks them, without touching it.
  PmaController probe(scenario.dim(), *params);
  probe.set_gains(gains);
  schema::Context ctx;
  ctx.dim = scenario.dim();
  for (std::size_t i = 0; i < gains.size(); ++i) {
    if (const auto v = pma_gains_table().validate(gains[i], ctx)) {
      throw std::invalid_argument(
          v->message(gains.size() == 1 ? "controller." : "controller.per_axis." + std::to_string(i) + "."));
    }
  }
}

}  // namespace pma
