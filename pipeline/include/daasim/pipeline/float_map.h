#pragma once
// The filter maps of `daasim run --maps` and `daasim detect --maps`, written into a
// StagedOutputDir (core/output_dir.h; core does not link OpenCV).

#include <string>

#include "daasim/core/output_dir.h"

namespace cv {
class Mat;
}

namespace daasim::pipeline {

// Writes `map` as a 32-bit float TIFF at maps/<name>_<frame, 6 digits>.tiff in `out`.
void WriteFloatMap(const StagedOutputDir& out, const std::string& name, int frame,
                   const cv::Mat& map);

}  // namespace daasim::pipeline
