// Fuzz target: a controller's intake of a run's states (runtime/state_intake, the state check of
// runtime/sample_check): states of any dimension and value from three writers, the plant made known at any point.
// A state is accepted only from the plant, with d finite entries, and every rejection is counted once.

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <vector>

#include "runtime/state_intake.hpp"
#include "tests/fuzz/fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace pma;
  fuzz::Bytes in(data, size);
  const std::size_t dim = in.byte() % 5;
  std::optional<runtime::StateIntake> intake;
  try {
    intake.emplace(dim);
  } catch (const std::invalid_argument&) {
    if (dim != 0) fuzz::broken("StateIntake refused dimension " + std::to_string(dim));
    return 0;
  }
  std::vector<SourceId> sources(3);
  for (std::size_t i = 0; i < sources.size(); ++i) {
    sources[i].size = static_cast<std::uint8_t>(in.byte() % 17);
    sources[i].bytes[0] = static_cast<std::uint8_t>(i);
  }
  std::optional<std::size_t> plant;
  std::uint64_t rejected = 0, held = 0, handed = 0;
  std::vector<double> xi;
  for (int op = 0; op < 8192 && !in.empty(); ++op) {
    const std::uint8_t what = in.byte();
    if (what < 8) {
      const std::size_t p = in.byte() % sources.size();
      if (!plant) plant = p;
      intake->know_plant(sources[p]);
      std::vector<std::string> first;
      const std::vector<runtime::HeldState> taken = intake->take_held(first);
      handed += taken.size();
      for (const auto& h : taken) {
        if (h.xi.size() != dim) fuzz::broken("a held state of the wrong dimension was handed over");
      }
      continue;
    }
    if (what < 12) {
      intake->count_unknown_run();
      ++rejected;
      continue;
    }
    // Repeat the last state often: the intake's held list fills up to its bound.
    if (what < 200 || xi.empty()) {
      xi.resize(in.byte() % 6);
      for (double& v : xi) v = in.number();
    }
    const std::size_t from = in.byte() % sources.size();
    const runtime::StateAdmission a = intake->admit(in.raw<std::int64_t>(), xi, sources[from]);
    bool valid = xi.size() == dim;
    for (const double v : xi) valid = valid && std::isfinite(v);
    switch (a.verdict) {
      case runtime::StateVerdict::accepted:
        if (!valid || !plant || sources[from] != sources[*plant]) fuzz::broken("a state was accepted wrongly");
        break;
      case runtime::StateVerdict::held:
        if (!valid || plant) fuzz::broken("a state was held wrongly");
        ++held;
        break;
      case runtime::StateVerdict::rejected:
        if (a.reason.empty()) fuzz::broken("a rejection without its reason");
        ++rejected;
        break;
    }
  }
  const std::uint64_t total = intake->rejected().total();
  // Held states handed over or rejected at take_held add to the count, so the direct ones bound it from below.
  if (total < rejected || total > rejected + held) fuzz::broken("the rejection counts do not add up");
  if (handed > held) fuzz::broken("more states handed over than were held");
  return 0;
}
