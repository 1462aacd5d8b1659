/// @file
/// Steps per second of a full closed-loop episode (docs/math.md §1, 2 and 6): the library path (run_episode with a
/// DsPlant and a PmaController, metrics only, as the optimizer runs it) against the same mathematics written as one
/// straight loop over fixed-size arrays, for a LinearDs plant and for a GmrDs plant. Each pair's straight loop is
/// checked once, before timing, to reproduce the library's metrics; the binary ends with the ratio library/straight.
///
/// Both paths do, per step k = 0..N: metrics += (xi_k, xi*_k) (ISE, per-axis ISE, IAE, ITAE, max and final error);
/// if k < N: u_k = PMA(k, xi*_k, xi_k) with the non-finite hold, xi_{k+1} = xi_k + h (f_hat(xi_k) + u_k), then the
/// divergence check (every xi_j finite and |xi_j| <= bound).

#include <benchmark/benchmark.h>

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <map>
#include <memory>
#include <numbers>
#include <string>
#include <vector>

#include "controller/core/pma.hpp"
#include "disturb/core/disturbance_schedule.hpp"
#include "episode/episode.hpp"
#include "plant/core/demonstration.hpp"
#include "plant/core/ds_plant.hpp"
#include "plant/core/gmr_ds.hpp"
#include "plant/core/linear_ds.hpp"
#include "reference/reference.hpp"

