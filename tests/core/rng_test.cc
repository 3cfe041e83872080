#include "daasim/core/rng.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace daasim {
namespace {

TEST(RngTest, SameSeedSameStreamDifferentSeedDifferent) {
  Rng a(42), b(42), c(43);
  bool differs = false;
  for (int i = 0; i < 100; ++i) {
    const uint64_t x = a.NextU64();
    EXPECT_EQ(x, b.NextU64());
    differs |= x != c.NextU64();
  }
  EXPECT_TRUE(differs);
}

TEST(RngTest, DerivedSeedsAreDistinct) {
  std::vector<uint64_t> seeds;
  for (uint64_t i = 0; i < 1000; ++i) seeds.push_back(Rng::DeriveSeed(7, i));
  std::sort(seeds.begin(), seeds.end());
  EXPECT_EQ(std::unique(seeds.begin(), seeds.end()), seeds.end());
  EXPECT_NE(Rng::DeriveSeed(7, 0), Rng::DeriveSeed(8, 0));
}

TEST(RngTest, UniformAndNormalMoments) {
  Rng r(1);
  const int n = 200000;
  double su = 0, sn = 0, sn2 = 0;
  for (int i = 0; i < n; ++i) {
    const double u = r.Uniform();
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    su += u;
    const double z = r.Normal();
    sn += z;
    sn2 += z * z;
  }
  EXPECT_NEAR(su / n, 0.5, 0.005);
  EXPECT_NEAR(sn / n, 0.0, 0.01);
  EXPECT_NEAR(sn2 / n, 1.0, 0.02);  // sd of the mean of z^2 is 0.003
}

TEST(RngTest, UniformIntCoversRangeEvenly) {
  Rng r(3);
  int counts[5] = {};
  for (int i = 0; i < 50000; ++i) {
    const int k = r.UniformInt(-2, 2);
    ASSERT_GE(k, -2);
    ASSERT_LE(k, 2);
    ++counts[k + 2];
  }
  for (int c : counts) EXPECT_NEAR(c, 10000, 400);
}

TEST(RngTest, PoissonMeanEqualsVariance) {
  for (double lambda : {0.5, 4.0, 30.0, 200.0}) {
    Rng r(9);
    const int n = 100000;
    double s = 0, s2 = 0;
    for (int i = 0; i < n; ++i) {
      const double k = r.Poisson(lambda);
      s += k;
      s2 += k * k;
    }
    const double mean = s / n, var = s2 / n - mean * mean;
    EXPECT_NEAR(mean, lambda, 0.03 * lambda + 0.01) << lambda;
    EXPECT_NEAR(var, lambda, 0.05 * lambda + 0.02) << lambda;
  }
}

}  // namespace
}  // namespace daasim
