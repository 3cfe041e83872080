// libdaasim_media_codecs.so: the OpenCV image and video codecs behind codecs_module.h.
#include "codecs_module.h"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

namespace daasim::media::internal {
namespace {

class OpenCvVideoReader : public VideoReader {
 public:
  explicit OpenCvVideoReader(const std::string& path) { cap_.open(path, cv::CAP_FFMPEG); }
  bool opened() const { return cap_.isOpened(); }
  bool Read(cv::Mat* frame) override { return cap_.read(*frame) && !frame->empty(); }

 private:
  cv::VideoCapture cap_;
};

class OpenCvVideoWriter : public VideoWriter {
 public:
  OpenCvVideoWriter(const std::string& path, const std::string& fourcc, double fps, int width,
                    int height) {
    if (fourcc.size() != 4) return;
    writer_.open(path, cv::CAP_FFMPEG,
                 cv::VideoWriter::fourcc(fourcc[0], fourcc[1], fourcc[2], fourcc[3]), fps,
                 cv::Size(width, height), true);
  }
  bool opened() const { return writer_.isOpened(); }
  void Write(const cv::Mat& frame) override { writer_.write(frame); }

 private:
  cv::VideoWriter writer_;  // its destructor writes the trailer
};

cv::Mat ReadImage(const std::string& path) {
  return cv::imread(path, cv::IMREAD_ANYDEPTH | cv::IMREAD_ANYCOLOR);
}

bool WriteImage(const std::string& path, const cv::Mat& image) { return cv::imwrite(path, image); }

bool EncodePng(const cv::Mat& image, std::vector<uint8_t>* png) {
  return cv::imencode(".png", image, *png);
}

std::unique_ptr<VideoReader> OpenVideo(const std::string& path) {
  auto reader = std::make_unique<OpenCvVideoReader>(path);
  if (!reader->opened()) return nullptr;
  return reader;
}

std::unique_ptr<VideoWriter> CreateVideo(const std::string& path, const std::string& fourcc,
                                         double fps, int width, int height) {
  auto writer = std::make_unique<OpenCvVideoWriter>(path, fourcc, fps, width, height);
  if (!writer->opened()) return nullptr;
  return writer;
}

constexpr CodecsModule kModule{kCodecsModuleVersion, ReadImage, WriteImage, EncodePng, OpenVideo,
                               CreateVideo};

}  // namespace
}  // namespace daasim::media::internal

extern "C" const daasim::media::internal::CodecsModule* daasim_media_codecs_module() {
  return &daasim::media::internal::kModule;
}
