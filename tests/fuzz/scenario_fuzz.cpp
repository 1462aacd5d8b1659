// Fuzz target: a scenario file with its --set overrides (load_scenario: config/ and scenario/). The input is the
// file's text, then optionally a NUL byte followed by NUL-separated `key=value` overrides. A scenario that loads
// must write a resolved JSON that loads back to the same JSON, and give a plant and a controller.

#include <cstddef>
#include <cstdint>

#include "config/config_error.hpp"
#include "scenario/scenario.hpp"
#include "tests/fuzz/fixtures.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace pma;
  fuzz::fixture_dir();
  const std::string input(reinterpret_cast<const char*>(data), size);
  const std::size_t nul = input.find('\0');
  std::vector<std::string> overrides;
  if (nul != std::string::npos) {
    std::size_t at = nul + 1;
    while (at <= input.size() && overrides.size() < 8) {
      const std::size_t next = std::min(input.find('\0', at), input.size());
      overrides.push_back(input.substr(at, next - at));
      at = next + 1;
    }
  }
  const std::filesystem::path file = fuzz::write_file("fuzzed.yaml", std::string_view(input).substr(0, nul));
  Scenario s;
  try {
    s = load_scenario(file, overrides);
  } catch (const ConfigError&) {
    return 0;
  }
  const nlohmann::json resolved = scenario_to_json(s);
  try {
    const Scenario again = load_scenario_text(resolved.dump(), "resolved");
    if (scenario_to_json(again) != resolved) fuzz::broken("the resolved scenario reads back differently");
  } catch (const ConfigError& e) {
    fuzz::broken(std::string("the resolved scenario does not load: ") + e.what());
  }
  (void)make_plant(s);
  (void)make_controller(s);
  return 0;
}
