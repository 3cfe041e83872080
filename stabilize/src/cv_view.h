#pragma once
// Zero-copy cv::Mat views of daasim images (stabilize may not depend on detector, whose
// cv_interop.h does the same).

#include <opencv2/core.hpp>

#include "daasim/core/image.h"

namespace daasim::stabilize::internal {

inline cv::Mat View(const Image8& im) {
  return cv::Mat(im.height(), im.width(), CV_8UC1, const_cast<uint8_t*>(im.data()));
}
inline cv::Mat View(Image8& im) { return cv::Mat(im.height(), im.width(), CV_8UC1, im.data()); }

}  // namespace daasim::stabilize::internal
