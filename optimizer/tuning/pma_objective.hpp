#pragma once
/// @file
/// The PMA tuning objective (docs/math.md §6): the ISE of one in-process episode of a scenario, as a function of a
/// subset of the gains {K_p, K_i, k_alpha, k_beta}, the others fixed at the scenario's values.

#include <optional>
#include <span>
#include <string_view>
#include <vector>

#include "episode/episode.hpp"
#include "optimizer/core/evaluator.hpp"
#include "scenario/pma_gains.hpp"
#include "scenario/scenario.hpp"

namespace pma::optimizer {

class PmaTuningObjective {
 public:
  /// Throws std::invalid_argument when the scenario's controller is not the PMA, or `tuned` is empty or names a
  /// gain twice.
  PmaTuningObjective(Scenario scenario, std::vector<PmaGain> tuned);

  [[nodiscard]] const std::vector<PmaGain>& tuned() const { return tuned_; }
  [[nodiscard]] const Scenario& scenario() const { return scenario_; }

  /// The scenario's own values of the tuned gains (axis 0's, when the scenario gives per-axis gains).
  [[nodiscard]] std::vector<double> scenario_values() const;
  /// The scenario with the tuned gains set to x (on every axis; untuned gains keep their per-axis values).
  [[nodiscard]] Scenario with_gains(std::span<const double> x) const;

  /// Runs the episode with gains x (record = false unless asked).
  [[nodiscard]] EpisodeResult run(std::span<const double> x, bool record = false) const;
  /// ISE of the episode with gains x, or +infinity when it diverges (a non-finite or out-of-bound state, or a
  /// non-finite ISE): the Evaluator records that as a failure with its finite penalty. Thread-safe (every call
  /// owns its plant and controller).
  [[nodiscard]] double ise(std::span<const double> x) const;
  /// ise() as an Objective; the returned function shares this objective's scenario (which must outlive it).
  [[nodiscard]] Objective objective() const;

 private:
  [[nodiscard]] const PmaParams& pma() const { return std::get<PmaParams>(scenario_.controller); }
  [[nodiscard]] PmaParams params_with(std::span<const double> x) const;

  Scenario scenario_;
  std::vector<PmaGain> tuned_;
};

}  // namespace pma::optimizer
