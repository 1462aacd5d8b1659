#include "controller/core/open_loop.hpp"

#include <algorithm>
#include <stdexcept>

namespace pma {

OpenLoopController::OpenLoopController(std::size_t dim) : Controller(dim) {
  if (dim == 0) throw std::invalid_argument("OpenLoopController: dimension must be >= 1");
}

void OpenLoopController::compute(std::int64_t, std::span<const double>, std::span<const double>, std::span<double> u) {
  std::fill(u.begin(), u.end(), 0.0);
}

}  // namespace pma
