// Fuzz target: the entries `pma disturb` injects into a live run (a YAML list, each entry read by
// read_disturbance against the run's dimension and step, as disturb/node does before it injects anything). An entry
// that passes must give finite values over its whole window.

#include <cmath>
#include <cstddef>
#include <cstdint>

#include "config/config_error.hpp"
#include "config/config_reader.hpp"
#include "scenario/scenario.hpp"
#include "tests/fuzz/fixtures.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace pma;
  fuzz::fixture_dir();
  fuzz::Bytes in(data, size);
  const std::size_t dim = 1 + in.byte() % 3;
  const double h = in.byte() % 2 == 0 ? 0.01 : 0.001;
  auto source = std::make_shared<ConfigSource>();
  try {
    YAML::Node root = load_yaml_text(in.rest(), "entries.yaml", *source);
    const YAML::Node entries = root["disturbances"];  // as `pma disturb --schedule` reads it
    if (!entries.IsSequence()) return 0;
    std::shared_ptr<const ConfigSource> shared = source;
    for (std::size_t i = 0; i < entries.size() && i < 64; ++i) {
      ConfigMap m(entries[i], "disturbances." + std::to_string(i), shared);
      const DisturbanceSpec spec = read_disturbance(m, dim, h);
      const DisturbanceEvent event = to_event(spec, h);
      if (event.window.size() > 100000) continue;
      DisturbanceSchedule one(dim, h);
      one.add(event);
      std::vector<double> d(dim);
      for (std::int64_t k = event.window.first; k <= event.window.last; ++k) {
        one.value(k, d);
        for (const double v : d) {
          if (!std::isfinite(v)) fuzz::broken("an accepted disturbance gives a non-finite value");
        }
      }
    }
  } catch (const ConfigError&) {
  }
  return 0;
}
