#pragma once

#include "controller/core/controller.hpp"

namespace pma {

/// Open loop: u = 0 (docs/math.md §4). The plant then follows f_hat alone, to the wrong attractor.
class OpenLoopController final : public Controller {
 public:
  explicit OpenLoopController(std::size_t dim);
  [[nodiscard]] std::string_view name() const override { return "open_loop"; }

 protected:
  void compute(std::int64_t k, std::span<const double> reference, std::span<const double> measurement,
               std::span<double> u) override;
  void reset_state() override {}
};

}  // namespace pma
