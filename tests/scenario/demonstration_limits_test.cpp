// The bounds on a demonstrations file (scenario/demonstration_io): a device or a file larger than
// kMaxDataFileBytes is refused before it is read, naming the file, as a scenario names it with its key.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <functional>
#include <string>

#include "config/config_error.hpp"
#include "config/csv_table.hpp"
#include "scenario/demonstration_io.hpp"
#include "scenario/scenario.hpp"
#include "tests/support/error_of.hpp"
#include "tests/support/test_files.hpp"

namespace pma {
namespace {

using ::testing::HasSubstr;
using testing_support::TempDir;

std::string error_of(const std::function<void()>& f) { return testing_support::error_of<std::runtime_error>(f); }

TEST(DemonstrationLimits, ADeviceThatNeverEndsIsRefused) {
  EXPECT_EQ(error_of([] { (void)load_demonstrations("/dev/zero"); }),
            "/dev/zero: expected a demonstrations CSV file, but it does not exist or is not a regular file");
  // As a scenario (or a START) names it: the key, then why.
  EXPECT_THAT(error_of([] { (void)load_scenario_text("plant: {model: gmr, demonstrations: /dev/zero}\n", "start"); }),
              HasSubstr("start:1: plant.demonstrations: expected a readable demonstrations file (/dev/zero: expected "
                        "a demonstrations CSV file, but it does not exist or is not a regular file)"));
}

TEST(DemonstrationLimits, FilesLargerThanTheBoundAreRefusedBeforeTheyAreRead) {
  TempDir dir;
  const auto csv = dir.write("big.csv", "demo,t,x0\n");
  std::filesystem::resize_file(csv, kMaxDataFileBytes + 1);  // sparse: no disk used
  EXPECT_EQ(error_of([&] { (void)load_demonstrations_csv(csv); }),
            csv.string() + ": expected a demonstrations CSV file of at most 67108864 bytes, got 67108865");
  const auto mat = dir.write("big.mat", "MATLAB 5.0 MAT-file");
  std::filesystem::resize_file(mat, kMaxDataFileBytes + 1);
  EXPECT_EQ(error_of([&] { (void)load_lasa_mat(mat); }),
            mat.string() + ": expected a LASA MAT file of at most 67108864 bytes, got 67108865");
}

}  // namespace
}  // namespace pma
