#include "daasim/pipeline/float_map.h"

#include <cstdio>

#include "daasim/core/error.h"
#include "daasim/media/codecs.h"

namespace daasim::pipeline {

void WriteFloatMap(const StagedOutputDir& out, const std::string& name, int frame,
                   const cv::Mat& map) {
  char file[96];
  std::snprintf(file, sizeof(file), "maps/%s_%06d.tiff", name.c_str(), frame);
  cv::Mat f;
  map.convertTo(f, CV_32F);
  const std::string path = out.Path(file);
  if (!media::WriteImage(path, f)) throw Error("cannot write TIFF map", "", path);
}

}  // namespace daasim::pipeline
