// The bounds on a data file (config/csv_table.hpp: check_data_file): not a regular file, or larger than
// kMaxDataFileBytes, is refused before a byte is read, naming the file and what was expected.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "config/config_error.hpp"
#include "config/csv_table.hpp"
#include "tests/support/test_files.hpp"

namespace pma {
namespace {

using ::testing::HasSubstr;
using testing_support::TempDir;

std::string csv_error(const std::filesystem::path& file) {
  try {
    read_csv_table(file);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "no error";
}

TEST(DataFileLimits, ADeviceThatNeverEndsIsRefused) {
  // /dev/zero once made the reader take memory until it was killed.
  EXPECT_EQ(csv_error("/dev/zero"),
            "/dev/zero: expected a readable CSV file, but it does not exist or is not a regular file");
}

TEST(DataFileLimits, AFolderOrAMissingFileIsRefused) {
  TempDir dir;
  EXPECT_THAT(csv_error(dir.path()), HasSubstr("expected a readable CSV file, but it does not exist or is not"));
  EXPECT_THAT(csv_error(dir.path() / "none.csv"), HasSubstr("none.csv: expected a readable CSV file"));
}

TEST(DataFileLimits, AFileLargerThanTheBoundIsRefusedBeforeItIsRead) {
  TempDir dir;
  const auto big = dir.write("big.csv", "a\n1\n");
  std::filesystem::resize_file(big, kMaxDataFileBytes + 1);  // sparse: no disk used
  EXPECT_EQ(csv_error(big), big.string() + ": expected a readable CSV file of at most 67108864 bytes, got 67108865");
  const auto edge = dir.write("edge.csv", "a\n1\n");
  EXPECT_NO_THROW(check_data_file(edge, "a CSV file"));
}

}  // namespace
}  // namespace pma
