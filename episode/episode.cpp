#include "episode/episode.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <optional>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include "controller/core/pma.hpp"
#include "plant/core/gmr_ds.hpp"
#include "plant/core/linear_ds.hpp"

namespace pma {
namespace {

/// Whether the metric sums are still numbers (docs/math.md §6). With a large divergence bound a finite state can
/// overflow |e|^2 or |xi - xi_f|^2; the other sums are bounded by these three (sum_abs and max_error by sum_sq, each
/// axis's sum by sum_sq, since adding non-negative numbers is monotone in floating point).
bool sums_finite(const MetricsSums& m) {
  return std::isfinite(m.sum_sq) && std::isfinite(m.sum_t_abs) && std::isfinite(m.last_final_sq);
}

bool metrics_finite(const Metrics& m) {
  bool finite = std::isfinite(m.ise) && std::isfinite(m.iae) && std::isfinite(m.itae) && std::isfinite(m.final_error) &&
                std::isfinite(m.max_error);
  for (const double x : m.ise_axis) finite = finite && std::isfinite(x);
  return finite;
}

void copy_to_column(const double* from, std::size_t n, Eigen::MatrixXd& to, std::int64_t k) {
  double* col = to.col(k).data();
  for (std::size_t i = 0; i < n; ++i) col[i] = from[i];
}

/// The closed loop of run_episode (see episode.hpp), the only copy, for every step policy. A policy provides:
///     dim()              d
///     state()            xi_k, d values
///     observe(k, ref)    metrics += (xi_k, xi*_k); false, the metrics as before, when a checking policy finds
///                        them no longer finite (the run then diverges at k)
///     control(k, ref)    u_k = controller(k, xi*_k, xi_k), with the non-finite hold
///     command()          u_k, d values
///     disturbance()      where d_k is written, d values (0 when nothing is written)
///     advance()          xi_{k+1} = plant(xi_k, u_k, d_k); false when xi_{k+1} is not finite or out of bound
/// kRecord (EpisodeOptions::record) and kDisturbed (a non-empty schedule) are decided once per episode, so that a
/// step checks neither. Returns the last step observed: N, or the step before the one that diverged (-1 when the
/// first sample already overflows the metrics).
template <bool kRecord, bool kDisturbed, class Policy>
std::int64_t closed_loop(Policy& p, const Eigen::MatrixXd& reference, const DisturbanceSchedule& disturbances,
                         EpisodeResult& result) {
  const std::size_t n = p.dim();
  const std::int64_t last = reference.cols() - 1;
  for (std::int64_t k = 0;; ++k) {
    const double* ref = reference.col(k).data();
    if (!p.observe(k, ref)) {
      result.diverged = true;
      result.diverged_at = k;
      return k - 1;
    }
    if constexpr (kRecord) copy_to_column(p.state(), n, result.trajectory.xi, k);
    if (k == last) return k;
    p.control(k, ref);
    if constexpr (kDisturbed) disturbances.value(k, {p.disturbance(), n});
    if constexpr (kRecord) {
      copy_to_column(p.command(), n, result.trajectory.u, k);
      copy_to_column(p.disturbance(), n, result.trajectory.d, k);
    }
    if (!p.advance()) {
      result.diverged = true;
      result.diverged_at = k + 1;
      return k;
    }
  }
}

/// Calls f(std::bool_constant<record>{}, std::bool_constant<disturbed>{}): the loop's shape, chosen once.
template <class F>
std::int64_t with_shape(bool record, bool disturbed, F&& f) {
  if (record) return disturbed ? f(std::true_type{}, std::true_type{}) : f(std::true_type{}, std::false_type{});
  return disturbed ? f(std::false_type{}, std::true_type{}) : f(std::false_type{}, std::false_type{});
}

/// Any plant model, any controller: every part through its interface.
class GenericPolicy {
 public:
  /// check_metrics: observe() stops the run at the first sample whose metric sums are not finite, restoring them.
  GenericPolicy(DsPlant& plant, Controller& controller, MetricsAccumulator& metrics, double bound, bool check_metrics)
      : plant_(plant),
        controller_(controller),
        metrics_(metrics),
        bound_(bound),
        check_metrics_(check_metrics),
        n_(plant.dim()),
        u_(n_, 0.0),
        dist_(n_, 0.0),
        sum_sq_axis_before_(n_, 0.0) {}