namespace pma {
namespace {

constexpr std::size_t kDim = 2;
constexpr double kH = 0.01;
// t_f = 10 s: 1000 steps, so the per-episode set-up (reset, result allocation) is noise. Not longer: with s_k = k
// the decay term is gone after ~100 steps and U_k falls by about y_j a step, so near step 1050 U_0 changes sign and
// the loop leaves the target (ISE 0.0003 at 10 s, 2.5 at 12 s, 26 at 30 s); a benchmark should time a run that
// tracks, so set-up checks that this one ends near xi_f.
constexpr std::int64_t kSteps = 1000;
constexpr double kMaxFinalError = 0.01;
constexpr double kDivergenceBound = EpisodeOptions{}.divergence_bound;
constexpr PmaGains kGains{1.0, 20.0, 100.0, 0.1};
constexpr std::size_t kGmrComponents = 7;

/// What both paths produce; compared field by field before timing.
struct StraightMetrics {
  double ise = 0.0;
  std::array<double, kDim> ise_axis{};
  double iae = 0.0;
  double itae = 0.0;
  double final_error = 0.0;
  double max_error = 0.0;
  std::int64_t samples = 0;
  bool diverged = false;
};

/// The PMA, plant-independent part of the straight loop: per-axis gains (so exp(-k_beta k) is evaluated per axis,
/// as the library does with per-axis gains) and the episode data.
struct StraightCommon {
  std::array<double, kDim> kp, ki, k_alpha, k_beta;
  std::array<double, kDim> xi0, target;
  std::int64_t last;  // N
};

/// One straight episode over the reference (column-major d x (N+1), column k = xi*_k). `f` writes f_hat(xi) into
/// xi_dot; its type is known here, so the whole step inlines into one loop body.
template <typename Model>
StraightMetrics straight_episode(const StraightCommon& c, const double* reference, const Model& f) {
  std::array<double, kDim> xi = c.xi0;
  std::array<double, kDim> s{}, u_int{}, held{};
  std::array<double, kDim> sum_sq_axis{};
  double sum_sq = 0.0, sum_abs = 0.0, sum_t_abs = 0.0, max_error = 0.0, final_sq = 0.0;
  std::int64_t samples = 0;
  bool diverged = false;
  for (std::int64_t k = 0;; ++k) {
    const double* ref = reference + kDim * static_cast<std::size_t>(k);
    // docs/math.md §6, sample k: e = xi - xi*, and the distance to xi_f for the final error.
    double sq = 0.0, fsq = 0.0;
    for (std::size_t i = 0; i < kDim; ++i) {
      const double e = xi[i] - ref[i];
      sum_sq_axis[i] += e * e;
      sq += e * e;
      const double ef = xi[i] - c.target[i];
      fsq += ef * ef;
    }
    const double norm = std::sqrt(sq);
    sum_sq += sq;
    sum_abs += norm;
    sum_t_abs += static_cast<double>(k) * kH * norm;
    max_error = std::max(max_error, norm);
    final_sq = fsq;
    ++samples;
    if (k == c.last) break;

    // docs/math.md §2: S += h K_i eps; U += K_p (k_alpha exp(-k_beta k) - y); u = S U, never non-finite.
    const double sk = static_cast<double>(k);
    std::array<double, kDim> u;
    for (std::size_t i = 0; i < kDim; ++i) {
      const double eps = ref[i] - xi[i];
      s[i] += kH * c.ki[i] * eps;
      u_int[i] += c.kp[i] * (c.k_alpha[i] * std::exp(-c.k_beta[i] * sk) - xi[i]);
      u[i] = s[i] * u_int[i];
      if (std::isfinite(u[i])) {
        held[i] = u[i];
      } else {
        u[i] = held[i];
      }
    }

    // docs/math.md §1, plain Euler (mu = 1), no disturbance; then the divergence check of docs/math.md §6.
    std::array<double, kDim> xi_dot;
    f(xi, xi_dot);
    bool ok = true;
    for (std::size_t i = 0; i < kDim; ++i) {
      xi[i] += kH * (xi_dot[i] + u[i]);
      ok = ok && std::isfinite(xi[i]) && std::abs(xi[i]) <= kDivergenceBound;
    }
    if (!ok) {
      diverged = true;
      break;
    }
  }
  StraightMetrics m;
  m.ise = kH * sum_sq;
  for (std::size_t i = 0; i < kDim; ++i) m.ise_axis[i] = kH * sum_sq_axis[i];
  m.iae = kH * sum_abs;
  m.itae = kH * sum_t_abs;
  m.final_error = std::sqrt(final_sq);
  m.max_error = max_error;
  m.samples = samples;
  m.diverged = diverged;
  return m;
}

/// f(xi) = A (xi - xi_a) with A a 2 x 2 row-major array: the general product, not specialised to the diagonal A.
/// LinearDs sums 0 + a_i0 dx_0 + a_i1 dx_1; adding the leading 0 changes no bit, so this pair is bit-identical.
struct StraightLinear {
  std::array<double, kDim * kDim> a;
  std::array<double, kDim> attractor;
  void operator()(const std::array<double, kDim>& xi, std::array<double, kDim>& xi_dot) const {
    const double dx0 = xi[0] - attractor[0];
    const double dx1 = xi[1] - attractor[1];
    xi_dot[0] = a[0] * dx0 + a[1] * dx1;
    xi_dot[1] = a[2] * dx0 + a[3] * dx1;
  }
};

/// GMR (docs/math.md §1) from tables derived here from the joint mixture, independently of GmrDs's own tables:
///     log g_k = log pi_k - 0.5 log det S_x^k - d/2 log 2pi - 0.5 (xi - mu_x^k)^T (S_x^k)^-1 (xi - mu_x^k)
///     f_hat(xi) = sum_k exp(log g_k - max) (A_k xi + b_k) / sum_k exp(log g_k - max).
/// GmrDs uses the Cholesky form |L^-1 (xi - mu)|^2 and drops the constant -d/2 log 2pi (it cancels), so the two
/// agree to rounding, not bit for bit: the set-up check uses a relative tolerance of 1e-9 for this pair.
struct StraightGmr {
  std::array<double, kGmrComponents * kDim> mu_x;
  std::array<double, kGmrComponents * 3> s_inv;  // per component p00, p01, p11 of the symmetric (S_x)^-1
  std::array<double, kGmrComponents> log_norm;
  std::array<double, kGmrComponents * kDim * kDim> a;  // A_k row-major
  std::array<double, kGmrComponents * kDim> b;
  void operator()(const std::array<double, kDim>& xi, std::array<double, kDim>& xi_dot) const {
    std::array<double, kGmrComponents> log_g;
    double max_log = -std::numeric_limits<double>::infinity();
    for (std::size_t k = 0; k < kGmrComponents; ++k) {
      const double dx0 = xi[0] - mu_x[k * kDim];
      const double dx1 = xi[1] - mu_x[k * kDim + 1];
      const double* p = &s_inv[k * 3];
      const double maha = p[0] * dx0 * dx0 + 2.0 * p[1] * dx0 * dx1 + p[2] * dx1 * dx1;
      log_g[k] = log_norm[k] - 0.5 * maha;
      max_log = std::max(max_log, log_g[k]);
    }
    double total = 0.0, f0 = 0.0, f1 = 0.0;
    for (std::size_t k = 0; k < kGmrComponents; ++k) {
      const double w = std::exp(log_g[k] - max_log);
      total += w;
      const double* ak = &a[k * kDim * kDim];
      f0 += w * (b[k * kDim] + ak[0] * xi[0] + ak[1] * xi[1]);
      f1 += w * (b[k * kDim + 1] + ak[2] * xi[0] + ak[3] * xi[1]);
    }
    const double inv_total = 1.0 / total;
    xi_dot[0] = f0 * inv_total;
    xi_dot[1] = f1 * inv_total;
  }
};

StraightGmr straight_gmr_tables(const GaussianMixture& joint) {
  StraightGmr g{};
  const auto d = static_cast<Eigen::Index>(kDim);
  for (std::size_t k = 0; k < kGmrComponents; ++k) {
    const Eigen::VectorXd& mu = joint.means[k];
    const Eigen::MatrixXd& cov = joint.covariances[k];
    const double s00 = cov(0, 0), s01 = cov(0, 1), s11 = cov(1, 1);
    const double det = s00 * s11 - s01 * s01;
    const double p00 = s11 / det, p01 = -s01 / det, p11 = s00 / det;
    g.s_inv[k * 3] = p00;
    g.s_inv[k * 3 + 1] = p01;
    g.s_inv[k * 3 + 2] = p11;
    g.log_norm[k] = std::log(joint.weights[k]) - 0.5 * std::log(det) -
                    0.5 * static_cast<double>(kDim) * std::log(2.0 * std::numbers::pi);
    // A_k = S_dx S_x^-1, S_dx the lower-left block (row i of xi_dot, column j of xi).
    for (Eigen::Index i = 0; i < d; ++i) {
      const double c0 = cov(d + i, 0), c1 = cov(d + i, 1);
      const double a0 = c0 * p00 + c1 * p01;
      const double a1 = c0 * p01 + c1 * p11;
      g.a[k * 4 + static_cast<std::size_t>(i) * 2] = a0;
      g.a[k * 4 + static_cast<std::size_t>(i) * 2 + 1] = a1;
      g.b[k * kDim + static_cast<std::size_t>(i)] = mu[d + i] - (a0 * mu[0] + a1 * mu[1]);
    }
    g.mu_x[k * kDim] = mu[0];
    g.mu_x[k * kDim + 1] = mu[1];
  }
  return g;
}

/// One benchmarked configuration: the library objects, the straight loop's data, and the set-up check's verdict
/// (empty when the straight loop reproduces the library's metrics).
struct Case {
  std::shared_ptr<const DynamicalSystem> model;
  std::unique_ptr<DsPlant> plant;
  std::unique_ptr<PmaController> controller;
  Eigen::MatrixXd reference;
  DisturbanceSchedule none{kDim, kH};
  Eigen::VectorXd target;
  EpisodeOptions options{.record = false};
  StraightCommon common{};
  std::string error;
};

std::string relative_mismatch(const char* what, double library, double straight, double tolerance) {
  const double scale = std::max(std::abs(library), std::numeric_limits<double>::min());
  if (std::abs(library - straight) <= tolerance * scale) return {};
  char text[160];
  std::snprintf(text, sizeof text, "%s: library %.17g, straight %.17g (relative tolerance %g)", what, library, straight,
                tolerance);
  return text;
}

/// Compares every metric; returns the first mismatch, or empty.
std::string check_same(const EpisodeResult& lib, const StraightMetrics& st, double tolerance) {
  if (lib.diverged || st.diverged) return "the episode diverged; pick another horizon";
  if (lib.metrics.samples != kSteps + 1 || st.samples != kSteps + 1) return "wrong sample count";
  if (!(lib.metrics.final_error <= kMaxFinalError)) return "the episode does not end near the target";
  std::string e = relative_mismatch("ISE", lib.metrics.ise, st.ise, tolerance);
  for (std::size_t i = 0; e.empty() && i < kDim; ++i) {
    e = relative_mismatch("per-axis ISE", lib.metrics.ise_axis[i], st.ise_axis[i], tolerance);
  }
  if (e.empty()) e = relative_mismatch("IAE", lib.metrics.iae, st.iae, tolerance);
  if (e.empty()) e = relative_mismatch("ITAE", lib.metrics.itae, st.itae, tolerance);
  if (e.empty()) e = relative_mismatch("final error", lib.metrics.final_error, st.final_error, tolerance);
  if (e.empty()) e = relative_mismatch("max error", lib.metrics.max_error, st.max_error, tolerance);
  return e;
}

void init_case(Case& c, std::shared_ptr<const DynamicalSystem> model) {
  const Eigen::Vector2d target(1.0, 0.6);
  c.model = std::move(model);
  c.plant = std::make_unique<DsPlant>(c.model, kH, 1.0, Eigen::Vector2d::Zero());
  PmaParams params;
  params.gains = {kGains};
  params.h = kH;
  c.controller = std::make_unique<PmaController>(kDim, params);
  c.reference =
      exact_ds_reference(LinearDs(-2.0 * Eigen::MatrixXd::Identity(2, 2), target), Eigen::Vector2d::Zero(), kH, kSteps);
  c.target = target;
  for (std::size_t i = 0; i < kDim; ++i) {
    c.common.kp[i] = kGains.kp;
    c.common.ki[i] = kGains.ki;
    c.common.k_alpha[i] = kGains.k_alpha;
    c.common.k_beta[i] = kGains.k_beta;
    c.common.xi0[i] = 0.0;
    c.common.target[i] = target[static_cast<Eigen::Index>(i)];
  }
  c.common.last = kSteps;
}

EpisodeResult run_library(Case& c) {
  return run_episode(*c.plant, *c.controller, c.reference, c.none, c.target, c.options);
}

struct LinearCase : Case {
  StraightLinear straight{};
};

LinearCase& linear_case() {
  static LinearCase c = [] {
    LinearCase lc;
    const Eigen::Matrix2d a = -2.0 * Eigen::Matrix2d::Identity();
    const Eigen::Vector2d attractor(0.6, 0.2);
    init_case(lc, std::make_shared<const LinearDs>(a, attractor));
    lc.straight.a = {a(0, 0), a(0, 1), a(1, 0), a(1, 1)};
    lc.straight.attractor = {attractor[0], attractor[1]};
    // Same arithmetic in the same order as the library: expected bit-identical, checked to 1e-12.
    lc.error = check_same(run_library(lc), straight_episode(lc.common, lc.reference.data(), lc.straight), 1e-12);
    return lc;
  }();
  return c;
}

struct GmrCase : Case {
  StraightGmr straight{};
};

GmrCase& gmr_case() {
  static GmrCase c = [] {
    GmrCase gc;
    Eigen::Matrix2d a;
    a << -2.0, 1.0, -1.0, -3.0;
    const LinearDs demo_ds(a, Eigen::Vector2d(0.6, 0.2));
    const std::vector<Eigen::VectorXd> starts = {
        Eigen::Vector2d(0.0, 0.0), Eigen::Vector2d(1.0, 0.6), Eigen::Vector2d(-0.2, 0.4),  Eigen::Vector2d(0.4, -0.3),
        Eigen::Vector2d(1.2, 0.0), Eigen::Vector2d(0.5, 0.9), Eigen::Vector2d(-0.3, -0.2), Eigen::Vector2d(0.9, -0.2)};
    GmmFitOptions fit;
    fit.components = static_cast<int>(kGmrComponents);
    fit.seed = 1;
    auto model = std::make_shared<const GmrDs>(GmrDs::fit(rollout_demonstrations(demo_ds, starts, 0.01, 300), fit));
    init_case(gc, model);
    if (model->components() != kGmrComponents) {
      gc.error = "the fit kept " + std::to_string(model->components()) + " components, the straight loop needs " +
                 std::to_string(kGmrComponents);
      return gc;
    }
    gc.straight = straight_gmr_tables(model->mixture());
    gc.error = check_same(run_library(gc), straight_episode(gc.common, gc.reference.data(), gc.straight), 1e-9);
    return gc;
  }();
  return c;
}

void set_rate(benchmark::State& state) {
  state.counters["steps_per_s"] = benchmark::Counter(
      static_cast<double>(state.iterations()) * static_cast<double>(kSteps), benchmark::Counter::kIsRate);
}

template <typename C>
void library_bench(benchmark::State& state, C& c) {
  if (!c.error.empty()) {
    state.SkipWithError(c.error.c_str());
    return;
  }
  for (auto _ : state) {
    EpisodeResult r = run_library(c);
    benchmark::DoNotOptimize(r.metrics.ise);
  }
  set_rate(state);
}

template <typename C>
void straight_bench(benchmark::State& state, const C& c) {
  if (!c.error.empty()) {
    state.SkipWithError(c.error.c_str());
    return;
  }
  for (auto _ : state) {
    StraightMetrics m = straight_episode(c.common, c.reference.data(), c.straight);
    benchmark::DoNotOptimize(m);
    benchmark::ClobberMemory();  // the next episode must re-read its inputs
  }
  set_rate(state);
}

void BM_LibraryPmaLinear(benchmark::State& state) { library_bench(state, linear_case()); }
void BM_StraightPmaLinear(benchmark::State& state) { straight_bench(state, linear_case()); }
void BM_LibraryPmaGmr(benchmark::State& state) { library_bench(state, gmr_case()); }
void BM_StraightPmaGmr(benchmark::State& state) { straight_bench(state, gmr_case()); }

BENCHMARK(BM_LibraryPmaLinear);
BENCHMARK(BM_StraightPmaLinear);
BENCHMARK(BM_LibraryPmaGmr);
BENCHMARK(BM_StraightPmaGmr);

/// Forwards everything to the display reporter chosen by --benchmark_format and keeps each benchmark's steps/s:
/// the median aggregate when there are repetitions, else the median of the iteration runs.
class RateRecorder final : public benchmark::BenchmarkReporter {
 public:
  explicit RateRecorder(benchmark::BenchmarkReporter* display) : display_(display) {}

