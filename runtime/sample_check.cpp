#include "runtime/sample_check.hpp"

#include <cmath>

namespace pma {

std::string check_sample(std::span<const double> values, std::size_t dim, std::string_view what) {
  if (values.size() != dim) {
    return std::string(what) + " has dimension " + std::to_string(values.size()) + ", expected " + std::to_string(dim);
  }
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (!std::isfinite(values[i])) {
      return std::string(what) + "[" + std::to_string(i) + "] is not finite (" + std::to_string(values[i]) + ")";
    }
  }
  return {};
}

}  // namespace pma
