// The plant's parameter tables (docs/math.md §1): the model f_hat (linear or GMR), the Euler step's mu, and the
// safety rules of a run over DDS (docs/dds.md, "Watchdog and safe command").
#include <array>
#include <cmath>
#include <string_view>

#include "scenario/schemas.hpp"

namespace pma {
namespace {

using schema::Length;
using schema::Range;

constexpr std::array<std::string_view, 2> kModelNames{"linear", "gmr"};
static_assert(kModelNames.size() == std::variant_size_v<PlantModelSpec>);

schema::Table<LinearDsSpec> linear_table() {
  // The paper's sanity setup (docs/math.md §2): the attractor (0.6, 0.2) away from the default target (1, 0.6).
  schema::Table<LinearDsSpec> t("linear DS", "f_hat(xi) = A (xi - xi_a).", LinearDsSpec{{}, Eigen::Vector2d(0.6, 0.2)});
  t.matrix("a", &LinearDsSpec::a,
           [](const schema::Context& ctx) {
             const auto d = static_cast<Eigen::Index>(ctx.dim);
             return Eigen::MatrixXd(-2.0 * Eigen::MatrixXd::Identity(d, d));
           })
      .describe("A, Hurwitz (every eigenvalue with a negative real part)")
      .default_text("-2 I")
      .length(Length::dim());
  t.vector("attractor", &LinearDsSpec::attractor)
      .describe("xi_a, where the open loop converges")
      .default_text("[0.6, 0.2] when d = 2, else required")
      .length(Length::dim());
  return t;
}

schema::Table<GmmFitOptions> gmm_fit_table() {
  schema::Table<GmmFitOptions> t("GMM fit", "Expectation-maximisation of the Gaussian mixture (docs/math.md §1).");
  t.integer("components", &GmmFitOptions::components)
      .describe("K, the mixture's components (fewer can remain)")
      .range(Range::closed(1.0, 256.0));
  t.integer("seed", &GmmFitOptions::seed).describe("seed of the k-means++ initialisation");
  t.number("regularization", &GmmFitOptions::regularization)
      .describe("added to every covariance diagonal, relative to trace(cov(data)) / D")
      .range(Range::above(0.0));
  t.integer("max_iterations", &GmmFitOptions::max_iterations)
      .describe("EM iterations at most")
      .range(Range::at_least(1.0));
  t.number("tolerance", &GmmFitOptions::tolerance)
      .describe("EM stops when the mean log-likelihood changes by at most this, relative")
      .range(Range::above(0.0));
  return t;
}

schema::Table<GmrDsSpec> gmr_table() {
  schema::Table<GmrDsSpec> t("GMR", "f_hat(xi) = E[xi_dot | xi] of a Gaussian mixture fitted to demonstrations.");
  t.embed(gmm_fit_table(), &GmrDsSpec::fit);
  t.path("demonstrations", &GmrDsSpec::demonstrations)
      .describe("a CSV (demo,t,x0..) or LASA .mat file of demonstrations")
      .only_when([](const GmrDsSpec& g) { return !g.fitted; }, "without fitted");
  t.documented(schema::FieldDoc{"fitted", "mapping", "", false, "dim, components: [{prior, mean, covariance}]", "",
                                "the fitted joint mixture in place of demonstrations, as a START carries it "
                                "(docs/dds.md, \"START\"); the fit keys then only record how it was fitted"});
  return t;
}

schema::Table<PlantSpec> make_plant_table() {
  schema::Table<PlantSpec> t("plant",
                             "xi_{k+1} = mu xi_k + h (f_hat(xi_k) + u_k + d_k), the modified forward Euler step.",
                             PlantSpec{linear_table().prototype(), 1.0, 1e6, {}});
  t.variant("model", &PlantSpec::model,
            {schema::alternative<PlantModelSpec>(std::string(kModelNames[0]), linear_table()),
             schema::alternative<PlantModelSpec>(std::string(kModelNames[1]), gmr_table())})
      .describe("the model f_hat the plant follows");
  t.number("mu", &PlantSpec::mu).describe("mu of the Euler step (1: plain Euler)").range(Range::closed(0.0, 1.0));
  t.number("divergence_bound", &PlantSpec::divergence_bound)
      .describe("a run diverges at the first state with a component above this in magnitude")
      .range(Range::above(0.0));
  t.section("safety", "mapping", "the safety rules of a run over DDS (below)");
  return t;
}

using runtime::CommandLimit;
using runtime::CommandLoss;
using runtime::PlantSafety;
using runtime::SafeCommandKind;

schema::Table<PlantSafety> make_safety_table() {
  schema::Table<PlantSafety> t("plant.safety",
                               "What the plant of a run over DDS does when its controller's commands stop or go out "
                               "of bounds (docs/dds.md, \"Watchdog and safe command\"); `pma simulate` ignores it.");
  t.integer("command_timeout_periods", &PlantSafety::command_timeout_periods)
      .describe("real time: ticks in a row without a command before the safe command is applied")
      .unit("periods")
      .range(Range::at_least(1.0));
  t.documented(schema::FieldDoc{"safe_command", "choice or list of d numbers", "zero", true, "zero, hold, [d numbers]",
                                "",
                                "what the plant applies then: u = 0, the last command, or this vector (within "
                                "u_max)"});
  t.choice("on_command_loss", &PlantSafety::on_command_loss,
           {{std::string(to_string(CommandLoss::abort)), CommandLoss::abort},
            {std::string(to_string(CommandLoss::degrade)), CommandLoss::degrade}})
      .describe(
          "abort: the run ends aborted at that tick; degrade: it goes on under the safe command until commands "
          "return");
  t.documented(schema::FieldDoc{"u_max", "number or list of d numbers", "none", false, "> 0", "",
                                "the bound |u_i| <= u_max_i on every command (one number: every axis)"});
  t.choice("u_limit", &PlantSafety::u_limit,
           {{std::string(to_string(CommandLimit::clip)), CommandLimit::clip},
            {std::string(to_string(CommandLimit::refuse)), CommandLimit::refuse}})
      .describe(
          "a command beyond u_max: clip it to the bound (counted), or reject it (counted; the last valid "
          "command stays)");
  return t;
}

nlohmann::json vector_json(const Eigen::VectorXd& v) {
  nlohmann::json j = nlohmann::json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) j.push_back(v[i]);
  return j;
}

}  // namespace

