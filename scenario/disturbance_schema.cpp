// The disturbances' parameter table (docs/math.md §5): one event of `disturbances:`, its window and its profile.
#include "scenario/schemas.hpp"

namespace pma {
namespace {

using schema::Access;
using schema::Length;
using schema::Range;

/// The profile's name as the core names it (profile_name), so the file and the core cannot disagree.
template <class P>
schema::Alternative<DisturbanceProfile> profile(schema::Table<P> table) {
  return schema::alternative<DisturbanceProfile>(std::string(profile_name(DisturbanceProfile(P{}))), std::move(table));
}

schema::Table<LinearProfile> linear_table() {
  schema::Table<LinearProfile> t("linear", "d_0 = initial, d_j = increment + d_{j-1} (the paper's case 1).");
  t.number("initial", &LinearProfile::initial).describe("d_0");
  t.number("increment", &LinearProfile::increment).describe("added at every step of the window");
  return t;
}

schema::Table<LogProfile> log_table() {
  schema::Table<LogProfile> t("log", "d_0 = initial, d_j = ln(d_{j-1}) (the paper's case 2).");
  t.number("initial", &LogProfile::initial).describe("d_0");
  t.choice("semantics", &LogProfile::semantics, {{"abs", LogSemantics::abs}, {"strict", LogSemantics::strict}})
      .describe("abs: ln|d_{j-1}|; strict: the log of a negative number is refused");
  return t;
}

schema::Table<StepProfile> step_table() {
  schema::Table<StepProfile> t("step", "d_j = amplitude over the whole window.");
  t.number("amplitude", &StepProfile::amplitude).describe("the value");
  return t;
}

schema::Table<PulseProfile> pulse_table() {
  schema::Table<PulseProfile> t("pulse", "d_j = amplitude when (j mod period_steps) < width_steps, else 0.");
  t.number("amplitude", &PulseProfile::amplitude).describe("the value inside a pulse");
  t.integer("width_steps", &PulseProfile::width_steps).describe("steps of each pulse, 1 .. period_steps");
  t.integer("period_steps", &PulseProfile::period_steps).describe("steps from one pulse to the next");
  return t;
}

schema::Table<RampProfile> ramp_table() {
  schema::Table<RampProfile> t("ramp", "d_j = offset + slope j h.");
  t.number("slope", &RampProfile::slope).describe("the slope").unit("1/s");
  t.number("offset", &RampProfile::offset).describe("d_0");
  return t;
}

schema::Table<SinusoidProfile> sinusoid_table() {
  schema::Table<SinusoidProfile> t("sinusoid",
                                   "d_k = amplitude sin(2 pi frequency_hz t_k + phase), on the absolute time t_k.");
  t.number("amplitude", &SinusoidProfile::amplitude).describe("the amplitude");
  t.number("frequency_hz", &SinusoidProfile::frequency_hz).describe("the frequency").unit("Hz");
  t.number("phase", &SinusoidProfile::phase).describe("the phase at t = 0").unit("rad");
  return t;
}

schema::Table<NoiseProfile> noise_table() {
  schema::Table<NoiseProfile> t("noise", "White Gaussian noise, independent per axis and step, the same for a seed.");
  t.number("stddev", &NoiseProfile::stddev).describe("the standard deviation").range(Range::at_least(0.0));
  t.integer("seed", &NoiseProfile::seed).describe("the generator's seed");
  return t;
}

schema::Table<DisturbanceSpec> make_disturbance_table() {
  schema::Table<DisturbanceSpec> t("disturbances[i]",
                                   "One event; the values of every event add up, d = 0 outside their windows.");
  t.variant("profile", &DisturbanceSpec::profile,
            {profile(linear_table()), profile(log_table()), profile(step_table()), profile(pulse_table()),
             profile(ramp_table()), profile(sinusoid_table()), profile(noise_table()),
             profile(schema::Table<ValuesProfile>("values", "Row j of the CSV file `path` applies at window step j."))})
      .describe("the shape d_j of the disturbance")
      .required();
  t.vector("window", Access<DisturbanceSpec, Eigen::VectorXd>(
                         [](const DisturbanceSpec& d) { return Eigen::VectorXd(Eigen::Vector2d(d.t_alpha, d.t_beta)); },
                         [](DisturbanceSpec& d, Eigen::VectorXd w) {
                           d.t_alpha = w[0];
                           d.t_beta = w[1];
                         }))
      .describe("[t_alpha, t_beta], decided on integer steps (docs/math.md §5)")
      .unit("s")
      .required()
      .length(Length::fixed(2))
      .check([](const DisturbanceSpec& d) { return d.t_alpha >= 0.0 && d.t_alpha < d.t_beta; },
             "[t_alpha, t_beta] with 0 <= t_alpha < t_beta");
  t.choice("window_mode", &DisturbanceSpec::window_mode,
           {{"strict", WindowMode::strict}, {"inclusive", WindowMode::inclusive}})
      .describe("strict: t_alpha < t_k < t_beta; inclusive: t_alpha <= t_k <= t_beta");
  t.axes("axes", &DisturbanceSpec::axes).describe("the axes disturbed").written_when([](const DisturbanceSpec& d) {
    return !d.axes.empty();
  });
  t.path("path", &DisturbanceSpec::values_file)
      .describe("a CSV with 1 column (every axis) or d columns")
      .only_when(
          [](const DisturbanceSpec& d) { return std::holds_alternative<ValuesProfile>(d.profile) && !d.carried; },
          "profile values only, without rows");
  t.documented(schema::FieldDoc{"rows", "list of lists of 1 or d numbers", "", false, "finite", "",
                                "profile values only: the rows of path as data, as a START carries them "
                                "(docs/dds.md, \"START\")"});
  return t;
}

}  // namespace

const schema::Table<DisturbanceSpec>& disturbance_table() {
  static const schema::Table<DisturbanceSpec> table = make_disturbance_table();
  return table;
}

}  // namespace pma
