// Fuzz target: a demonstrations CSV file (scenario/demonstration_io: load_demonstrations_csv). What loads must be
// valid demonstrations of one dimension that save and load back to the same values.

#include <cstddef>
#include <cstdint>
#include <stdexcept>

#include "scenario/demonstration_io.hpp"
#include "tests/fuzz/fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace pma;
  const std::filesystem::path file =
      fuzz::write_file("demos.csv", std::string_view(reinterpret_cast<const char*>(data), size));
  std::vector<Demonstration> demos;
  try {
    demos = load_demonstrations_csv(file);
  } catch (const std::runtime_error&) {
    return 0;
  }
  if (demos.empty()) fuzz::broken("a CSV loaded without demonstrations");
  for (const Demonstration& d : demos) {
    try {
      validate_demonstration(d);
    } catch (const std::invalid_argument& e) {
      fuzz::broken(std::string("a loaded demonstration is invalid: ") + e.what());
    }
  }
  // Velocities from finite differences can overflow to infinity on finite positions; saving refuses those.
  try {
    const std::filesystem::path copy = fuzz::scratch_dir() / "saved.csv";
    save_demonstrations_csv(copy, demos);
    const std::vector<Demonstration> again = load_demonstrations_csv(copy);
    if (again.size() != demos.size()) fuzz::broken("saved demonstrations load back to another count");
    for (std::size_t i = 0; i < demos.size(); ++i) {
      if (again[i].pos != demos[i].pos || again[i].vel != demos[i].vel || again[i].t != demos[i].t) {
        fuzz::broken("saved demonstrations load back to other values");
      }
    }
  } catch (const std::invalid_argument&) {
  }
  return 0;
}
