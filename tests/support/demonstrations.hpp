#pragma once
// Demonstrations the tests generate (the LASA files may not be shipped): four trajectories of the linear DS
// xi_dot = -2 (xi - (0.6, 0.2)) from four starts, 61 samples 0.02 s apart, as a CSV file (demo, t, x0, x1).

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace pma::testing_support {

/// Writes them to `file` with `precision` significant digits (17: every double exactly).
inline void write_linear_ds_demonstrations(const std::filesystem::path& file, int precision = 17) {
  std::ostringstream csv;
  csv.precision(precision);
  csv << "demo,t,x0,x1\n";
  const double starts[4][2] = {{0.0, 0.0}, {1.0, 0.6}, {-0.2, 0.5}, {0.9, -0.3}};
  for (int d = 0; d < 4; ++d) {
    for (int k = 0; k <= 60; ++k) {
      const double t = 0.02 * k;
      const double decay = std::exp(-2.0 * t);
      csv << d << ',' << t << ',' << 0.6 + (starts[d][0] - 0.6) * decay << ',' << 0.2 + (starts[d][1] - 0.2) * decay
          << '\n';
    }
  }
  std::ofstream(file) << csv.str();
}

}  // namespace pma::testing_support
