// The plant's parameter tables (docs/math.md §1): the model f_hat (linear or GMR) and the Euler step's mu.
#include <array>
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
      .describe("a CSV (demo,t,x0..) or LASA .mat file of demonstrations");
  return t;
}

schema::Table<PlantSpec> make_plant_table() {
  schema::Table<PlantSpec> t("plant",
                             "xi_{k+1} = mu xi_k + h (f_hat(xi_k) + u_k + d_k), the modified forward Euler step.",
                             PlantSpec{linear_table().prototype(), 1.0, 1e6});
  t.variant("model", &PlantSpec::model,
            {schema::alternative<PlantModelSpec>(std::string(kModelNames[0]), linear_table()),
             schema::alternative<PlantModelSpec>(std::string(kModelNames[1]), gmr_table())})
      .describe("the model f_hat the plant follows");
  t.number("mu", &PlantSpec::mu).describe("mu of the Euler step (1: plain Euler)").range(Range::closed(0.0, 1.0));
  t.number("divergence_bound", &PlantSpec::divergence_bound)
      .describe("a run diverges at the first state with a component above this in magnitude")
      .range(Range::above(0.0));
  return t;
}

}  // namespace

const schema::Table<PlantSpec>& plant_table() {
  static const schema::Table<PlantSpec> table = make_plant_table();
  return table;
}

std::string model_name(const PlantModelSpec& model) { return std::string(kModelNames[model.index()]); }

}  // namespace pma
