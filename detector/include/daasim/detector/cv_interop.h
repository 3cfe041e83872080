#pragma once
// Zero-copy views between daasim::ImageT and cv::Mat (detector and app only; core does
// not depend on OpenCV).

#include <opencv2/core.hpp>

#include "daasim/core/image.h"

namespace daasim::detector {

inline cv::Mat AsMat(Image8& im) { return cv::Mat(im.height(), im.width(), CV_8UC1, im.data()); }
inline cv::Mat AsMat(const Image8& im) {
  return cv::Mat(im.height(), im.width(), CV_8UC1, const_cast<uint8_t*>(im.data()));
}
inline cv::Mat AsMat(ImageF& im) { return cv::Mat(im.height(), im.width(), CV_32FC1, im.data()); }
inline cv::Mat AsMat(const ImageF& im) {
  return cv::Mat(im.height(), im.width(), CV_32FC1, const_cast<float*>(im.data()));
}

}  // namespace daasim::detector