const schema::Table<PlantSpec>& plant_table() {
  static const schema::Table<PlantSpec> table = make_plant_table();
  return table;
}

const schema::Table<PlantSafety>& plant_safety_table() {
  static const schema::Table<PlantSafety> table = make_safety_table();
  return table;
}

void read_plant_safety(ConfigMap& m, PlantSafety& safety, schema::Context& ctx) {
  plant_safety_table().read(m, safety, ctx);
  const std::string d = std::to_string(ctx.dim);
  if (m.has("u_max")) {
    const std::string expected = "a number > 0, or a list of 1 or " + d + " numbers > 0";
    std::optional<double> one;
    try {
      one = m.number("u_max");
    } catch (const ConfigError&) {
    }
    if (one) {
      safety.u_max = Eigen::VectorXd::Constant(1, *one);
    } else {
      try {
        safety.u_max = m.vector("u_max");
      } catch (const ConfigError&) {
        m.fail("u_max", expected);
      }
    }
    m.require(safety.u_max.size() == 1 || safety.u_max.size() == static_cast<Eigen::Index>(ctx.dim), "u_max", expected);
    m.require((safety.u_max.array() > 0.0).all(), "u_max", expected);
  } else {
    m.allow("u_max");
  }
  if (m.has("safe_command")) {
    const std::string expected = "zero, hold, or a list of " + d + " finite numbers within u_max";
    std::optional<std::string> name;
    try {
      name = m.string("safe_command");
    } catch (const ConfigError&) {
    }
    if (name == to_string(SafeCommandKind::zero)) {
      safety.safe_command = SafeCommandKind::zero;
    } else if (name == to_string(SafeCommandKind::hold)) {
      safety.safe_command = SafeCommandKind::hold;
    } else if (name) {
      m.fail("safe_command", expected);
    } else {
      try {
        safety.safe_value = m.vector("safe_command", ctx.dim);
      } catch (const ConfigError&) {
        m.fail("safe_command", expected);
      }
      safety.safe_command = SafeCommandKind::value;
    }
  } else {
    m.allow("safe_command");
  }
  if (safety.safe_command == SafeCommandKind::value) {
    for (Eigen::Index i = 0; i < safety.safe_value.size() && safety.u_max.size() > 0; ++i) {
      const double bound = safety.u_max[safety.u_max.size() == 1 ? 0 : i];
      m.require(std::abs(safety.safe_value[i]) <= bound, "safe_command",
                "a safe command within u_max (entry " + std::to_string(i) + " is not)");
    }
  }
}

nlohmann::json plant_safety_to_json(const PlantSafety& safety) {
  nlohmann::json j = plant_safety_table().to_json(safety);
  j["safe_command"] = safety.safe_command == SafeCommandKind::value
                          ? vector_json(safety.safe_value)
                          : nlohmann::json(std::string(to_string(safety.safe_command)));
  if (safety.u_max.size() > 0) j["u_max"] = vector_json(safety.u_max);
  return j;
}

std::string model_name(const PlantModelSpec& model) { return std::string(kModelNames[model.index()]); }

}  // namespace pma
