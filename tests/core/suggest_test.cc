#include "daasim/core/suggest.h"

#include <gtest/gtest.h>

namespace daasim {
namespace {

TEST(SuggestTest, FindsCloseSpellingOnly) {
  const std::vector<std::string> flags = {"--maps", "--out", "--algo", "--threshold-hmm"};
  EXPECT_EQ(ClosestMatch("--map", flags), "--maps");
  EXPECT_EQ(ClosestMatch("--threshold-hm", flags), "--threshold-hmm");
  EXPECT_EQ(ClosestMatch("--frobnicate", flags), "");
  EXPECT_EQ(DidYouMean("--algos", flags), " (did you mean '--algo'?)");
  EXPECT_EQ(DidYouMean("zzz", {}), "");
}

}  // namespace
}  // namespace daasim
