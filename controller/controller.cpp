#include "controller/controller.hpp"

#include <algorithm>
#include <cmath>

namespace pma {

void Controller::reset() {
  std::fill(last_finite_.begin(), last_finite_.end(), 0.0);
  faults_ = 0;
  reset_state();
}

UpdateStatus Controller::update(std::int64_t k, std::span<const double> reference,
                                std::span<const double> measurement, std::span<double> u) {
  compute(k, reference, measurement, u);
  bool held = false;
  for (std::size_t i = 0; i < u.size(); ++i) {
    if (std::isfinite(u[i])) {
      last_finite_[i] = u[i];
    } else {
      u[i] = last_finite_[i];
      held = true;
    }
  }
  if (!held) return UpdateStatus::ok;
  ++faults_;
  return UpdateStatus::held_non_finite;
}

}  // namespace pma
