#include "daasim/core/error.h"

#include <gtest/gtest.h>

namespace daasim {
namespace {

TEST(ErrorTest, MessageNamesWhereWhatAndValue) {
  Error e("must be odd and >= 3", "4", "CmoConfig.length");
  EXPECT_STREQ(e.what(), "CmoConfig.length: must be odd and >= 3 (got 4)");
  EXPECT_EQ(e.value(), "4");
  EXPECT_EQ(e.where(), "CmoConfig.length");
}

TEST(ErrorTest, WithContextPrefixesLocation) {
  Error e = Error("must be > 0", "-1", "speed_mps").WithContext("a.yaml:3:7");
  EXPECT_STREQ(e.what(), "a.yaml:3:7: speed_mps: must be > 0 (got -1)");
}

TEST(ErrorTest, RequireThrowsOnlyWhenFalse) {
  EXPECT_NO_THROW(DAASIM_REQUIRE(1 + 1 == 2, "x", 2, "fine"));
  try {
    DAASIM_REQUIRE(2.5 < 0, "beta", 2.5, "must be negative");
    FAIL();
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "beta: must be negative (got 2.5)");
  }
}

TEST(ErrorDeathTest, CheckAborts) { EXPECT_DEATH(DAASIM_CHECK(1 == 2), "check failed: 1 == 2"); }

}  // namespace
}  // namespace daasim
