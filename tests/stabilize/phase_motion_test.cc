#include <gtest/gtest.h>

#include <cmath>

#include "daasim/stabilize/motion.h"
#include "frames.h"

namespace daasim::stabilize {
namespace {

using testing::Shifted;
using testing::Texture;

const double kShifts[][2] = {{0, 0},       {1, 0},     {0, -2},      {3, 4},      {-5, 2},
                             {8, 0},       {0, 8},     {-6, -5},     {0.3, 0.7},  {-1.45, 2.2},
                             {4.5, -3.25}, {7.8, 1.1}, {-2.6, -7.4}, {0.05, -0.5}};

TEST(PhaseMotion, RecoversKnownShiftsWithinATenthOfAPixelRms) {
  PhaseMotion est{PhaseMethodConfig{}};
  const Texture tex(1);
  Rng noise(101);
  double sum = 0;
  int n = 0;
  for (const auto& s : kShifts) {
    est.Reset();
    est.Estimate(Shifted(tex, 0, 0, &noise));
    const MotionEstimate e = est.Estimate(Shifted(tex, s[0], s[1], &noise));
    ASSERT_TRUE(e.valid) << s[0] << "," << s[1] << ": " << e.reason;
    sum += std::pow(e.dx_px - s[0], 2) + std::pow(e.dy_px - s[1], 2);
    ++n;
    std::printf("  shift (%.2f, %.2f): error (%+.3f, %+.3f), confidence %.2f\n", s[0], s[1],
                e.dx_px - s[0], e.dy_px - s[1], e.confidence);
  }
  const double rms = std::sqrt(sum / n);
  std::printf("phase method: RMS error %.4f px over %d shifts\n", rms, n);
  EXPECT_LE(rms, 0.1);
}

TEST(PhaseMotion, FeaturelessSkyGivesNoEstimate) {
  for (bool gradient : {false, true}) {
    PhaseMotion est{PhaseMethodConfig{}};
    Rng noise(gradient ? 17 : 18);
    est.Estimate(testing::Sky(gradient, &noise));
    for (int k = 0; k < 4; ++k) {
      const MotionEstimate e = est.Estimate(testing::Sky(gradient, &noise));
      EXPECT_FALSE(e.valid) << "gradient " << gradient << ": (" << e.dx_px << ", " << e.dy_px
                            << ")";
      if (e.valid) {
        EXPECT_LE(std::hypot(e.dx_px, e.dy_px), 1.0);
      }
    }
  }
}

}  // namespace
}  // namespace daasim::stabilize
