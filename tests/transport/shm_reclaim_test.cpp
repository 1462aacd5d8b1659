// Which Fast DDS shared-memory files belong to no live process, judged on files the test makes in a folder of its
// own, holding some lock files itself (as a live participant would): only unlocked, old enough segments and ports
// are stale, and reclaiming removes exactly their files.
#include "transport/shm_reclaim.hpp"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>
#include <vector>

namespace pma::net {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

class ShmReclaimTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir = fs::temp_directory_path() / ("pma_shm_reclaim_" + std::to_string(::getpid()));
    fs::remove_all(dir);
    fs::create_directories(dir);
    // A participant killed long ago: its segment, its unicast port, its shared-memory data port (drawn at random).
    make_old("fastrtps_port1908643040");
    make_old("fastrtps_port1908643040_el");
    make_old("sem.fastrtps_port1908643040_mutex");
    make_old("fastrtps_00000000000000a1");
    make_old("fastrtps_00000000000000a1_el");
    make_old("fastrtps_port7410");
    make_old("fastrtps_port7410_el");
    make_old("sem.fastrtps_port7410_mutex");
    // A live participant: it holds the locks of its segment and of its ports.
    make_old("fastrtps_00000000000000b2");
    hold("fastrtps_00000000000000b2_el", LOCK_EX);
    make_old("fastrtps_port7400");
    hold("fastrtps_port7400_sl", LOCK_SH);  // a multicast port, shared by its readers
    make_old("sem.fastrtps_port7400_mutex");
    make_old("fastrtps_port7412");
    make_old("fastrtps_port7412_el");  // free, but its other lock is held
    hold("fastrtps_port7412_sl", LOCK_SH);
    // A segment whose lock file was made an instant ago: its owner may be about to lock it.
    make("fastrtps_00000000000000c3");
    make("fastrtps_00000000000000c3_el");
    // Nothing tells whose these are: no lock file.
    make_old("fastrtps_00000000000000d4");
    make_old("fastrtps_port7411");
    make_old("sem.fastrtps_port7411_mutex");
    // Not Fast DDS's names.
    make_old("fastrtps_00000000000000zz_el");
    make_old("fastrtps_port12345678901_el");  // 11 digits: more than a 32-bit port id
    make_old("other_el");
  }
  void TearDown() override {
    for (int fd : held) ::close(fd);
    fs::remove_all(dir);
  }

  void make(const std::string& name) { std::ofstream(dir / name) << ""; }
  void make_old(const std::string& name) {
    make(name);
    fs::last_write_time(dir / name, fs::file_time_type::clock::now() - 1h);
  }
  void hold(const std::string& name, int how) {
    make_old(name);
    const int fd = ::open((dir / name).c_str(), O_RDONLY);
    ASSERT_GE(fd, 0);
    ASSERT_EQ(::flock(fd, how | LOCK_NB), 0);
    held.push_back(fd);
  }
  std::set<std::string> files() const {
    std::set<std::string> names;
    for (const auto& e : fs::directory_iterator(dir)) names.insert(e.path().filename().string());
    return names;
  }

  fs::path dir;
  std::vector<int> held;
};

TEST_F(ShmReclaimTest, OnlyUnlockedOldSegmentsAndPortsAreStale) {
  std::vector<StaleShm> stale = find_stale_shm(dir, 2s);
  std::sort(stale.begin(), stale.end(), [](const StaleShm& a, const StaleShm& b) { return a.name < b.name; });
  ASSERT_EQ(stale.size(), 3u);
  EXPECT_EQ(stale[0].kind, ShmKind::segment);
  EXPECT_EQ(stale[0].name, "fastrtps_00000000000000a1");
  EXPECT_EQ(stale[0].files, (std::vector<std::string>{"fastrtps_00000000000000a1", "fastrtps_00000000000000a1_el"}));
  EXPECT_EQ(stale[1].kind, ShmKind::port);
  EXPECT_EQ(stale[1].name, "fastrtps_port1908643040");
  EXPECT_EQ(stale[1].files, (std::vector<std::string>{"fastrtps_port1908643040", "fastrtps_port1908643040_el",
                                                      "sem.fastrtps_port1908643040_mutex"}));
  EXPECT_EQ(stale[2].kind, ShmKind::port);
  EXPECT_EQ(stale[2].name, "fastrtps_port7410");
  EXPECT_EQ(stale[2].files,
            (std::vector<std::string>{"fastrtps_port7410", "fastrtps_port7410_el", "sem.fastrtps_port7410_mutex"}));
  // The young one is judged once it is old enough.
  EXPECT_EQ(find_stale_shm(dir, 0s).size(), 4u);
}

TEST_F(ShmReclaimTest, ReclaimRemovesExactlyTheStaleFilesUnderThePortsMutex) {
  std::vector<std::string> mutexes_taken;
  int released = 0;
  ShmReclaimOptions options;
  options.dir = dir;
  options.port_mutex = [&](const std::string& port) -> std::function<void()> {
    mutexes_taken.push_back(port);
    return [&released] { ++released; };
  };
  const std::set<std::string> before = files();
  const std::vector<std::string> removed = reclaim_stale_shm(options);
  EXPECT_EQ(
      std::set<std::string>(removed.begin(), removed.end()),
      (std::set<std::string>{"fastrtps_00000000000000a1", "fastrtps_00000000000000a1_el", "fastrtps_port1908643040",
                             "fastrtps_port1908643040_el", "sem.fastrtps_port1908643040_mutex", "fastrtps_port7410",
                             "fastrtps_port7410_el", "sem.fastrtps_port7410_mutex"}));
  std::set<std::string> expected = before;
  for (const auto& r : removed) expected.erase(r);
  EXPECT_EQ(files(), expected);  // every file of a live owner, a young one or an unknown one is still there
  EXPECT_EQ(mutexes_taken, (std::vector<std::string>{"fastrtps_port1908643040", "fastrtps_port7410"}));
  EXPECT_EQ(released, 2);
}

TEST_F(ShmReclaimTest, PortWhoseMutexIsBusyIsLeft) {
  ShmReclaimOptions options;
  options.dir = dir;
  options.port_mutex = [](const std::string&) { return std::function<void()>(); };  // someone opens it right now
  const std::vector<std::string> removed = reclaim_stale_shm(options);
  EXPECT_EQ(removed, (std::vector<std::string>{"fastrtps_00000000000000a1", "fastrtps_00000000000000a1_el"}));
  EXPECT_TRUE(fs::exists(dir / "fastrtps_port7410"));
  EXPECT_TRUE(fs::exists(dir / "fastrtps_port7410_el"));
}

TEST_F(ShmReclaimTest, AFolderThatCannotBeReadIsNoError) {
  ShmReclaimOptions options;
  options.dir = dir / "absent";
  EXPECT_TRUE(reclaim_stale_shm(options).empty());
  EXPECT_TRUE(find_stale_shm(options.dir, 0s).empty());
}

}  // namespace
}  // namespace pma::net
