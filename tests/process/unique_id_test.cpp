#include "process/unique_id.hpp"

#include <gtest/gtest.h>

#include <set>

namespace pma {
namespace {

TEST(UniqueId, TenThousandIdsAreDistinct) {
  std::set<std::uint64_t> ids;
  for (int i = 0; i < 10000; ++i) ids.insert(random_id64());
  EXPECT_EQ(ids.size(), 10000u);
}

TEST(UniqueId, HexIsSixteenLowerCaseDigits) {
  EXPECT_EQ(id_hex(0), "0000000000000000");
  EXPECT_EQ(id_hex(0x0123456789abcdefULL), "0123456789abcdef");
  EXPECT_EQ(id_hex(~0ULL), "ffffffffffffffff");
  std::set<std::string> texts;
  for (int i = 0; i < 1000; ++i) {
    const std::string t = random_id_hex();
    ASSERT_EQ(t.size(), 16u);
    EXPECT_EQ(t.find_first_not_of("0123456789abcdef"), std::string::npos) << t;
    texts.insert(t);
  }
  EXPECT_EQ(texts.size(), 1000u);
}

TEST(UniqueId, HostPrefixKeepsTheNameCharactersAndItsLength) {
  const std::string host = host_name_prefix(8);
  EXPECT_LE(host.size(), 8u);
  EXPECT_EQ(host.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_.-"),
            std::string::npos)
      << host;
  EXPECT_EQ(host_name_prefix(0), "");
  EXPECT_EQ(host_name_prefix(64).substr(0, host.size()), host);
}

}  // namespace
}  // namespace pma
