// Fuzz target: a LASA MAT file (scenario/demonstration_io: load_lasa_mat, through matio). What loads must be valid
// demonstrations.

#include <cstddef>
#include <cstdint>
#include <stdexcept>

#include "scenario/demonstration_io.hpp"
#include "tests/fuzz/fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace pma;
  const std::filesystem::path file =
      fuzz::write_file("demos.mat", std::string_view(reinterpret_cast<const char*>(data), size));
  std::vector<Demonstration> demos;
  try {
    demos = load_lasa_mat(file);
  } catch (const std::runtime_error&) {
    return 0;
  }
  for (const Demonstration& d : demos) {
    try {
      validate_demonstration(d);
    } catch (const std::invalid_argument& e) {
      fuzz::broken(std::string("a loaded demonstration is invalid: ") + e.what());
    }
  }
  return 0;
}
