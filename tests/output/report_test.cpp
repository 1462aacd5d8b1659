// The run files' plots: gnuplot is started without a shell, so any folder name works, and its failures are reported.
#include "output/report.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>

#include "tests/support/test_files.hpp"

namespace pma {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using testing_support::TempDir;

/// A 2-D trajectory of 11 samples written as trajectory.csv into `dir`.
fs::path write_csv(const fs::path& dir) {
  Trajectory tr;
  tr.xi = Eigen::MatrixXd::Zero(2, 11);
  for (Eigen::Index k = 0; k < 11; ++k)
    tr.xi.col(k) = Eigen::Vector2d(0.1 * static_cast<double>(k), 0.05 * static_cast<double>(k));
  tr.reference = tr.xi.array() + 0.01;
  tr.u = Eigen::MatrixXd::Zero(2, 11);
  tr.d = Eigen::MatrixXd::Zero(2, 11);
  const fs::path csv = dir / "trajectory.csv";
  std::ofstream out(csv);
  write_trajectory_csv(out, tr, 0.01);
  return csv;
}

std::size_t entries(const fs::path& dir) {
  std::size_t n = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir)) ++n;
  return n;
}

TEST(Plots, AFolderNameWithAnApostropheASpaceAndADollarSign) {
  TempDir tmp;
  const fs::path dir = tmp.path() / "it's a $HOME dir";
  fs::create_directories(dir);
  const PlotRequest request{write_csv(dir), dir, "it's $x", 2, Eigen::Vector2d(0.0, 0.0), Eigen::Vector2d(1.0, 0.5),
                            {{0.02, 0.05}}};
  render_plots(request);
  for (const char* png : {"time.png", "phase.png"}) {
    ASSERT_TRUE(fs::is_regular_file(dir / png)) << png;
    EXPECT_GT(fs::file_size(dir / png), 1000u) << png;
  }
  EXPECT_EQ(entries(dir), 3u);  // the CSV and the two plots: no script or log left behind
}

TEST(Plots, GnuplotsOwnErrorIsReportedAndTheScriptRemoved) {
  TempDir tmp;
  const fs::path dir = tmp.path() / "a 'b' $c";
  fs::create_directories(dir);
  try {
    run_gnuplot("plot 'no such file.csv' using 1:2\n", dir / ".gnuplot.log");
    FAIL() << "a failing script was not reported";
  } catch (const std::runtime_error& e) {
    EXPECT_THAT(e.what(), HasSubstr("plots: gnuplot failed: "));
    EXPECT_THAT(e.what(), HasSubstr("no such file.csv"));
  }
  EXPECT_FALSE(fs::exists(dir / ".gnuplot.gp"));
}

TEST(Plots, AMissingGnuplotIsNamed) {
  TempDir tmp;
  const std::string path = std::getenv("PATH") != nullptr ? std::getenv("PATH") : "";
  ::setenv("PATH", (tmp.path() / "empty").c_str(), 1);
  std::string message;
  try {
    run_gnuplot("set terminal dumb\n", tmp.path() / ".gnuplot.log");
  } catch (const std::runtime_error& e) {
    message = e.what();
  }
  ::setenv("PATH", path.c_str(), 1);
  EXPECT_EQ(message, "plots: gnuplot is not installed (run scripts/install-deps.sh)");
}

}  // namespace
}  // namespace pma
