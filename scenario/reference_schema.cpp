// The references' parameter tables (docs/math.md §3): the trajectory xi*_k the controller tracks.
#include <array>
#include <string_view>

#include "scenario/schemas.hpp"

namespace pma {
namespace {

using schema::Length;
using schema::Range;

constexpr std::array<std::string_view, 4> kReferenceTypes{"exact_ds", "minimum_jerk", "demonstration", "csv"};
static_assert(kReferenceTypes.size() == std::variant_size_v<ReferenceSpec>);

template <class A>
std::string type_of() {
  return std::string(kReferenceTypes[ReferenceSpec(A{}).index()]);
}

schema::Table<ExactDsReference> exact_ds_table() {
  schema::Table<ExactDsReference> t("exact DS", "r_{k+1} = mu r_k + h A (r_k - xi_f), r_0 = xi0.");
  t.matrix("a", &ExactDsReference::a)
      .describe("A of the exact DS f(xi) = A (xi - xi_f), Hurwitz")
      .default_text("the linear plant's a (required with a GMR plant)")
      .length(Length::dim());
  t.number("mu", &ExactDsReference::mu).describe("mu of the rollout's Euler step").range(Range::closed(0.0, 1.0));
  return t;
}

schema::Table<MinimumJerkReference> minimum_jerk_table() {
  schema::Table<MinimumJerkReference> t("minimum jerk",
                                        "xi0 + (xi_f - xi0)(10 s^3 - 15 s^4 + 6 s^5), s = min(t / T, 1).");
  t.number("duration", &MinimumJerkReference::duration)
      .describe("T, after which the reference holds the target")
      .unit("s")
      .range(Range::above(0.0))
      .default_text("t_final");
  return t;
}

/// The resampled reference as data, in place of the file it was made from: what a START carries.
schema::FieldDoc samples_doc() {
  return schema::FieldDoc{"samples",
                          "list of N + 1 lists of d numbers",
                          "",
                          false,
                          "finite",
                          "",
                          "xi*_k for k = 0..N in place of path, as a START carries it (docs/dds.md, \"START\")"};
}

schema::Table<DemonstrationReference> demonstration_table() {
  schema::Table<DemonstrationReference> t("demonstration", "One demonstration of a file, resampled to the step h.");
  t.path("path", &DemonstrationReference::path)
      .describe("a CSV (demo,t,x0..) or LASA .mat file")
      .only_when([](const DemonstrationReference& r) { return !r.carried; }, "without samples");
  t.integer("demo", &DemonstrationReference::demo).describe("which demonstration (an index below their number)");
  t.documented(samples_doc());
  return t;
}

schema::Table<CsvReference> csv_reference_table() {
  schema::Table<CsvReference> t("CSV", "A file with the columns t, x0 .. x{d-1}, resampled to the step h.");
  t.path("path", &CsvReference::path)
      .describe("the CSV file, t strictly increasing")
      .only_when([](const CsvReference& r) { return !r.carried; }, "without samples");
  t.documented(samples_doc());
  return t;
}

schema::Table<ReferenceSpec> make_reference_table() {
  schema::Table<ReferenceSpec> t("reference", "The trajectory xi*_k, k = 0..N, computed once when the scenario loads.");
  t.variant("type", schema::itself<ReferenceSpec>(),
            {schema::alternative<ReferenceSpec>(type_of<ExactDsReference>(), exact_ds_table()),
             schema::alternative<ReferenceSpec>(type_of<MinimumJerkReference>(), minimum_jerk_table()),
             schema::alternative<ReferenceSpec>(type_of<DemonstrationReference>(), demonstration_table()),
             schema::alternative<ReferenceSpec>(type_of<CsvReference>(), csv_reference_table())})
      .describe("how the reference is made");
  return t;
}

}  // namespace

const schema::Table<ReferenceSpec>& reference_table() {
  static const schema::Table<ReferenceSpec> table = make_reference_table();
  return table;
}

std::string reference_type(const ReferenceSpec& reference) { return std::string(kReferenceTypes[reference.index()]); }

}  // namespace pma
