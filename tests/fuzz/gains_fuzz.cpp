// Fuzz target: the check of PMA gains sent to a live run (scenario/gains_check, `pma gains`): one or d sets of any
// values, against the 2-D PMA scenario 03. Gains the check accepts must be taken by the controller and give finite
// commands.

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <vector>

#include "scenario/gains_check.hpp"
#include "scenario/scenario.hpp"
#include "tests/fuzz/fixtures.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace pma;
  static const Scenario scenario = load_scenario_text(std::string(fuzz::kScenario03), "03_pma_reference_1");
  static const Scenario clf = load_scenario_text("controller: {type: clf}\n", "clf");
  fuzz::Bytes in(data, size);
  const bool pma_run = in.byte() % 8 != 0;
  std::vector<PmaGains> gains(in.byte() % 4);
  for (PmaGains& g : gains) g = PmaGains{in.number(), in.number(), in.number(), in.number()};
  try {
    check_pma_gains(pma_run ? scenario : clf, gains);
  } catch (const std::invalid_argument& e) {
    if (std::string(e.what()).empty()) fuzz::broken("a refusal without its reason");
    return 0;
  }
  if (!pma_run) fuzz::broken("gains accepted for a run whose controller is not pma");
  auto controller = make_controller(scenario);
  auto* law = dynamic_cast<PmaController*>(controller.get());
  law->set_gains(gains);
  std::vector<double> u(scenario.dim());
  const std::vector<double> xi(scenario.dim(), 0.0);
  for (std::int64_t k = 0; k < 3; ++k) {
    const Eigen::VectorXd ref = scenario.reference_samples.col(k);
    controller->update(k, std::span<const double>(ref.data(), scenario.dim()), xi, u);
    for (const double v : u) {
      if (!std::isfinite(v)) fuzz::broken("accepted gains gave a non-finite command");
    }
  }
  return 0;
}
