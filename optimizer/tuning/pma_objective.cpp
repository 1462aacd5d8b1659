#include "optimizer/tuning/pma_objective.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "controller/core/pma.hpp"

namespace pma::optimizer {
PmaTuningObjective::PmaTuningObjective(Scenario scenario, std::vector<PmaGain> tuned)
    : scenario_(std::move(scenario)), tuned_(std::move(tuned)) {
  if (!std::holds_alternative<PmaParams>(scenario_.controller)) {
    throw std::invalid_argument("scenario '" + scenario_.name +
                                "': expected controller.type pma to tune its gains, got " +
                                controller_type(scenario_.controller));
  }
  if (tuned_.empty()) throw std::invalid_argument("PMA tuning: expected at least one gain to tune");
  for (std::size_t i = 0; i < tuned_.size(); ++i) {
    if (std::find(tuned_.begin(), tuned_.begin() + static_cast<std::ptrdiff_t>(i), tuned_[i]) !=
        tuned_.begin() + static_cast<std::ptrdiff_t>(i)) {
      throw std::invalid_argument("PMA tuning: gain '" + std::string(to_string(tuned_[i])) + "' given twice");
    }
  }
  if (pma().gains.empty()) throw std::invalid_argument("PMA tuning: the scenario has no gains");
}

std::vector<double> PmaTuningObjective::scenario_values() const {
  PmaGains g = pma().gains.front();
  std::vector<double> x;
  for (const PmaGain which : tuned_) x.push_back(gain_of(g, which));
  return x;
}

PmaParams PmaTuningObjective::params_with(std::span<const double> x) const {
  if (x.size() != tuned_.size()) {
    throw std::invalid_argument("PMA tuning: expected " + std::to_string(tuned_.size()) + " gains, got " +
                                std::to_string(x.size()));
  }
  PmaParams params = pma();
  for (PmaGains& g : params.gains) {
    for (std::size_t i = 0; i < tuned_.size(); ++i) gain_of(g, tuned_[i]) = x[i];
  }
  return params;
}

Scenario PmaTuningObjective::with_gains(std::span<const double> x) const {
  Scenario s = scenario_;
  s.controller = params_with(x);
  return s;
}

EpisodeResult PmaTuningObjective::run(std::span<const double> x, bool record) const {
  DsPlant plant = make_plant(scenario_);
  PmaController controller(scenario_.dim(), params_with(x));
  EpisodeOptions options;
  options.divergence_bound = scenario_.plant.divergence_bound;
  options.record = record;
  return run_episode(plant, controller, scenario_.reference_samples, *scenario_.schedule, scenario_.target, options);
}

double PmaTuningObjective::ise(std::span<const double> x) const {
  const EpisodeResult r = run(x);
  if (r.diverged || !std::isfinite(r.metrics.ise)) return std::numeric_limits<double>::infinity();
  return r.metrics.ise;
}

Objective PmaTuningObjective::objective() const {
  return [this](std::span<const double> x) { return ise(x); };
}

}  // namespace pma::optimizer
