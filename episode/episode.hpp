#pragma once
/// @file
/// The in-process closed loop: one episode of plant, controller, reference and disturbances, with no DDS and no
/// I/O. `pma simulate`, the optimizer's in-process backend and the lockstep DDS loop all follow this order.

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <optional>

#include "controller/core/controller.hpp"
#include "disturb/core/disturbance_schedule.hpp"
#include "metrics/metrics.hpp"
#include "metrics/trajectory.hpp"
#include "plant/core/ds_plant.hpp"

namespace pma {

struct EpisodeOptions {
  /// A state with some |xi_j| above this counts as diverged (docs/math.md §6).
  double divergence_bound = 1e6;
  /// Keep the per-step trajectory (the optimizer turns it off: metrics only).
  bool record = true;
  /// Lets run_episode use its concrete-type loop when the parts allow it (see run_episode). Both loops give the same
  /// bits; false forces the generic one (for the tests that check exactly that).
  bool allow_fast_path = true;
};

struct EpisodeResult {
  Metrics metrics;
  Trajectory trajectory;  ///< empty unless EpisodeOptions::record
  bool diverged = false;
  /// The first step whose state was non-finite or out of bound, or whose sample made a metric non-finite.
  std::optional<std::int64_t> diverged_at;
  std::int64_t controller_faults = 0;
};

/// Runs k = 0..N with N = reference.cols() - 1, resetting plant and controller first:
///     observe xi_k; metrics += (xi_k, xi*_k); if k < N: u_k = controller(k, xi*_k, xi_k), d_k = schedule(k),
///     xi_{k+1} = plant(xi_k, u_k, d_k).
/// On divergence (a state not finite or out of bound, or a sample that makes a metric non-finite) the run stops; the
/// trajectory and metrics hold the finite samples before it. A metric that is still not finite at the end (finite
/// sums scaled by h) also marks the run diverged, without a step: a run with a non-finite metric is never ok.
/// Throws std::invalid_argument on a dimension mismatch between the parts.
///
/// The loop exists once, over a step policy chosen once per episode. The generic policy calls the parts through
/// their interfaces. The fast policy, taken when fast_path_applies, copies the plant state, the PMA axis states, the
/// hold state and the metric sums into locals, steps them with the same inline laws the parts use (pma_axis_step,
/// hold_non_finite, linear_ds_kernel / gmr_kernel, euler_mu_step, metrics_add) with no virtual call, and writes
/// them back at the end: the results, and the state the objects are left in, are bit-identical.
EpisodeResult run_episode(DsPlant& plant, Controller& controller, const Eigen::MatrixXd& reference,
                          const DisturbanceSchedule& disturbances, const Eigen::VectorXd& target,
                          const EpisodeOptions& options = {});

/// Largest dimension the fast path is compiled for.
inline constexpr std::size_t kMaxFastPathDim = 3;

/// Whether run_episode takes its fast path for these parts: options.allow_fast_path, a PmaController with
/// measurement_delay 0, and a plant model that is a LinearDs or a GmrDs of dimension 1..kMaxFastPathDim.
[[nodiscard]] bool fast_path_applies(const DsPlant& plant, const Controller& controller,
                                     const EpisodeOptions& options = {});

}  // namespace pma
