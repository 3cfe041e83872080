#pragma once
// Image files and video through OpenCV's imgcodecs and videoio, loaded on first use.
//
// Those two libraries bring in ~220 shared libraries (FFmpeg, GDAL, GStreamer, codecs);
// linking them into daasim cost every process 0.19 s of start-up in the dynamic loader,
// as long as 80 frames of `daasim detect`'s loop on 8-bit grey PNG frames (which core's
// PngGrayDecoder reads). They live in a module of their own, libdaasim_media_codecs.so,
// that the first call of any function below opens with dlopen; a process that never reads
// a JPEG or a video, nor writes a PNG, TIFF or video, never loads them.
//
// The module is found at the path the build put it (compiled in), or at the path in the
// environment variable DAASIM_MEDIA_MODULE. If it cannot be loaded, each call throws
// daasim::Error naming the path and dlerror's reason.

#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace daasim::media {

class VideoReader {
 public:
  virtual ~VideoReader() = default;
  // The next frame as OpenCV decodes it (BGR); false at the end of the video.
  virtual bool Read(cv::Mat* frame) = 0;
};

class VideoWriter {
 public:
  // Closes the file (writes the container's trailer).
  virtual ~VideoWriter() = default;
  virtual void Write(const cv::Mat& frame) = 0;
};

// cv::imread(path, IMREAD_ANYDEPTH | IMREAD_ANYCOLOR): empty when OpenCV cannot decode the
// file; throws cv::Exception where imread does (its own size limit).
cv::Mat ReadImage(const std::string& path);
// cv::imwrite, the format chosen by the extension; false when OpenCV cannot write it.
bool WriteImage(const std::string& path, const cv::Mat& image);
// cv::imencode(".png"); false when it fails.
bool EncodePng(const cv::Mat& image, std::vector<uint8_t>* png);
// FFmpeg only: it reads every common format, and the other back ends (GStreamer) print
// pages of noise for a file they cannot open. Null when it cannot open the file.
std::unique_ptr<VideoReader> OpenVideo(const std::string& path);
// A colour video written by FFmpeg with the four-character codec `fourcc` (e.g. "mp4v").
// Null when it cannot be opened.
std::unique_ptr<VideoWriter> CreateVideo(const std::string& path, const std::string& fourcc,
                                         double fps, int width, int height);

// Whether this process has loaded the codecs module (tests).
bool CodecsLoaded();

}  // namespace daasim::media
