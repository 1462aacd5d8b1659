// Default worker names: a readable host prefix and a random 64-bit part, so that workers on hosts of the same name
// with the same pid (containers: every process PID 1) never share one.
#include <gtest/gtest.h>

#include <set>

#include "optimizer/node/worker_node.hpp"

namespace pma::optimizer {
namespace {

TEST(WorkerName, IsTheHostAndSixteenHexDigitsOfTheId) {
  EXPECT_EQ(default_worker_name("lab-pc", 0x00000000000000abULL), "lab-pc-00000000000000ab");
  // Characters outside the name rules become '_', the host is cut to 23 characters, none gives "worker".
  EXPECT_EQ(default_worker_name("my host:1", 1), "my_host_1-0000000000000001");
  EXPECT_EQ(default_worker_name("abcdefghijklmnopqrstuvwxyz", ~0ULL), "abcdefghijklmnopqrstuvw-ffffffffffffffff");
  EXPECT_EQ(default_worker_name("", 2), "worker-0000000000000002");
}

TEST(WorkerName, EveryGeneratedNameIsValid) {
  WorkerOptions o;
  o.name = default_worker_name(std::string(200, 'h'), ~0ULL);
  EXPECT_EQ(o.name.size(), 40u);
  EXPECT_NO_THROW(validate(o));
  o.name = default_worker_name();
  EXPECT_NO_THROW(validate(o)) << o.name;
}

// One process: the same host and the same pid for every call, as for two containers' PID 1 on equal host names.
TEST(WorkerName, DefaultNamesInOneProcessDiffer) {
  std::set<std::string> names;
  for (int i = 0; i < 1000; ++i) names.insert(default_worker_name());
  EXPECT_EQ(names.size(), 1000u);
}

TEST(WorkerName, NameCheckIsBounded) {
  WorkerOptions o;
  o.name = "w";
  o.name_check_s = -1;
  EXPECT_THROW(validate(o), std::invalid_argument);
  o.name_check_s = 601;
  EXPECT_THROW(validate(o), std::invalid_argument);
  o.name_check_s = 0;
  EXPECT_NO_THROW(validate(o));
}

}  // namespace
}  // namespace pma::optimizer
