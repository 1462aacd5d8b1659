#include "controller/core/controller.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace pma {

void Controller::reset() {
  std::fill(last_finite_.begin(), last_finite_.end(), 0.0);
  faults_ = 0;
  reset_state();
}

UpdateStatus Controller::update(std::int64_t k, std::span<const double> reference, std::span<const double> measurement,
                                std::span<double> u) {
  compute(k, reference, measurement, u);
  bool held = false;
  for (std::size_t i = 0; i < u.size(); ++i) held = hold_non_finite(u[i], last_finite_[i]) || held;
  if (!held) return UpdateStatus::ok;
  ++faults_;
  return UpdateStatus::held_non_finite;
}

void Controller::restore_hold(std::span<const double> last_finite, std::int64_t faults) {
  if (last_finite.size() != last_finite_.size()) {
    throw std::invalid_argument("Controller::restore_hold: expected " + std::to_string(last_finite_.size()) +
                                " values, got " + std::to_string(last_finite.size()));
  }
  std::copy(last_finite.begin(), last_finite.end(), last_finite_.begin());
  faults_ = faults;
}

}  // namespace pma