  [[nodiscard]] std::size_t dim() const { return n_; }
  [[nodiscard]] const double* state() const { return plant_.state().data(); }
  bool observe(std::int64_t k, const double* ref) {
    if (!check_metrics_) {
      metrics_.add(k, plant_.state(), {ref, n_});
      return true;
    }
    const MetricsSums before = metrics_.sums();
    std::copy(metrics_.sum_sq_axis().begin(), metrics_.sum_sq_axis().end(), sum_sq_axis_before_.begin());
    metrics_.add(k, plant_.state(), {ref, n_});
    if (sums_finite(metrics_.sums())) return true;
    metrics_.restore(before, sum_sq_axis_before_);
    return false;
  }
  void control(std::int64_t k, const double* ref) { controller_.update(k, {ref, n_}, plant_.state(), u_); }
  [[nodiscard]] const double* command() const { return u_.data(); }
  [[nodiscard]] double* disturbance() { return dist_.data(); }
  bool advance() { return plant_.step(u_, dist_) && within_bound(plant_.state(), bound_); }

 private:
  DsPlant& plant_;
  Controller& controller_;
  MetricsAccumulator& metrics_;
  double bound_;
  bool check_metrics_;
  std::size_t n_;
  std::vector<double> u_;
  std::vector<double> dist_;
  std::vector<double> sum_sq_axis_before_;
};

/// f_hat of a LinearDs or a GmrDs with the dimension fixed at compile time, called without virtual dispatch.
template <std::size_t kD>
struct LinearDsModel {
  LinearDsTables tables;
  void operator()(const double* xi, double* xi_dot) const { linear_ds_kernel<kD>(tables, xi, xi_dot); }
};
template <std::size_t kD>
struct GmrDsModel {
  GmrTables tables;
  void operator()(const double* xi, double* xi_dot) const { gmr_kernel<kD>(tables, xi, xi_dot); }
};

/// A PmaController (measurement delay 0) on a DsPlant whose model is known: the state of every part lives in this
/// object's fixed-size members for the run (copied in by the constructor, handed back by write_back), and every step
/// calls the inline laws the parts themselves use, in the same order, so the bits are those of GenericPolicy. The
/// object is a local of run_fast whose address, and its members', never leaves the loop (but for dist_, handed to
/// the schedule in the disturbed shapes): the compiler need not reload anything after a store or a call to exp.
template <std::size_t kD, class Model>
class PmaFastPolicy {
 public:
  PmaFastPolicy(DsPlant& plant, PmaController& controller, MetricsAccumulator& metrics, Model model, double bound)
      : plant_(plant),
        controller_(controller),
        metrics_(metrics),
        model_(model),
        config_(controller.step_config()),
        plant_h_(plant.h()),
        mu_(plant.mu()),
        metrics_h_(metrics.h()),
        bound_(bound),
        faults_(controller.fault_count()),
        sums_(metrics.sums()) {
    for (std::size_t i = 0; i < kD; ++i) {
      xi_[i] = plant.state()[i];
      gains_[i] = controller.axis_gains()[i];
      axes_[i] = controller.axis_states()[i];
      last_finite_[i] = controller.last_finite()[i];
      target_[i] = metrics.target()[static_cast<Eigen::Index>(i)];
      sum_sq_axis_[i] = metrics.sum_sq_axis()[i];
    }
  }

  [[nodiscard]] static constexpr std::size_t dim() { return kD; }
  [[nodiscard]] const double* state() const { return xi_.data(); }

  // Never stops the run: a run whose metrics end non-finite is run again by the checking GenericPolicy (run_episode),
  // which finds the sample; checking here would cost every run its speed.
  bool observe(std::int64_t k, const double* ref) {
    metrics_add(sums_, sum_sq_axis_.data(), target_.data(), metrics_h_, k, xi_.data(), ref, kD);
    return true;
  }

  // PmaController::compute, then Controller::update's hold, axis by axis (the axes are independent). Every axis's
  // exp first, so that no call interrupts the arithmetic after them and nothing has to be spilled around one.
  void control(std::int64_t k, const double* ref) {
    const double s = pma_decay_clock(config_, k);
    std::array<double, kD> decay;
    for (std::size_t i = 0; i < kD; ++i) decay[i] = pma_decay(gains_[i], s);
    bool held = false;
    for (std::size_t i = 0; i < kD; ++i) {
      u_[i] = pma_axis_step(gains_[i], config_, axes_[i], ref[i], xi_[i], decay[i]);
      held = hold_non_finite(u_[i], last_finite_[i]) || held;
    }
    if (held) ++faults_;
  }

