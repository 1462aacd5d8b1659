// Fuzz target: START as a plant takes it (plant/node): the run's mode, time scale, deadline fraction and pace, then
// the resolved scenario text (load_start_scenario, as the plant, the controller and the monitor decode it); a START
// that passes is built into a PlantLoop and played a few fuzzed operations. Input: 1 byte of mode, three numbers,
// then the text.

#include <cstddef>
#include <cstdint>
#include <stdexcept>

#include "config/config_error.hpp"
#include "scenario/scenario.hpp"
#include "tests/fuzz/fixtures.hpp"
#include "tests/fuzz/plant_harness.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace pma;
  fuzz::fixture_dir();
  fuzz::Bytes in(data, size);
  PlantLoopConfig c;
  c.run_id = "fuzz";
  c.mode = in.byte() % 2 == 0 ? LoopMode::lockstep : LoopMode::realtime;
  c.time_scale = in.number();
  c.deadline_fraction = in.number();
  c.pace_steps_per_s = in.number();
  Scenario s;
  try {
    s = load_start_scenario(in.rest(), "fuzz");
  } catch (const ConfigError&) {
    return 0;
  }
  c.h = s.h;
  c.steps = s.steps;
  c.divergence_bound = s.plant.divergence_bound;
  c.safety = s.plant.safety;
  (void)make_controller(s);  // the controller builds its law from the same START
  PlantLoop::TimePoint now{};
  fuzz::RecordingOutput output(s.plant.divergence_bound);
  std::unique_ptr<PlantLoop> loop;
  try {
    PlantLoopParts parts{make_plant(s), std::move(s.reference_samples), s.schedule, s.target};
    loop = std::make_unique<PlantLoop>(std::move(parts), std::move(c), output, [&now] { return now; });
  } catch (const std::invalid_argument&) {
    return 0;
  }
  // A controller's claim and a few zero commands, as a run starts.
  PlantClaim claim;
  claim.source.size = 12;
  claim.participant = "controller";
  loop->on_claim(claim);
  const std::vector<double> zero(s.dim(), 0.0);
  for (int k = 0; k < 4 && !loop->over(); ++k) {
    loop->poll();
    PlantCommand command;
    command.step = loop->step();
    command.u = zero;
    command.source = claim.source;
    loop->on_command(command, true);
    now += std::chrono::milliseconds(1);
  }
  loop->request_stop();
  now += std::chrono::hours(1);
  loop->poll();
  if (!loop->finished()) fuzz::broken("a stopped run did not finish");
  return 0;
}