  bool ReportContext(const Context& context) override { return display_->ReportContext(context); }
  void Finalize() override { display_->Finalize(); }

  void ReportRuns(const std::vector<Run>& runs) override {
    display_->ReportRuns(runs);
    for (const Run& run : runs) {
      if (run.error_occurred) continue;
      const auto it = run.counters.find("steps_per_s");
      if (it == run.counters.end()) continue;
      Rates& r = rates_[run.run_name.function_name];
      if (run.run_type == Run::RT_Aggregate) {
        if (run.aggregate_name == "median") r.median = it->second.value;
      } else {
        r.iterations.push_back(it->second.value);
      }
    }
  }

  /// steps/s of a benchmark, or a negative value when it did not run.
  [[nodiscard]] double rate(const std::string& name) const {
    const auto it = rates_.find(name);
    if (it == rates_.end()) return -1.0;
    if (it->second.median >= 0.0) return it->second.median;
    std::vector<double> v = it->second.iterations;
    if (v.empty()) return -1.0;
    std::sort(v.begin(), v.end());
    const std::size_t n = v.size();
    return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
  }

 private:
  struct Rates {
    double median = -1.0;
    std::vector<double> iterations;
  };
  benchmark::BenchmarkReporter* display_;
  std::map<std::string, Rates> rates_;
};

void print_ratios(const RateRecorder& recorder, std::FILE* out) {
  struct Pair {
    const char* label;
    const char* library;
    const char* straight;
  };
  constexpr std::array<Pair, 2> pairs{
      {{"linear", "BM_LibraryPmaLinear", "BM_StraightPmaLinear"}, {"gmr", "BM_LibraryPmaGmr", "BM_StraightPmaGmr"}}};
  std::fprintf(out, "\nratio library/straight (median steps/s)\n");
  std::fprintf(out, "%-8s %16s %16s %8s\n", "plant", "library", "straight", "ratio");
  for (const Pair& p : pairs) {
    const double lib = recorder.rate(p.library);
    const double st = recorder.rate(p.straight);
    if (lib <= 0.0 || st <= 0.0) {
      std::fprintf(out, "%-8s %16s %16s %8s\n", p.label, "-", "-", "-");
      continue;
    }
    std::fprintf(out, "%-8s %16.4g %16.4g %8.3f\n", p.label, lib, st, lib / st);
  }
}

}  // namespace
}  // namespace pma

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::BenchmarkReporter* display = benchmark::CreateDefaultDisplayReporter();  // owned by the library
  pma::RateRecorder recorder(display);
  benchmark::RunSpecifiedBenchmarks(&recorder);
  // The table goes after the console table; with --benchmark_format=json|csv it goes to stderr, so stdout stays
  // machine-readable.
  const bool console = dynamic_cast<benchmark::ConsoleReporter*>(display) != nullptr;
  pma::print_ratios(recorder, console ? stdout : stderr);
  benchmark::Shutdown();
  return 0;
}
