#include "daasim/detector/cmo.h"

#include <gtest/gtest.h>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "daasim/core/error.h"
#include "daasim/core/parallel.h"
#include "daasim/core/rng.h"
#include "daasim/detector/cv_interop.h"

namespace daasim::detector {
namespace {

Image8 RandomImage(int w, int h, uint64_t seed) {
  Rng rng(seed);
  Image8 im(w, h);
  for (size_t i = 0; i < im.size(); ++i)
    im.data()[i] = static_cast<uint8_t>(rng.UniformInt(0, 255));
  return im;
}

// Sparse bright and dark points on a smooth ramp: the features CMO is for, with long
// runs of equal values that uniform noise never has.
Image8 PointsImage(int w, int h, uint64_t seed) {
  Rng rng(seed);
  Image8 im(w, h);
  for (int r = 0; r < h; ++r) {
    for (int c = 0; c < w; ++c) im.at(r, c) = static_cast<uint8_t>(60 + (r + c) % 40);
  }
  for (int n = 0; n < (w * h) / 20 + 1; ++n) {
    im.at(rng.UniformInt(0, h - 1), rng.UniformInt(0, w - 1)) = rng.Uniform() < 0.5 ? 250 : 5;
  }
  return im;
}

// The independent pipeline the issue names: OpenCV close - open per direction, min.
Image8 OpenCvCmo(const Image8& in, int length) {
  const cv::Mat src = AsMat(in);
  cv::Mat cmo[2];
  const cv::Size sizes[2] = {cv::Size(1, length), cv::Size(length, 1)};  // (width, height)
  for (int d = 0; d < 2; ++d) {
    const cv::Mat kernel = cv::getStructuringElement(cv::MORPH_RECT, sizes[d]);
    cv::Mat closing, opening;
    // BORDER_REPLICATE given explicitly: morphology's default border value is special.
    cv::morphologyEx(src, closing, cv::MORPH_CLOSE, kernel, cv::Point(-1, -1), 1,
                     cv::BORDER_REPLICATE);
    cv::morphologyEx(src, opening, cv::MORPH_OPEN, kernel, cv::Point(-1, -1), 1,
                     cv::BORDER_REPLICATE);
    cv::subtract(closing, opening, cmo[d]);
  }
  Image8 out(in.width(), in.height());
  cv::Mat dst = AsMat(out);
  cv::min(cmo[0], cmo[1], dst);
  return out;
}

std::string Where(int w, int h, int length) {
  return std::to_string(w) + "x" + std::to_string(h) + " length " + std::to_string(length);
}

struct Size {
  int w, h;
};
const std::vector<Size> kSizes = {{1, 1},   {2, 3},    {3, 2},    {1, 9},  {9, 1},  {4, 4},
                                  {5, 5},   {7, 3},    {17, 13},  {31, 1}, {1, 31}, {64, 48},
                                  {63, 47}, {101, 77}, {129, 65}, {257, 3}};
const int kLengths[] = {3, 5, 7, 9};

TEST(CmoTest, EqualsOpenCvOnRandomImages) {
  uint64_t seed = 1;
  for (const Size s : kSizes) {
    for (int length : kLengths) {
      const Image8 in = RandomImage(s.w, s.h, seed++);
      const CmoConfig config{length};
      EXPECT_EQ(Cmo(in, config), OpenCvCmo(in, length)) << Where(s.w, s.h, length);
    }
  }
}

TEST(CmoTest, EqualsOpenCvOnPointImages) {
  uint64_t seed = 100;
  for (const Size s : kSizes) {
    for (int length : kLengths) {
      const Image8 in = PointsImage(s.w, s.h, seed++);
      EXPECT_EQ(Cmo(in, CmoConfig{length}), OpenCvCmo(in, length)) << Where(s.w, s.h, length);
    }
  }
}

TEST(CmoTest, EqualsReferenceExactly) {
  uint64_t seed = 200;
  for (const Size s : kSizes) {
    for (int length : {3, 5, 7, 9, 11, 21}) {
      const Image8 in = RandomImage(s.w, s.h, seed++);
      EXPECT_EQ(Cmo(in, CmoConfig{length}), CmoReference(in, CmoConfig{length}))
          << Where(s.w, s.h, length);
    }
  }
}

TEST(CmoTest, ReferenceEqualsOpenCv) {
  const Image8 in = RandomImage(37, 23, 7);
  for (int length : kLengths) EXPECT_EQ(CmoReference(in, CmoConfig{length}), OpenCvCmo(in, length));
}

TEST(CmoTest, FullFrameEqualsOpenCvAndReference) {
  const Image8 in = RandomImage(1024, 768, 42);
  const Image8 fast = Cmo(in);
  EXPECT_EQ(fast, OpenCvCmo(in, 5));
  EXPECT_EQ(fast, CmoReference(in));
}

TEST(CmoTest, ThreadedEqualsSingleThreaded) {
  WorkerPool pool(3);
  for (const Size s : kSizes) {
    const Image8 in = RandomImage(s.w, s.h, 300 + s.w * 1000 + s.h);
    const Image8 single = Cmo(in);
    Image8 threaded;
    Cmo(in, &threaded, pool);
    EXPECT_EQ(threaded, single) << Where(s.w, s.h, 5);
    EXPECT_EQ(Cmo(in, CmoConfig{5, 2}), single) << Where(s.w, s.h, 5);
    CmoFilter filter(CmoConfig{5, 4});
    EXPECT_EQ(filter.Apply(in), single) << Where(s.w, s.h, 5);
  }
}

TEST(CmoTest, FilterReusesOutputAcrossSizes) {
  CmoFilter filter(CmoConfig{7, 2});
  for (const Size s : {Size{64, 48}, Size{5, 3}, Size{200, 100}}) {
    const Image8 in = RandomImage(s.w, s.h, 9);
    EXPECT_EQ(filter.Apply(in), CmoReference(in, CmoConfig{7}));
  }
}

TEST(CmoTest, HandComputedGolden) {
  // A single bright pixel on a flat background survives at its own value minus the
  // background; a 1-px line survives only across its direction (horizontal line:
  // vertical CMO sees it, horizontal does not), so min removes it.
  Image8 in(9, 9, 10);
  in.at(4, 4) = 110;
  for (int c = 0; c < 9; ++c) in.at(1, c) = 200;
  const Image8 y = Cmo(in);
  Image8 expected(9, 9, 0);
  expected.at(4, 4) = 100;
  EXPECT_EQ(y, expected);
}

TEST(CmoTest, DarkPointIsKeptToo) {
  Image8 in(7, 7, 100);
  in.at(3, 3) = 40;
  EXPECT_EQ(Cmo(in).at(3, 3), 60);
}

TEST(CmoTest, EmptyImageGivesEmptyOutput) {
  Image8 out(3, 3, 7);
  Cmo(Image8{}, &out);
  EXPECT_TRUE(out.empty());
}

TEST(CmoTest, ValidateRejectsBadLength) {
  for (int bad : {-1, 0, 1, 2, 4, 6}) {
    try {
      CmoConfig{bad}.Validate();
      FAIL() << bad;
    } catch (const Error& e) {
      EXPECT_EQ(e.where(), "CmoConfig.length");
      EXPECT_EQ(e.value(), std::to_string(bad));
    }
  }
  EXPECT_NO_THROW(CmoConfig{3}.Validate());
  EXPECT_THROW(Cmo(Image8(4, 4), CmoConfig{4}), Error);
  EXPECT_THROW(CmoFilter(CmoConfig{5, 0}), Error);
}

}  // namespace
}  // namespace daasim::detector
