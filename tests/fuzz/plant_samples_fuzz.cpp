// Fuzz target: the samples a plant receives for a run (runtime/plant_loop): claims, commands (the command check,
// runtime/sample_check, and u_max), disturbance injections, lost peers and stops, on the 2-D scenario 03 with the
// safety rules taken from the input's first bytes.

#include <cstddef>
#include <cstdint>
#include <stdexcept>

#include "scenario/scenario.hpp"
#include "tests/fuzz/fixtures.hpp"
#include "tests/fuzz/plant_harness.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace pma;
  static const Scenario scenario = load_scenario_text(std::string(fuzz::kScenario03), "03_pma_reference_1");
  fuzz::Bytes in(data, size);
  PlantLoopConfig c;
  c.run_id = "fuzz";
  const std::uint8_t mode = in.byte();
  c.mode = mode % 2 == 0 ? LoopMode::lockstep : LoopMode::realtime;
  c.pace_steps_per_s = mode % 4 == 2 ? 100.0 : 0.0;
  c.h = scenario.h;
  c.steps = scenario.steps;
  c.divergence_bound = scenario.plant.divergence_bound;
  const std::uint8_t safety = in.byte();
  c.require_monitor = safety % 2 == 1;
  c.safety.safe_command = static_cast<runtime::SafeCommandKind>((safety >> 1) % 3);
  c.safety.on_command_loss = (safety >> 3) % 2 == 0 ? runtime::CommandLoss::abort : runtime::CommandLoss::degrade;
  c.safety.u_limit = (safety >> 4) % 2 == 0 ? runtime::CommandLimit::clip : runtime::CommandLimit::refuse;
  if ((safety >> 5) % 2 == 1) c.safety.u_max = Eigen::VectorXd::Constant(1, 5.0);
  c.safety.safe_value = Eigen::VectorXd::Constant(2, 0.5);
  c.safety.command_timeout_periods = 1 + (safety >> 6);
  PlantLoop::TimePoint now{};
  fuzz::RecordingOutput output(c.divergence_bound);
  PlantLoopParts parts{make_plant(scenario), scenario.reference_samples, scenario.schedule, scenario.target};
  PlantLoop loop(std::move(parts), std::move(c), output, [&now] { return now; });
  fuzz::play(loop, in, now, 512);
  return 0;
}
