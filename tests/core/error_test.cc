#include "daasim/core/error.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>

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

// True when `s` is valid UTF-8 with no control characters (what a terminal shows as text).
bool IsPlainText(const std::string& s) {
  for (size_t i = 0; i < s.size(); ++i) {
    const unsigned char c = static_cast<unsigned char>(s[i]);
    if (c < 0x20 || c == 0x7F) return false;
    if (c < 0x80) continue;
    const size_t n = (c & 0xE0) == 0xC0 ? 2 : (c & 0xF0) == 0xE0 ? 3 : (c & 0xF8) == 0xF0 ? 4 : 0;
    if (n == 0 || i + n > s.size()) return false;
    for (size_t k = 1; k < n; ++k) {
      if ((static_cast<unsigned char>(s[i + k]) & 0xC0) != 0x80) return false;
    }
    i += n - 1;
  }
  return true;
}

TEST(ErrorTest, AHugeValueIsCutWithItsSize) {
  const std::string huge(10 * 1024 * 1024, 'a');
  Error e("not a number", huge, "--threshold");
  const std::string msg = e.what();
  EXPECT_LT(msg.size(), 150u);
  EXPECT_EQ(msg, "--threshold: not a number (got " + std::string(80, 'a') + "…(10485760 bytes))");
  EXPECT_EQ(e.value().size(), huge.size());  // the accessor keeps the value whole
  // A value of exactly 80 characters is not cut; the cut never splits a character.
  EXPECT_STREQ(Error("x", std::string(80, 'b')).what(),
               ("x (got " + std::string(80, 'b') + ")").c_str());
  std::string greek;
  for (int i = 0; i < 100; ++i) greek += "Δ";
  const std::string cut = Error("x", greek).what();
  EXPECT_TRUE(IsPlainText(cut));
  EXPECT_THAT(cut, ::testing::HasSubstr("…(200 bytes)"));
}

TEST(ErrorTest, BytesThatAreNotPrintableUtf8AreEscaped) {
  const std::string binary("a\0b\xff\xfe\x1b[31mred\x7f\xc3\x28\xe2\x80\xae", 19);
  Error e("unreadable header", binary, "dir/f\nile\x01.csv");
  const std::string msg = e.what();
  EXPECT_TRUE(IsPlainText(msg)) << msg;
  EXPECT_EQ(msg,
            "dir/f\\nile\\x01.csv: unreadable header "
            "(got a\\x00b\\xff\\xfe\\x1b[31mred\\x7f\\xc3(\\u{202e})");
  // Text that is printable UTF-8 passes unchanged.
  EXPECT_STREQ(Error("ΔDSNR ≤ 0", "café", "a.yaml:1:2").what(), "a.yaml:1:2: ΔDSNR ≤ 0 (got café)");
  // Escapes count towards the cut: 30 NULs are 120 characters shown.
  const std::string nuls = Error("x", std::string(30, '\0')).what();
  EXPECT_TRUE(IsPlainText(nuls));
  EXPECT_THAT(nuls, ::testing::HasSubstr("…(30 bytes)"));
  EXPECT_LT(nuls.size(), 110u);
}

TEST(ErrorDeathTest, CheckAborts) { EXPECT_DEATH(DAASIM_CHECK(1 == 2), "check failed: 1 == 2"); }

}  // namespace
}  // namespace daasim