  [[nodiscard]] const double* command() const { return u_.data(); }
  [[nodiscard]] double* disturbance() { return dist_.data(); }

  // DsPlant::step, then the bound check of GenericPolicy::advance.
  bool advance() {
    std::array<double, kD> xi_dot;
    model_(xi_.data(), xi_dot.data());
    bool finite = true;
    for (std::size_t i = 0; i < kD; ++i) {
      xi_[i] = euler_mu_step(mu_, plant_h_, xi_[i], xi_dot[i], u_[i], dist_[i]);
      finite = finite && std::isfinite(xi_[i]);
    }
    return finite && within_bound(xi_, bound_);
  }

  /// Hands the state back, so the parts end as GenericPolicy leaves them. Copies first: passing the members'
  /// addresses out would keep the compiler from holding them in registers during the run.
  void write_back() const {
    const std::array<double, kD> xi = xi_;
    const std::array<PmaAxisState, kD> axes = axes_;
    const std::array<double, kD> last_finite = last_finite_;
    const std::array<double, kD> sum_sq_axis = sum_sq_axis_;
    plant_.set_state(xi);
    controller_.restore_axis_states(axes);
    controller_.restore_hold(last_finite, faults_);
    metrics_.restore(sums_, sum_sq_axis);
  }

 private:
  DsPlant& plant_;
  PmaController& controller_;
  MetricsAccumulator& metrics_;
  Model model_;
  PmaStepConfig config_;
  double plant_h_;
  double mu_;
  double metrics_h_;
  double bound_;
  std::int64_t faults_;
  MetricsSums sums_;
  std::array<double, kD> xi_;
  std::array<PmaGains, kD> gains_;
  std::array<PmaAxisState, kD> axes_;
  std::array<double, kD> last_finite_;
  std::array<double, kD> target_;
  std::array<double, kD> sum_sq_axis_;
  std::array<double, kD> u_{};
  std::array<double, kD> dist_{};  // stays 0 unless the schedule writes it
};

/// Calls f(std::integral_constant<std::size_t, d>{}) for the dimensions the fast path is compiled for.
template <class F>
std::optional<std::int64_t> with_fixed_dim(std::size_t d, F&& f) {
  static_assert(kMaxFastPathDim == 3);
  switch (d) {
    case 1: return f(std::integral_constant<std::size_t, 1>{});
    case 2: return f(std::integral_constant<std::size_t, 2>{});
    case 3: return f(std::integral_constant<std::size_t, 3>{});
    default: return std::nullopt;
  }
}

template <std::size_t kD, class Model>
std::int64_t run_fast(DsPlant& plant, PmaController& controller, MetricsAccumulator& metrics, Model model,
                      const EpisodeOptions& options, const Eigen::MatrixXd& reference,
                      const DisturbanceSchedule& disturbances, EpisodeResult& result) {
  // One policy object per shape: only the disturbed shapes hand a member's address to the schedule.
  return with_shape(options.record, !disturbances.empty(), [&](auto record, auto disturbed) {
    PmaFastPolicy<kD, Model> policy(plant, controller, metrics, model, options.divergence_bound);
    const std::int64_t k = closed_loop<record(), disturbed()>(policy, reference, disturbances, result);
    policy.write_back();
    return k;
  });
}

/// The loop with PmaFastPolicy when fast_path_applies; nothing otherwise.
std::optional<std::int64_t> try_fast_path(DsPlant& plant, Controller& controller, MetricsAccumulator& metrics,
                                          const EpisodeOptions& options, const Eigen::MatrixXd& reference,
                                          const DisturbanceSchedule& disturbances, EpisodeResult& result) {
  if (!fast_path_applies(plant, controller, options)) return std::nullopt;
  auto& pma = dynamic_cast<PmaController&>(controller);
  if (const auto* linear = dynamic_cast<const LinearDs*>(&plant.model())) {
    return with_fixed_dim(plant.dim(), [&](auto dim) {
      return run_fast<dim()>(plant, pma, metrics, LinearDsModel<dim()>{linear->tables()}, options, reference,
                             disturbances, result);
    });
  }
  const auto& gmr = dynamic_cast<const GmrDs&>(plant.model());
  return with_fixed_dim(plant.dim(), [&](auto dim) {
    return run_fast<dim()>(plant, pma, metrics, GmrDsModel<dim()>{gmr.tables()}, options, reference, disturbances,
                           result);
  });
}

/// One episode from the parts' reset (see run_episode); check_metrics: the generic loop, stopping at the first sample
/// whose metric sums are not finite.
EpisodeResult run_once(DsPlant& plant, Controller& controller, const Eigen::MatrixXd& reference,
                       const DisturbanceSchedule& disturbances, const Eigen::VectorXd& target,
                       const EpisodeOptions& options, bool check_metrics) {
  const auto d = static_cast<Eigen::Index>(plant.dim());
  const std::int64_t last = reference.cols() - 1;

  plant.reset();
  controller.reset();
  MetricsAccumulator metrics(plant.h(), target);
  EpisodeResult result;
  if (options.record) {
    result.trajectory.xi.resize(d, last + 1);
    result.trajectory.reference = reference;
    result.trajectory.u.setZero(d, last + 1);
    result.trajectory.d.setZero(d, last + 1);
  }

  std::optional<std::int64_t> k;
  if (options.allow_fast_path && !check_metrics) {
    k = try_fast_path(plant, controller, metrics, options, reference, disturbances, result);
  }
  if (!k) {
    k = with_shape(options.record, !disturbances.empty(), [&](auto record, auto disturbed) {
      GenericPolicy policy(plant, controller, metrics, options.divergence_bound, check_metrics);
      return closed_loop<record(), disturbed()>(policy, reference, disturbances, result);
    });
  }

  if (options.record && result.diverged) {
    const Eigen::Index kept = *k + 1;
    result.trajectory.xi.conservativeResize(d, kept);
    result.trajectory.reference.conservativeResize(d, kept);
    result.trajectory.u.conservativeResize(d, kept);
    result.trajectory.d.conservativeResize(d, kept);
  }
  result.metrics = metrics.result();
  result.controller_faults = controller.fault_count();
  return result;
}

}  // namespace

bool fast_path_applies(const DsPlant& plant, const Controller& controller, const EpisodeOptions& options) {
  if (!options.allow_fast_path || plant.dim() == 0 || plant.dim() > kMaxFastPathDim) return false;
  const auto* pma = dynamic_cast<const PmaController*>(&controller);
  if (pma == nullptr || pma->params().measurement_delay != 0) return false;
  return dynamic_cast<const LinearDs*>(&plant.model()) != nullptr ||
         dynamic_cast<const GmrDs*>(&plant.model()) != nullptr;
}

EpisodeResult run_episode(DsPlant& plant, Controller& controller, const Eigen::MatrixXd& reference,
                          const DisturbanceSchedule& disturbances, const Eigen::VectorXd& target,
                          const EpisodeOptions& options) {
  const std::size_t n = plant.dim();
  const auto d = static_cast<Eigen::Index>(n);
  if (controller.dim() != n || reference.rows() != d || disturbances.dim() != n || target.size() != d) {
    throw std::invalid_argument("run_episode: dimension mismatch (plant " + std::to_string(n) + ", controller " +
                                std::to_string(controller.dim()) + ", reference " + std::to_string(reference.rows()) +
                                ", disturbances " + std::to_string(disturbances.dim()) + ", target " +
                                std::to_string(target.size()) + ")");
  }
  if (reference.cols() < 1) throw std::invalid_argument("run_episode: the reference has no sample");
  EpisodeResult result = run_once(plant, controller, reference, disturbances, target, options, false);
  if (metrics_finite(result.metrics)) return result;
  // Rare: a metric sum stopped being finite. The episode is deterministic, so the generic loop checking every sample
  // runs the same bits again and stops at that sample (docs/math.md §1).
  result = run_once(plant, controller, reference, disturbances, target, options, true);
  // Finite sums scaled by a step h > 1 can still overflow: never an `ok` run with an infinite metric, even without a
  // step to name.
  if (!metrics_finite(result.metrics)) result.diverged = true;
  return result;
}

}  // namespace pma
