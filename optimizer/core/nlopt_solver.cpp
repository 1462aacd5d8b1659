#include "optimizer/core/nlopt_solver.hpp"

#include <nlopt.hpp>

#include <algorithm>
#include <cmath>
#include <exception>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace pma::optimizer {
namespace {

nlopt::algorithm to_nlopt(Algorithm a) {
  switch (a) {
    case Algorithm::ln_sbplx: return nlopt::LN_SBPLX;
    case Algorithm::ln_bobyqa: return nlopt::LN_BOBYQA;
    case Algorithm::ln_cobyla: return nlopt::LN_COBYLA;
    case Algorithm::ln_neldermead: return nlopt::LN_NELDERMEAD;
    case Algorithm::gn_direct_l: return nlopt::GN_DIRECT_L;
    case Algorithm::gn_crs2_lm: return nlopt::GN_CRS2_LM;
    case Algorithm::g_mlsl_lds: return nlopt::G_MLSL_LDS;
    case Algorithm::multistart_bfo:
    case Algorithm::bfo: break;
  }
  throw std::invalid_argument(std::string(to_string(a)) + " is not an NLopt algorithm");
}

/// What the callback hands back to run_nlopt: NLopt only sees a double, so the reason for stopping travels here.
struct CallbackState {
  Evaluator* evaluator = nullptr;
  nlopt::opt* opt = nullptr;
  std::optional<StopReason> budget;
  std::exception_ptr error;
};

double callback(unsigned n, const double* x, double* /*gradient: derivative-free only*/, void* data) {
  auto* state = static_cast<CallbackState*>(data);
  try {
    return state->evaluator->evaluate(std::span<const double>(x, n));
  } catch (const BudgetExhausted& e) {
    state->budget = e.reason();
  } catch (...) {
    state->error = std::current_exception();
  }
  state->opt->force_stop();
  return HUGE_VAL;
}

void configure_local(nlopt::opt& opt, const Evaluator& evaluator, double initial_step) {
  const std::size_t n = evaluator.space().dim();
  opt.set_lower_bounds(std::vector<double>(n, 0.0));
  opt.set_upper_bounds(std::vector<double>(n, 1.0));
  opt.set_xtol_abs(evaluator.stop().x_rel_tol);
  if (evaluator.stop().f_rel_tol > 0.0) opt.set_ftol_rel(evaluator.stop().f_rel_tol);
  opt.set_initial_step(initial_step);
}

}  // namespace

void validate(const NloptOptions& o) {
  if (!is_nlopt_local(o.local_algorithm)) {
    throw std::invalid_argument(
        "local_algorithm: expected a local NLopt solver (LN_SBPLX, LN_BOBYQA, LN_COBYLA, "
        "LN_NELDERMEAD), got " +
        std::string(to_string(o.local_algorithm)));
  }
  if (!(std::isfinite(o.initial_step) && o.initial_step > 0.0 && o.initial_step <= 1.0)) {
    throw std::invalid_argument("initial_step: expected a number in (0, 1]");
  }
  if (o.local_max_evaluations < 0) throw std::invalid_argument("local_max_evaluations: expected an integer >= 0");
}

StopReason run_nlopt(Algorithm algorithm, Evaluator& evaluator, std::span<const double> u0, const NloptOptions& o,
                     std::uint64_t seed) {
  validate(o);
  const std::size_t n = evaluator.space().dim();
  const auto n_u = static_cast<unsigned>(n);
  nlopt::opt opt(to_nlopt(algorithm), n_u);
  configure_local(opt, evaluator, o.initial_step);
  opt.set_maxeval(static_cast<int>(std::min<std::int64_t>(evaluator.remaining_evaluations(), 1 << 30)));
  if (evaluator.stop().max_time_s > 0.0) {
    opt.set_maxtime(std::max(evaluator.stop().max_time_s - evaluator.elapsed_s(), 1e-3));
  }
  if (o.population > 0) opt.set_population(o.population);
  if (algorithm == Algorithm::g_mlsl_lds) {
    nlopt::opt local(to_nlopt(o.local_algorithm), n_u);
    configure_local(local, evaluator, o.initial_step);
    const std::int64_t per_search =
        o.local_max_evaluations > 0
            ? o.local_max_evaluations
            : std::max<std::int64_t>(20 * static_cast<std::int64_t>(n), evaluator.stop().max_evaluations / 10);
    local.set_maxeval(static_cast<int>(std::min<std::int64_t>(per_search, 1 << 30)));
    opt.set_local_optimizer(local);
  }

  CallbackState state{&evaluator, &opt, std::nullopt, nullptr};
  opt.set_min_objective(callback, &state);
  nlopt::srand(seed);
  std::vector<double> x(u0.begin(), u0.end());
  for (double& v : x) v = std::clamp(v, 0.0, 1.0);
  double f = 0.0;
  nlopt::result result = nlopt::FAILURE;
  try {
    result = opt.optimize(x, f);
  } catch (const nlopt::forced_stop&) {
    if (state.error) std::rethrow_exception(state.error);
    return state.budget.value_or(StopReason::converged);
  } catch (const nlopt::roundoff_limited&) {
    return StopReason::converged;  // NLopt's "converged as far as rounding allows": the best point is still valid
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string(to_string(algorithm)) + ": NLopt refused the problem (" +
                                std::to_string(n) + " parameters): " + e.what());
  }
  if (state.error) std::rethrow_exception(state.error);
  if (state.budget) return *state.budget;
  switch (result) {
    case nlopt::MAXEVAL_REACHED: return StopReason::max_evaluations;
    case nlopt::MAXTIME_REACHED: return StopReason::max_time;
    default: return StopReason::converged;
  }
}

}  // namespace pma::optimizer
