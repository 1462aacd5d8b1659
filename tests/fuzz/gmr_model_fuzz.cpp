// Fuzz target: the GMR model of `plant.model: gmr`, which is fitted from the demonstrations file it names
// (load_demonstrations, then GmrDs::fit, plant/core): the input's first bytes choose the fit's options, the rest is
// the CSV. A model that fits must give finite velocities at its demonstrations' points.

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <stdexcept>

#include "plant/core/gmr_ds.hpp"
#include "scenario/demonstration_io.hpp"
#include "tests/fuzz/fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace pma;
  fuzz::Bytes in(data, size);
  GmmFitOptions options;
  options.components = static_cast<int>(in.byte() % 9);  // 0 is refused
  options.seed = in.byte();
  options.max_iterations = static_cast<int>(in.byte() % 32);
  options.kmeans_iterations = static_cast<int>(in.byte() % 16);
  options.tolerance = std::ldexp(1.0, -static_cast<int>(in.byte() % 64));
  options.regularization = std::ldexp(1.0, -static_cast<int>(in.byte() % 64));
  const std::filesystem::path file = fuzz::write_file("model.csv", in.rest());
  std::vector<Demonstration> demos;
  try {
    demos = load_demonstrations(file);
  } catch (const std::runtime_error&) {
    return 0;
  }
  std::optional<GmrDs> model;
  try {
    model.emplace(GmrDs::fit(demos, options));
  } catch (const std::invalid_argument&) {
    return 0;
  } catch (const std::runtime_error&) {  // a covariance that stopped being positive definite
    return 0;
  }
  std::vector<double> xi_dot(model->dim());
  for (const Demonstration& d : demos) {
    for (Eigen::Index j = 0; j < d.pos.cols(); ++j) {
      const Eigen::VectorXd xi = d.pos.col(j);
      model->evaluate(std::span<const double>(xi.data(), model->dim()), xi_dot);
      for (const double v : xi_dot) {
        if (!std::isfinite(v)) fuzz::broken("the fitted model gave a non-finite velocity");
      }
    }
  }
  return 0;
}
