// The top level of a scenario file: its name, timing, start and target; and every table in the file's order.
#include <cmath>

#include "scenario/schemas.hpp"

namespace pma {
namespace {

using schema::Length;
using schema::Range;

bool is_folder_name(const std::string& name) {
  return !name.empty() && name[0] != '.' &&
         name.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_.-") ==
             std::string::npos;
}

Scenario prototype() {
  Scenario s;
  s.target = Eigen::Vector2d(1.0, 0.6);  // the paper's sanity setup (docs/math.md §2): `{}` runs it
  s.plant = plant_table().prototype();
  return s;
}

schema::Table<Scenario> make_scenario_table() {
  constexpr const char* kTFinal = "a number > 0 with t_final / h <= 1e7 steps";
  schema::Table<Scenario> t("scenario", "The top level of a scenario file: one run of N = round(t_final / h) steps.",
                            prototype());
  t.string("name", &Scenario::name)
      .describe("names the run and its output folder")
      .default_text("the file's stem")
      .check([](const Scenario& s) { return is_folder_name(s.name); },
             "a name of letters, digits, '_', '-' and '.' (it names the output folder)");
  t.string("description", &Scenario::description).describe("free text");
  t.number("h", &Scenario::h)
      .describe("the step of the plant and the controller")
      .unit("s")
      .range(Range::above(0.0))
      .expected("a step > 0");
  t.number("t_final", &Scenario::t_final)
      .describe("the run's duration t_f, at most 1e7 steps")
      .unit("s")
      .range(Range::above(0.0))
      .expected(kTFinal)
      .check([](const Scenario& s) { return s.t_final / s.h <= 1e7; }, kTFinal)
      .check([](const Scenario& s) { return std::llround(s.t_final / s.h) >= 1; }, "at least one step of h");
  t.vector("target", &Scenario::target)
      .describe("xi_f; its length is the dimension d, 1 to 16")
      .defines_dim()
      .check([](const Scenario& s) { return s.target.size() <= 16; }, "a dimension of at most 16");
  t.vector("xi0", &Scenario::xi0,
           [](const schema::Context& ctx) {
             return Eigen::VectorXd(Eigen::VectorXd::Zero(static_cast<Eigen::Index>(ctx.dim)));
           })
      .describe("xi_0, the start")
      .default_text("0")
      .length(Length::dim());
  t.section("plant", "mapping", "the plant (below)");
  t.section("reference", "mapping", "the reference (below)");
  t.section("controller", "mapping", "the controller (below)");
  t.section("disturbances", "list of mappings", "disturbance events (below); none by default");
  return t;
}

}  // namespace

const schema::Table<Scenario>& scenario_table() {
  static const schema::Table<Scenario> table = make_scenario_table();
  return table;
}

std::vector<schema::TableDoc> scenario_parameter_docs() {
  schema::TableDoc plant = plant_table().doc("plant.");
  plant.sections.push_back(plant_safety_table().doc("plant.safety."));
  return {scenario_table().doc(), plant, reference_table().doc("reference."), controller_table().doc("controller."),
          disturbance_table().doc("disturbances[i].")};
}

}  // namespace pma
