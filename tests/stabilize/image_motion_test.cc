#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "daasim/stabilize/motion.h"
#include "frames.h"

namespace daasim::stabilize {
namespace {

using testing::Shifted;
using testing::Texture;

// Known shifts, integer and sub-pixel, 0..8 px, noise 3.5 DN on both frames.
const double kShifts[][2] = {{0, 0},       {1, 0},     {0, -2},      {3, 4},      {-5, 2},
                             {8, 0},       {0, 8},     {-6, -5},     {0.3, 0.7},  {-1.45, 2.2},
                             {4.5, -3.25}, {7.8, 1.1}, {-2.6, -7.4}, {0.05, -0.5}};

template <class Estimator>
double ShiftRms(Estimator* est, uint64_t seed, int* valid_count) {
  const Texture tex(seed);
  Rng noise(seed + 100);
  double sum = 0;
  *valid_count = 0;
  for (const auto& s : kShifts) {
    est->Reset();
    est->Estimate(Shifted(tex, 0, 0, &noise));
    const MotionEstimate e = est->Estimate(Shifted(tex, s[0], s[1], &noise));
    EXPECT_TRUE(e.valid) << s[0] << "," << s[1] << ": " << e.reason;
    if (!e.valid) continue;
    ++*valid_count;
    EXPECT_GT(e.confidence, 0.3);
    sum += std::pow(e.dx_px - s[0], 2) + std::pow(e.dy_px - s[1], 2);
  }
  return std::sqrt(sum / std::max(1, *valid_count));
}

TEST(ImageMotion, RecoversKnownShiftsWithinATenthOfAPixelRms) {
  ImageMotion est{ImageMethodConfig{}};
  int n = 0;
  const double rms = ShiftRms(&est, 1, &n);
  EXPECT_EQ(n, static_cast<int>(std::size(kShifts)));
  EXPECT_LE(rms, 0.1);
  RecordProperty("rms_px", std::to_string(rms));
  std::printf("image method: RMS error %.4f px over %d shifts\n", rms, n);
}

TEST(ImageMotion, FirstFrameHasNoEstimate) {
  ImageMotion est{ImageMethodConfig{}};
  Rng noise(1);
  const MotionEstimate e = est.Estimate(Shifted(Texture(2), 0, 0, &noise));
  EXPECT_FALSE(e.valid);
  EXPECT_EQ(e.reason, "first frame");
}

// The paper's blue-sky caveat: flat sky + noise and a smooth gradient sky give no
// estimate, whatever the true shift.
TEST(ImageMotion, FeaturelessSkyGivesNoEstimate) {
  for (bool gradient : {false, true}) {
    ImageMotion est{ImageMethodConfig{}};
    Rng noise(gradient ? 7 : 8);
    est.Estimate(testing::Sky(gradient, &noise));
    for (int k = 0; k < 4; ++k) {
      const MotionEstimate e = est.Estimate(testing::Sky(gradient, &noise));
      EXPECT_FALSE(e.valid) << "gradient " << gradient << ": (" << e.dx_px << ", " << e.dy_px
                            << ")";
      if (e.valid) {
        EXPECT_LE(std::hypot(e.dx_px, e.dy_px), 1.0);
      }
      EXPECT_NE(e.reason.find("featureless"), std::string::npos) << e.reason;
    }
  }
}

// Sky in the upper half (no texture), texture in a band at the bottom: the estimate
// comes from the textured part only.
TEST(ImageMotion, UsesTheTexturedPartOfAHalfSkyFrame) {
  ImageMotion est{ImageMethodConfig{}};
  const Texture tex(4);
  Rng noise(9);
  auto frame = [&](double dx, double dy) {
    Image8 im = testing::Sky(true, &noise);
    const Image8 t = Shifted(tex, dx, dy, &noise);
    for (int r = 500; r < testing::kH; ++r)
      for (int c = 0; c < testing::kW; ++c) im.at(r, c) = t.at(r, c);
    return im;
  };
  est.Estimate(frame(0, 0));
  const MotionEstimate e = est.Estimate(frame(-3.3, 2.6));
  ASSERT_TRUE(e.valid) << e.reason;
  EXPECT_NEAR(e.dx_px, -3.3, 0.15);
  EXPECT_NEAR(e.dy_px, 2.6, 0.15);
}

// A rendered frame (engagement 1, frame 300, the terrain below the haze band) moved by a
// known sub-pixel shift (cubic interpolation, independent of the estimator) + noise.
TEST(ImageMotion, RecoversKnownShiftsOnARenderedTerrainFrame) {
  const cv::Mat base =
      cv::imread(testing::DataPath("engagement1_f300_terrain.png"), cv::IMREAD_GRAYSCALE);
  ASSERT_FALSE(base.empty());
  ImageMotion est{ImageMethodConfig{}};
  Rng noise(12);
  auto frame = [&](double dx, double dy) {
    cv::Mat moved;
    const cv::Mat m = (cv::Mat_<double>(2, 3) << 1, 0, dx, 0, 1, dy);
    cv::warpAffine(base, moved, m, base.size(), cv::INTER_CUBIC, cv::BORDER_REFLECT);
    Image8 im(moved.cols, moved.rows);
    for (int r = 0; r < moved.rows; ++r)
      for (int c = 0; c < moved.cols; ++c)
        im.at(r, c) = testing::ToDn(moved.at<uint8_t>(r, c) + noise.Normal(0, testing::kNoiseDn));
    return im;
  };
  double sum = 0;
  int n = 0;
  for (const auto& s : kShifts) {
    est.Reset();
    est.Estimate(frame(0, 0));
    const MotionEstimate e = est.Estimate(frame(s[0], s[1]));
    ASSERT_TRUE(e.valid) << s[0] << "," << s[1] << ": " << e.reason;
    sum += std::pow(e.dx_px - s[0], 2) + std::pow(e.dy_px - s[1], 2);
    ++n;
    std::printf("  shift (%.2f, %.2f): error (%+.3f, %+.3f), support %d\n", s[0], s[1],
                e.dx_px - s[0], e.dy_px - s[1], e.support);
  }
  const double rms = std::sqrt(sum / n);
  std::printf("image method, rendered terrain: RMS error %.4f px over %d shifts\n", rms, n);
  EXPECT_LE(rms, 0.1);
}

TEST(CombineVotes, NeedsAgreementAndSupport) {
  ImageMethodConfig c;
  std::vector<ShiftVote> votes;
  for (int i = 0; i < 8; ++i) votes.push_back({1.0 + 0.01 * i, -2.0, i % 3, true});
  MotionEstimate e = CombineVotes(votes, c);
  ASSERT_TRUE(e.valid) << e.reason;
  EXPECT_NEAR(e.dx_px, 1.035, 1e-9);
  EXPECT_EQ(e.support, 8);
  // Scattered votes: no estimate.
  votes.clear();
  for (int i = 0; i < 12; ++i) votes.push_back({1.3 * i - 6, 0.7 * (i % 5), i % 4, true});
  e = CombineVotes(votes, c);
  EXPECT_FALSE(e.valid);
  EXPECT_NE(e.reason.find("agree"), std::string::npos) << e.reason;
  // All agreeing votes in one tile: no estimate.
  votes.assign(8, {2, 2, 0, true});
  EXPECT_FALSE(CombineVotes(votes, c).valid);
  // Too large a shift.
  votes.clear();
  for (int i = 0; i < 8; ++i) votes.push_back({20, 0, i, true});
  e = CombineVotes(votes, c);
  EXPECT_FALSE(e.valid);
  EXPECT_NE(e.reason.find("max_shift_px"), std::string::npos);
}

}  // namespace
}  // namespace daasim::stabilize
