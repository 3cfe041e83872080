#include "daasim/app/cli.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "daasim/core/error.h"

namespace daasim::app {
namespace {

using ::testing::HasSubstr;

const std::vector<FlagSpec> kFlags = {
    {"--out", "DIR", ""}, {"--maps", "", ""}, {"--threshold", "X", ""}, {"--count", "N", ""}};

std::string ErrorOf(const std::vector<std::string>& args) {
  try {
    ParseArgs("daasim t", args, kFlags, 0, 1);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(CliTest, ParsesFlagsValuesAndPositionals) {
  auto a =
      ParseArgs("daasim t", {"in.mp4", "--out", "o", "--maps", "--threshold=2.5"}, kFlags, 0, 1);
  ASSERT_EQ(a.positional().size(), 1u);
  EXPECT_EQ(a.positional()[0], "in.mp4");
  EXPECT_EQ(a.GetString("--out", ""), "o");
  EXPECT_TRUE(a.Has("--maps"));
  EXPECT_DOUBLE_EQ(a.GetDouble("--threshold", 0, 0, 10), 2.5);
  EXPECT_EQ(a.GetInt("--count", 7, 0, 10), 7);
}

TEST(CliTest, RejectsBadInputWithOneClearLine) {
  EXPECT_EQ(ErrorOf({"--mapz"}), "daasim t: unknown flag (did you mean '--maps'?) (got --mapz)");
  EXPECT_THAT(ErrorOf({"--out"}), HasSubstr("--out: expects a value DIR"));
  EXPECT_THAT(ErrorOf({"a", "b"}), HasSubstr("unexpected extra argument (got b)"));
  EXPECT_THAT(ErrorOf({"-x"}), HasSubstr("unknown option"));
  EXPECT_THAT(ErrorOf({"--maps=1"}), HasSubstr("takes no value"));
}

TEST(CliTest, NumbersAreCheckedWhereRead) {
  auto a = ParseArgs("daasim t", {"--threshold", "-1", "--count", "3x"}, kFlags, 0, 1);
  EXPECT_THROW(a.GetDouble("--threshold", 0, 0, 10), Error);
  EXPECT_THROW(a.GetInt("--count", 0, 0, 10), Error);
  auto b = ParseArgs("daasim t", {"--threshold", "nan"}, kFlags, 0, 1);
  try {
    b.GetDouble("--threshold", 0, 0, 10);
    FAIL();
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "--threshold: expected a finite number (got nan)");
  }
}

}  // namespace
}  // namespace daasim::app
