// Real-time scheduling over pma run: CPUs the system refuses (one this machine does not have) leave the plant and
// the controller under normal scheduling, each says so in one warning line, and the summary states what both ran
// under; the steps by command policy add up, and the jitter log has a line per tick.
#include <gtest/gtest.h>

#include <cstddef>
#include <sstream>
#include <string>

#include "system_support.hpp"

namespace pma::system_test {
namespace {

// Domain ids: 106..109 for this file.
const fs::path kOpenLoop = source_dir() / "scenarios" / "01_open_loop.yaml";

std::size_t count_of(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + what.size())) ++n;
  return n;
}

TEST(RealTimeScheduling, RefusedCpusLeaveNormalSchedulingWithOneWarningAndTheSummarySaysSo) {
  TestDir dir;
  const fs::path out = dir.path() / "dds";
  const fs::path jitter = dir.path() / "jitter.txt";
  // 50 ticks of 10 ms; CPU 1023 is beyond every machine this runs on.
  ASSERT_EQ(run_pma({"run", kOpenLoop.string(), "--domain", "106", "--mode", "realtime", "--set", "t_final=0.5",
                     "--plant-cpu", "1023", "--controller-cpu", "1023", "--jitter-log", jitter.string(), "--no-plots",
                     "--out", out.string()},
                    dir.path() / "run.log"),
            0)
      << slurp(dir.path() / "run.log");
  const std::string run_log = slurp(dir.path() / "run.log");
  const std::string refused = "normal (refused: CPU 1023: Invalid argument)";
  EXPECT_NE(run_log.find("scheduling: plant " + refused + "; controller " + refused), std::string::npos) << run_log;
  const fs::path record = out / "01_open_loop";
  const auto summary = read_json(record / "summary.json");
  const auto& plant = summary["plant_summary"];
  EXPECT_EQ(plant["scheduling"]["plant"].get<std::string>(), refused);
  EXPECT_EQ(plant["scheduling"]["controller"].get<std::string>(), refused);
  const std::string warning =
      "the system refused CPU 1023: Invalid argument; the loop threads run under normal scheduling on any CPU";
  for (const char* role : {"plant", "controller"}) {
    const std::string log = slurp(record / "logs" / (std::string(role) + ".log"));
    EXPECT_EQ(count_of(log, "the system refused"), 1u) << role << ":\n" << log;
    EXPECT_EQ(count_of(log, std::string(role) + ": " + warning), 1u) << role << ":\n" << log;
  }
  const auto& policy = plant["loop"]["steps_by_policy"];
  EXPECT_EQ(plant["steps"].get<std::uint64_t>(), 50u);
  EXPECT_EQ(policy["commanded"].get<std::uint64_t>() + policy["held"].get<std::uint64_t>() +
                policy["safe"].get<std::uint64_t>(),
            50u);
  EXPECT_EQ(policy["safe"].get<std::uint64_t>() + policy["held"].get<std::uint64_t>(),
            plant["loop"]["missing_commands"].get<std::uint64_t>());
  std::istringstream lines(slurp(jitter));
  std::string line;
  std::getline(lines, line);
  EXPECT_EQ(line.rfind("# run 01_open_loop:", 0), 0u) << line;
  std::size_t ticks = 0;
  for (; std::getline(lines, line); ++ticks) {
    EXPECT_EQ(line.rfind(std::to_string(ticks + 1) + " ", 0), 0u) << line;
  }
  EXPECT_EQ(ticks, 50u);
}

}  // namespace
}  // namespace pma::system_test
