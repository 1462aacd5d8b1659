// The shipped data is found from the executable's folder through the install layout, the working folder first; an
// installed tree moved elsewhere still finds its own data.
#include "process/shipped_data.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

namespace pma {
namespace {

namespace fs = std::filesystem;

/// A scratch folder holding a fake installed tree, removed at the end.
class ShippedDataTest : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = fs::temp_directory_path() / ("pma_shipped_data_" + std::to_string(::getpid()));
    fs::remove_all(root_);
    fs::create_directories(root_ / "work");
  }
  void TearDown() override { fs::remove_all(root_); }

  /// `<prefix>/bin/pma` with `<prefix>/share/pma/scenarios/<file>`; returns the executable's path.
  fs::path install_tree(const fs::path& prefix, const std::string& file) {
    fs::create_directories(prefix / "bin");
    std::ofstream(prefix / "bin" / "pma") << "";
    const fs::path data = shipped_data_location(prefix / "bin" / "pma");
    fs::create_directories(data / "scenarios");
    std::ofstream(data / "scenarios" / file) << "name: x\n";
    return prefix / "bin" / "pma";
  }

  fs::path root_;
};

TEST_F(ShippedDataTest, DataOfAProgramInBinIsInShareOfTheSamePrefix) {
  EXPECT_EQ(shipped_data_location("/opt/pma/bin/pma"), fs::path("/opt/pma/share/pma"));
  EXPECT_EQ(shipped_data_location("/usr/bin/pma"), fs::path("/usr/share/pma"));
}

TEST_F(ShippedDataTest, NoDataFolderGivesNothing) {
  fs::create_directories(root_ / "bare" / "bin");
  EXPECT_FALSE(shipped_data_dir(root_ / "bare" / "bin" / "pma").has_value());
  EXPECT_FALSE(find_shipped("scenarios/a.yaml", root_ / "work", root_ / "bare" / "bin" / "pma").has_value());
}

TEST_F(ShippedDataTest, FindsTheInstalledFileWhenTheWorkingFolderHasNone) {
  const fs::path exe = install_tree(root_ / "prefix", "a.yaml");
  EXPECT_EQ(shipped_data_dir(exe), root_ / "prefix" / "share" / "pma");
  EXPECT_EQ(find_shipped("scenarios/a.yaml", root_ / "work", exe),
            root_ / "prefix" / "share" / "pma" / "scenarios" / "a.yaml");
  EXPECT_EQ(find_shipped("scenarios", root_ / "work", exe), root_ / "prefix" / "share" / "pma" / "scenarios");
  EXPECT_FALSE(find_shipped("scenarios/b.yaml", root_ / "work", exe).has_value());
}

TEST_F(ShippedDataTest, TheWorkingFoldersCopyWins) {
  const fs::path exe = install_tree(root_ / "prefix", "a.yaml");
  fs::create_directories(root_ / "work" / "scenarios");
  std::ofstream(root_ / "work" / "scenarios" / "a.yaml") << "name: mine\n";
  EXPECT_EQ(find_shipped("scenarios/a.yaml", root_ / "work", exe), root_ / "work" / "scenarios" / "a.yaml");
}

TEST_F(ShippedDataTest, AMovedTreeFindsItsOwnData) {
  const fs::path exe = install_tree(root_ / "prefix", "a.yaml");
  fs::rename(root_ / "prefix", root_ / "moved");
  EXPECT_EQ(find_shipped("scenarios/a.yaml", root_ / "work", root_ / "moved" / "bin" / "pma"),
            root_ / "moved" / "share" / "pma" / "scenarios" / "a.yaml");
}

TEST_F(ShippedDataTest, AnAbsolutePathIsOnlyCheckedAsItIs) {
  const fs::path exe = install_tree(root_ / "prefix", "a.yaml");
  EXPECT_EQ(find_shipped(root_ / "prefix" / "bin" / "pma", root_ / "work", exe), root_ / "prefix" / "bin" / "pma");
  EXPECT_FALSE(find_shipped(root_ / "scenarios" / "a.yaml", root_ / "work", exe).has_value());
}

TEST_F(ShippedDataTest, TheBuiltProgramFindsTheRepositorysScenarios) {
  // The build tree's layout: links beside the built program into the source tree (cmake/install_layout.cmake).
  const auto found = find_shipped("scenarios/03_pma_reference_1.yaml", root_ / "work", PMA_BINARY);
  ASSERT_TRUE(found.has_value());
  EXPECT_TRUE(fs::equivalent(*found, fs::path(PMA_SOURCE_DIR) / "scenarios" / "03_pma_reference_1.yaml"));
}

}  // namespace
}  // namespace pma
