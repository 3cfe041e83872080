#pragma once
// The table of functions libdaasim_media_codecs.so exports, shared by the module and the
// loader (codecs.cc). Both are built from one tree, so the version only guards against a
// stale module found through DAASIM_MEDIA_MODULE.

#include "daasim/media/codecs.h"

namespace daasim::media::internal {

inline constexpr int kCodecsModuleVersion = 1;

struct CodecsModule {
  int version;
  cv::Mat (*read_image)(const std::string& path);
  bool (*write_image)(const std::string& path, const cv::Mat& image);
  bool (*encode_png)(const cv::Mat& image, std::vector<uint8_t>* png);
  std::unique_ptr<VideoReader> (*open_video)(const std::string& path);
  std::unique_ptr<VideoWriter> (*create_video)(const std::string& path, const std::string& fourcc,
                                               double fps, int width, int height);
};

}  // namespace daasim::media::internal

// The module's one exported symbol.
extern "C" const daasim::media::internal::CodecsModule* daasim_media_codecs_module();
