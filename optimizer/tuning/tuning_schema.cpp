// The optimizer section's tables: one per options struct of optimizer/core, and the section itself.
#include <sstream>
#include <stdexcept>

#include "optimizer/tuning/schemas.hpp"

namespace pma::optimizer {
namespace {

using schema::Access;
using schema::Range;

std::string number_text(double x) {
  std::ostringstream s;
  s << x;
  return s.str();
}

std::vector<std::string> algorithm_names() {
  std::vector<std::string> names;
  for (const Algorithm a : all_algorithms()) names.emplace_back(to_string(a));
  return names;
}

std::optional<Algorithm> algorithm_of(const std::string& text) {
  try {
    return parse_algorithm(text);
  } catch (const std::invalid_argument&) {
    return std::nullopt;
  }
}

std::string name_of(const Algorithm& a) { return std::string(to_string(a)); }

schema::Table<StopCriteria> stop_table() {
  schema::Table<StopCriteria> t("stop criteria");
  t.integer("max_evaluations", &StopCriteria::max_evaluations)
      .describe("the evaluation budget")
      .range(Range::at_least(1.0));
  t.number("max_time", &StopCriteria::max_time_s)
      .describe("wall-time limit, 0: none")
      .unit("s")
      .range(Range::at_least(0.0));
  t.number("f_rel_tol", &StopCriteria::f_rel_tol)
      .describe("a step counts as progress only if it lowers f by more than f_rel_tol |f|")
      .range(Range::at_least(0.0));
  t.number("x_rel_tol", &StopCriteria::x_rel_tol)
      .describe("the smallest step, as a fraction of each parameter's (log) range")
      .range(Range::open(0.0, 1.0));
  return t;
}

schema::Table<Parameter> parameter_table() {
  schema::Table<Parameter> t("a tuned gain", "Its name and bounds; the gains not listed keep the scenario's values.");
  std::vector<std::pair<std::string, std::string>> gains;
  for (const PmaGainInfo& g : kPmaGains) gains.emplace_back(g.key, g.key);
  t.choice("name", &Parameter::name, std::move(gains))
      .describe("the PMA gain (a tunable key of the controller)")
      .required();
  t.number("min", &Parameter::lower).describe("the lower bound").required();
  t.number("max", &Parameter::upper)
      .describe("the upper bound, above min")
      .required()
      .check([](const Parameter& p) -> std::optional<std::string> {
        if (p.upper > p.lower) return std::nullopt;
        return "a number > min (" + number_text(p.lower) + ")";
      });
  t.boolean("log", &Parameter::log)
      .describe("search log10 of the gain (then min > 0)")
      .check([](const Parameter& p) { return !p.log || p.lower > 0.0; },
             "a number > 0 for a log-scaled parameter (log: true)", "min");
  return t;
}

schema::Table<BfoOptions> bfo_table() {
  schema::Table<BfoOptions> t("BFO-style search",
                              "Wherever it runs: algorithm bfo, and each search of multistart_bfo.");
  t.number("initial_step", &BfoOptions::initial_step)
      .describe("Delta_0, a fraction of every parameter's (scaled) range")
      .range(Range::open_closed(0.0, 1.0));
  t.number("expand", &BfoOptions::expand).describe("Delta *= expand after a successful poll").range(Range::above(1.0));
  t.number("shrink", &BfoOptions::shrink)
      .describe("Delta *= shrink after a poll without success")
      .range(Range::open(0.0, 1.0));
  t.number("max_step", &BfoOptions::max_step).describe("Delta never exceeds this").range(Range::open_closed(0.0, 1.0));
  t.integer("inertia", &BfoOptions::inertia)
      .describe("the first poll direction is the mean of the last `inertia` successful steps")
      .range(Range::at_least(0.0));
  t.integer("stall_bases", &BfoOptions::stall_bases)
      .describe("failed bases at the smallest step before the search has converged")
      .range(Range::at_least(1.0));
  return t;
}

schema::Table<MultistartOptions> multistart_table() {
  schema::Table<MultistartOptions> t("multistart", "Algorithm multistart_bfo: exploration, then raced BFO searches.");
  t.integer("starts", &MultistartOptions::starts).describe("searches raced, at most").range(Range::at_least(1.0));
  t.integer("samples", &MultistartOptions::samples)
      .describe("Latin-hypercube exploration points (0: 6 per dimension, at most a third of the budget)")
      .range(Range::at_least(0.0));
  t.number("min_distance", &MultistartOptions::min_distance)
      .describe("a start closer than this to one already taken is skipped (unit cube, over sqrt(n))")
      .range(Range::closed_open(0.0, 1.0));
  t.integer("round_evaluations", &MultistartOptions::round_evaluations)
      .describe("evaluations of each search in the first race round (0: 10 per dimension)")
      .range(Range::at_least(0.0));
  return t;
}

schema::Table<NloptOptions> nlopt_table() {
  schema::Table<NloptOptions> t("NLopt", "The NLopt algorithms (LN_*, GN_*, G_MLSL_LDS).");
  t.number("initial_step", &NloptOptions::initial_step)
      .describe("the local solvers' initial step, a fraction of each parameter's range")
      .range(Range::open_closed(0.0, 1.0));
  t.parsed<Algorithm>("local_algorithm", &NloptOptions::local_algorithm, algorithm_of, name_of, algorithm_names())
      .describe("G_MLSL_LDS's local solver, an LN_* algorithm")
      .check([](const NloptOptions& o) { return is_nlopt_local(o.local_algorithm); },
             "a local NLopt solver (LN_SBPLX, LN_BOBYQA, LN_COBYLA, LN_NELDERMEAD)");
  t.integer("local_max_evaluations", &NloptOptions::local_max_evaluations)
      .describe("G_MLSL_LDS: evaluations per local search (0: max(20 n, max_evaluations / 10))")
      .range(Range::at_least(0.0));
  t.integer("population", &NloptOptions::population)
      .describe("GN_CRS2_LM and G_MLSL_LDS population (0: NLopt's default)")
      .range(Range::at_least(0.0));
  return t;
}

template <class V>
Access<TuningConfig, V> option(V OptimizerOptions::*member) {
  return Access<TuningConfig, V>([member](const TuningConfig& c) { return c.options.*member; },
                                 [member](TuningConfig& c, V v) { c.options.*member = std::move(v); });
}

schema::Table<TuningConfig> make_tuning_table() {
  schema::Table<TuningConfig> t("optimizer",
                                "`pma optimize`: the `optimizer:` section of a --config file, or of a campaign "
                                "(docs/tuning.md).",
                                default_tuning_config());
  t.parsed<Algorithm>("algorithm", option(&OptimizerOptions::algorithm), algorithm_of, name_of, algorithm_names())
      .describe("the solver, in any letter case");
  t.integer<std::uint64_t>("seed", option(&OptimizerOptions::seed))
      .describe("seeds every stochastic part of the search")
      .range(Range::at_least(0.0));
  t.embed(stop_table(), option(&OptimizerOptions::stop));
  t.number("failure_penalty", option(&OptimizerOptions::failure_penalty))
      .describe("the value of a diverging episode (recorded as failed)");
  schema::ListOptions<TuningConfig, Parameter> gains;
  gains.identity = [](const Parameter& p) { return p.name; };
  gains.identity_key = "name";
  gains.identity_expected = "a gain not listed before";
  t.list("parameters", parameter_table(),
         Access<TuningConfig, std::vector<Parameter>>(
             [](const TuningConfig& c) { return c.parameters; },
             [](TuningConfig& c, std::vector<Parameter> p) { c.parameters = std::move(p); }),
         gains)
      .describe("the gains tuned, each once; this list replaces the default one")
      .default_text("the four gains, log-scaled: kp [0.01, 100], ki [0.1, 2000], k_alpha [1, 1e4], k_beta [1e-3, 10]")
      .expected("a non-empty list of {name, min, max, log} (the gains to tune)");
  // multistart_bfo runs its searches with multistart.local: one `bfo:` mapping sets both, and is written from the
  // one that the algorithm uses.
  t.mapping("bfo", bfo_table(),
            Access<TuningConfig, BfoOptions>(
                [](const TuningConfig& c) {
                  return c.options.algorithm == Algorithm::multistart_bfo ? c.options.multistart.local : c.options.bfo;
                },
                [](TuningConfig& c, BfoOptions b) {
                  c.options.bfo = b;
                  c.options.multistart.local = b;
                }));
  t.mapping("multistart", multistart_table(), option(&OptimizerOptions::multistart));
  t.mapping("nlopt", nlopt_table(), option(&OptimizerOptions::nlopt));
  return t;
}

}  // namespace

const schema::Table<TuningConfig>& tuning_table() {
  static const schema::Table<TuningConfig> table = make_tuning_table();
  return table;
}

}  // namespace pma::optimizer
