#include "daasim/stabilize/motion.h"

#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "frames.h"

namespace daasim::stabilize {
namespace {

using testing::Shifted;
using testing::Texture;

// Both image-based estimators: known shifts on the analytic texture, and the paper's
// blue-sky caveat (flat sky + noise, a smooth gradient sky: no estimate, whatever the
// true shift; never more than 1 px off).
template <class T>
class MotionEstimator : public ::testing::Test {};
struct ImageCase {
  using Estimator = ImageMotion;
  using Config = ImageMethodConfig;
  static constexpr const char* kName = "image method";
};
struct PhaseCase {
  using Estimator = PhaseMotion;
  using Config = PhaseMethodConfig;
  static constexpr const char* kName = "phase method";
};
using Cases = ::testing::Types<ImageCase, PhaseCase>;
TYPED_TEST_SUITE(MotionEstimator, Cases);

TYPED_TEST(MotionEstimator, RecoversKnownShiftsWithinATenthOfAPixelRms) {
  typename TypeParam::Estimator est{typename TypeParam::Config{}};
  const Texture tex(1);
  Rng noise(101);
  const auto frame = [&](double dx, double dy) { return Shifted(tex, dx, dy, &noise); };
  EXPECT_LE(testing::ShiftRms(&est, frame, TypeParam::kName), 0.1);
}

TYPED_TEST(MotionEstimator, FeaturelessSkyGivesNoEstimate) {
  for (bool gradient : {false, true}) {
    typename TypeParam::Estimator est{typename TypeParam::Config{}};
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

TEST(ImageMotion, FirstFrameHasNoEstimate) {
  ImageMotion est{ImageMethodConfig{}};
  Rng noise(1);
  const MotionEstimate e = est.Estimate(Shifted(Texture(2), 0, 0, &noise));
  EXPECT_FALSE(e.valid);
  EXPECT_EQ(e.reason, "first frame");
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
  EXPECT_LE(testing::ShiftRms(&est, frame, "image method, rendered terrain"), 0.1);
}

// The split phase correlation (each patch's spectrum once) is cv::phaseCorrelate up to
// float rounding (the whitening is fused into one pass; OpenCV's divSpectrums rounds a few
// small bins 1-2 ulp otherwise): shifted textured patches with noise, pure noise, and two
// patch sizes.
TEST(PhaseCorrelator, MatchesOpenCvsPhaseCorrelate) {
  const Texture tex(5);
  Rng noise(55);
  const double shifts[][2] = {{0, 0}, {1.3, -0.4}, {-3.7, 2.2}, {6.0, 5.5}};
  for (int n : {64, 128}) {
    PhaseCorrelator pc(n);
    cv::Mat window;
    cv::createHanningWindow(window, cv::Size(n, n), CV_32F);
    for (int k = 0; k < 5; ++k) {
      cv::Mat a(n, n, CV_32F), b(n, n, CV_32F);
      if (k < 4) {
        const Image8 fa = Shifted(tex, 0, 0, &noise),
                     fb = Shifted(tex, shifts[k][0], shifts[k][1], &noise);
        for (int r = 0; r < n; ++r)
          for (int c = 0; c < n; ++c) {
            a.at<float>(r, c) = fa.at(200 + r, 300 + c);
            b.at<float>(r, c) = fb.at(200 + r, 300 + c);
          }
        cv::GaussianBlur(a, a, cv::Size(0, 0), 1.0);
        cv::GaussianBlur(b, b, cv::Size(0, 0), 1.0);
      } else {
        for (int r = 0; r < n; ++r)
          for (int c = 0; c < n; ++c) {
            a.at<float>(r, c) = static_cast<float>(noise.Normal(100, 10));
            b.at<float>(r, c) = static_cast<float>(noise.Normal(100, 10));
          }
      }
      double want_response = 0;
      const cv::Point2d want = cv::phaseCorrelate(a.clone(), b.clone(), window, &want_response);
      cv::Mat sa, sb;
      pc.Spectrum(&a, &sa);
      pc.Spectrum(&b, &sb);
      double response = 0;
      const cv::Point2d got = pc.Correlate(sa, sb, &response);
      EXPECT_NEAR(got.x, want.x, 1e-4) << "n " << n << " case " << k;
      EXPECT_NEAR(got.y, want.y, 1e-4) << "n " << n << " case " << k;
      EXPECT_NEAR(response, want_response, 1e-5) << "n " << n << " case " << k;
      if (k > 0 && k < 4) {
        EXPECT_GT(response, 0.15);  // a real peak, not a degenerate one
      }
    }
  }
}

// PhaseMotion keeps each frame's patch spectra for the next pair: every estimate of a
// sequence equals that of a fresh estimator given only the pair, also when the patches
// move to other tiles (a frame of another texture in between) and after Reset.
TEST(PhaseMotion, CachedSpectraGiveTheEstimatesOfAFreshPair) {
  const Texture tex(6), other(7);
  Rng noise(66);
  std::vector<Image8> frames;
  const double offsets[][2] = {{0, 0}, {1.5, -2.25}, {-0.7, 0.3}, {3.1, 1.9}, {2.0, 2.0}};
  for (const auto& o : offsets) frames.push_back(Shifted(tex, o[0], o[1], &noise));
  frames.insert(frames.begin() + 3, Shifted(other, 0.5, 0.5, &noise));
  PhaseMotion seq{PhaseMethodConfig{}};
  int valid = 0;
  for (int pass = 0; pass < 2; ++pass) {
    seq.Reset();
    EXPECT_FALSE(seq.Estimate(frames[0]).valid);
    for (size_t k = 1; k < frames.size(); ++k) {
      const MotionEstimate got = seq.Estimate(frames[k]);
      PhaseMotion fresh{PhaseMethodConfig{}};
      fresh.Estimate(frames[k - 1]);
      const MotionEstimate want = fresh.Estimate(frames[k]);
      EXPECT_EQ(got.valid, want.valid) << k;
      EXPECT_EQ(got.dx_px, want.dx_px) << k;
      EXPECT_EQ(got.dy_px, want.dy_px) << k;
      EXPECT_EQ(got.confidence, want.confidence) << k;
      EXPECT_EQ(got.reason, want.reason) << k;
      valid += got.valid ? 1 : 0;
    }
  }
  EXPECT_GE(valid, 6);  // the pairs within one texture are estimated
}

// With up to 4 patches the chosen tiles can all move between pairs (the texture moves to
// the other side of the frame): the cache holds the previous frame's old and new patches
// and the current frame's (it had room for 8 spectra and aborted at 3 or 4 patches).
TEST(PhaseMotion, EveryPatchCountSurvivesTheChosenTilesAllChanging) {
  const Texture tex(8);
  Rng noise(67);
  // Full contrast only where x is in [lo, hi) of the frame's width; flat elsewhere.
  const auto framed = [&](double dx, double lo, double hi) {
    Image8 im = Shifted(tex, dx, 0.5 * dx, &noise);
    for (int r = 0; r < im.height(); ++r)
      for (int c = 0; c < im.width(); ++c) {
        const double x = static_cast<double>(c) / im.width();
        if (x < lo || x >= hi) im.at(r, c) = static_cast<uint8_t>(128 + (im.at(r, c) - 128) / 8);
      }
    return im;
  };
  std::vector<Image8> frames;
  for (int k = 0; k < 6; ++k)
    frames.push_back(k < 2 || k == 4 ? framed(0.7 * k, 0, 0.4) : framed(0.7 * k, 0.6, 1));
  for (int patches = 1; patches <= 4; ++patches) {
    PhaseMethodConfig c;
    c.patches = patches;
    PhaseMotion seq(c);
    EXPECT_FALSE(seq.Estimate(frames[0]).valid);
    for (size_t k = 1; k < frames.size(); ++k) {
      const MotionEstimate got = seq.Estimate(frames[k]);
      PhaseMotion fresh(c);
      fresh.Estimate(frames[k - 1]);
      const MotionEstimate want = fresh.Estimate(frames[k]);
      EXPECT_EQ(got.valid, want.valid) << patches << " patches, pair " << k;
      EXPECT_EQ(got.dx_px, want.dx_px) << patches << " patches, pair " << k;
      EXPECT_EQ(got.dy_px, want.dy_px) << patches << " patches, pair " << k;
      EXPECT_EQ(got.reason, want.reason) << patches << " patches, pair " << k;
    }
  }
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
