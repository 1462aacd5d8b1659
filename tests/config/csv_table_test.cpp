#include "config/csv_table.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "config/config_error.hpp"
#include "tests/support/test_files.hpp"

namespace pma {
namespace {

using ::testing::HasSubstr;
using testing_support::TempDir;

TEST(CsvTable, ReadsHeaderAndRowsSkippingCommentsAndBlanks) {
  TempDir dir;
  const auto f = dir.write("a.csv", "# comment\nt, x0\n\n0,1.5\n0.5, -2e-3\r\n");
  const CsvTable t = read_csv_table(f);
  ASSERT_EQ(t.columns, (std::vector<std::string>{"t", "x0"}));
  ASSERT_EQ(t.rows.size(), 2u);
  EXPECT_EQ(t.rows[1][1], -2e-3);
  EXPECT_EQ(t.lines[1], 5u);
  EXPECT_EQ(t.column("x0"), 1u);
  EXPECT_EQ(t.column("x9"), 2u);
}

TEST(CsvTable, ErrorsNameFileLineAndExpectation) {
  TempDir dir;
  const auto bad_number = dir.write("n.csv", "t,x0\n0,1\n1,abc\n");
  try {
    read_csv_table(bad_number);
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr("n.csv:3"));
    EXPECT_THAT(e.what(), HasSubstr("column 'x0': expected a finite number, got 'abc'"));
  }
  EXPECT_THROW(read_csv_table(dir.write("inf.csv", "t\ninf\n")), ConfigError);
  EXPECT_THROW(read_csv_table(dir.write("nan.csv", "t\nnan\n")), ConfigError);
  try {
    read_csv_table(dir.write("w.csv", "t,x0\n0,1,2\n"));
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr("w.csv:2: expected 2 values, got 3"));
  }
  EXPECT_THROW(read_csv_table(dir.path() / "missing.csv"), ConfigError);
  EXPECT_THROW(read_csv_table(dir.write("empty.csv", "")), ConfigError);
}

}  // namespace
}  // namespace pma
