#include "daasim/stabilize/texture.h"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "daasim/core/rng.h"

namespace daasim::stabilize {
namespace {

// The reduced frame is cv::resize INTER_AREA's, bit for bit (its own 4x reduction replaces
// the call for speed): uniform noise hits the half-way sums (rounded to even) often.
TEST(TextureMap, ReducedFrameIsOpenCvsAreaResizeExactly) {
  for (const auto& [w, h] : {std::pair{1024, 768}, std::pair{200, 152}, std::pair{203, 150}}) {
    Image8 frame(w, h);
    Rng rng(7);
    for (size_t i = 0; i < frame.size(); ++i)
      frame.data()[i] = static_cast<uint8_t>(rng.Uniform(0, 256));
    TextureMap map;
    map.Compute(frame, 64);
    cv::Mat expected;
    cv::resize(cv::Mat(h, w, CV_8UC1, frame.data()), expected, cv::Size(w / 4, h / 4), 0, 0,
               cv::INTER_AREA);
    ASSERT_EQ(map.reduced().size(), expected.size()) << w << "x" << h;
    EXPECT_EQ(cv::countNonZero(map.reduced() != expected), 0) << w << "x" << h;
    // With a copy (written in the same pass): the same map, and the frame's exact copy,
    // also into a buffer of another size.
    TextureMap with_copy;
    Image8 copy(17, 3, 9);
    with_copy.Compute(frame, 64, &copy);
    EXPECT_EQ(copy, frame) << w << "x" << h;
    EXPECT_EQ(cv::countNonZero(with_copy.reduced() != expected), 0) << w << "x" << h;
    for (int ty = 0; ty < map.tiles_y(); ++ty)
      for (int tx = 0; tx < map.tiles_x(); ++tx)
        EXPECT_EQ(with_copy.score(tx, ty), map.score(tx, ty)) << w << "x" << h;
  }
}

}  // namespace
}  // namespace daasim::stabilize
