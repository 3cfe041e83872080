#pragma once
// Writers into a StagedOutputDir (core/output_dir.h) that need OpenCV, which core does
// not link.

#include <string>

#include "daasim/core/output_dir.h"

namespace cv {
class Mat;
}

namespace daasim::app {

// Writes `map` as a 32-bit float TIFF at maps/<name>_<frame, 6 digits>.tiff in `out`.
void WriteFloatMap(const StagedOutputDir& out, const std::string& name, int frame,
                   const cv::Mat& map);

}  // namespace daasim::app
