#pragma once
/// @file
/// The small files that fuzzed scenarios and campaigns may name, written next to the fuzzed file: a scenario naming
/// `demos.csv`, `values.csv`, `reference.csv` or `03_pma_reference_1.yaml` reaches the loaders of those files too.

#include <filesystem>

#include "tests/fuzz/fuzz_support.hpp"

namespace pma::fuzz {

inline constexpr std::string_view kDemosCsv =
    "demo,t,x0,x1\n"
    "0,0,0,0\n0,0.1,0.1,0.05\n0,0.2,0.18,0.1\n0,0.3,0.24,0.14\n0,0.4,0.28,0.17\n"
    "1,0,1,0\n1,0.1,0.9,0.02\n1,0.2,0.82,0.05\n1,0.3,0.76,0.07\n1,0.4,0.72,0.08\n";
inline constexpr std::string_view kValuesCsv = "d0,d1\n0.1,0.2\n0.3,0.4\n-0.5,0.5\n";
inline constexpr std::string_view kReferenceCsv = "t,x0,x1\n0,0,0\n1,0.5,0.3\n2,0.9,0.5\n3,1,0.6\n";
inline constexpr std::string_view kScenario03 =
    "name: 03_pma_reference_1\n"
    "h: 0.01\nt_final: 3.0\nxi0: [0.0, 0.0]\ntarget: [1.0, 0.6]\n"
    "plant: {model: linear, a: [[-2.0, 0.0], [0.0, -2.0]], attractor: [0.6, 0.2]}\n"
    "reference: {type: exact_ds}\n"
    "controller: {type: pma, kp: 1.0, ki: 20.0, k_alpha: 100.0, k_beta: 0.1}\n";

/// Writes the fixtures into scratch_dir() once and makes it the working folder (a START scenario's relative paths
/// are taken from there); returns it.
inline const std::filesystem::path& fixture_dir() {
  static const std::filesystem::path dir = [] {
    write_file("demos.csv", kDemosCsv);
    write_file("values.csv", kValuesCsv);
    write_file("reference.csv", kReferenceCsv);
    write_file("03_pma_reference_1.yaml", kScenario03);
    std::filesystem::current_path(scratch_dir());
    return scratch_dir();
  }();
  return dir;
}

}  // namespace pma::fuzz
