#include "sim/episode.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace pma {
namespace {

bool within_bound(std::span<const double> xi, double bound) {
  for (const double x : xi) {
    if (!(std::abs(x) <= bound)) return false;  // also false for NaN
  }
  return true;
}

}  // namespace

EpisodeResult run_episode(DsPlant& plant, Controller& controller, const Eigen::MatrixXd& reference,
                          const DisturbanceSchedule& disturbances, const Eigen::VectorXd& target,
                          const EpisodeOptions& options) {
  const std::size_t n = plant.dim();
  const auto d = static_cast<Eigen::Index>(n);
  if (controller.dim() != n || reference.rows() != d || disturbances.dim() != n ||
      target.size() != d) {
    throw std::invalid_argument("run_episode: dimension mismatch (plant " + std::to_string(n) + ", controller " +
                                std::to_string(controller.dim()) + ", reference " + std::to_string(reference.rows()) +
                                ", disturbances " + std::to_string(disturbances.dim()) + ", target " +
                                std::to_string(target.size()) + ")");
  }
  if (reference.cols() < 1) throw std::invalid_argument("run_episode: the reference has no sample");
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
  Eigen::VectorXd u = Eigen::VectorXd::Zero(d);
  Eigen::VectorXd dist = Eigen::VectorXd::Zero(d);
  const bool disturbed = !disturbances.empty();

  std::int64_t k = 0;
  for (;; ++k) {
    const std::span<const double> xi = plant.state();
    const std::span<const double> ref{reference.col(k).data(), n};
    metrics.add(k, xi, ref);
    if (options.record) result.trajectory.xi.col(k) = Eigen::Map<const Eigen::VectorXd>(xi.data(), d);
    if (k == last) break;
    controller.update(k, ref, xi, {u.data(), n});
    if (disturbed) disturbances.value(k, {dist.data(), n});
    if (options.record) {
      result.trajectory.u.col(k) = u;
      result.trajectory.d.col(k) = dist;
    }
    if (!plant.step({u.data(), n}, {dist.data(), n}) || !within_bound(plant.state(), options.divergence_bound)) {
      result.diverged = true;
      result.diverged_at = k + 1;
      break;
    }
  }
  if (options.record && result.diverged) {
    const Eigen::Index kept = k + 1;
    result.trajectory.xi.conservativeResize(d, kept);
    result.trajectory.reference.conservativeResize(d, kept);
    result.trajectory.u.conservativeResize(d, kept);
    result.trajectory.d.conservativeResize(d, kept);
  }
  result.metrics = metrics.result();
  result.controller_faults = controller.fault_count();
  return result;
}

}  // namespace pma
