#include "daasim/pipeline/frame_source.h"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <vector>

#include "daasim/core/error.h"
#include "daasim/core/png_gray.h"
#include "daasim/media/codecs.h"

namespace daasim::pipeline {
namespace fs = std::filesystem;
namespace {

const char* kImageExtensions[] = {".png", ".jpg", ".jpeg", ".tif", ".tiff"};

std::string LowerExtension(const fs::path& p) {
  std::string ext = p.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return std::tolower(c); });
  return ext;
}

bool HasImageExtension(const fs::path& p) {
  const std::string ext = LowerExtension(p);
  return std::any_of(std::begin(kImageExtensions), std::end(kImageExtensions),
                     [&](const char* e) { return ext == e; });
}

// Any OpenCV image (gray/BGR/BGRA, 8/16 bit) to 8-bit gray in `out`.
void ToGray8(const cv::Mat& in, const std::string& where, Image8* out) {
  cv::Mat gray;
  switch (in.channels()) {
    case 1:
      gray = in;
      break;
    case 3:
      cv::cvtColor(in, gray, cv::COLOR_BGR2GRAY);
      break;
    case 4:
      cv::cvtColor(in, gray, cv::COLOR_BGRA2GRAY);
      break;
    default:
      throw Error("unsupported channel count", ToText(in.channels()), where);
  }
  cv::Mat gray8;
  if (gray.depth() == CV_8U) {
    gray8 = gray;
  } else if (gray.depth() == CV_16U) {
    gray.convertTo(gray8, CV_8U, 1.0 / 257.0);
  } else {
    throw Error("unsupported pixel depth (expected 8 or 16 bit)", ToText(gray.depth()), where);
  }
  if (!out->SameSize(gray8.cols, gray8.rows)) out->Resize(gray8.cols, gray8.rows);
  for (int r = 0; r < gray8.rows; ++r) {
    std::copy_n(gray8.ptr<uint8_t>(r), gray8.cols, out->row(r));
  }
}

// Shared checks on frame sizes: first frame sets the size, later ones must match.
class SizeGuard {
 public:
  void Check(const Image8& f, const std::string& where) {
    if (width_ < 0) {
      DAASIM_REQUIRE(f.width() >= kMinFrameSide_px && f.height() >= kMinFrameSide_px, where,
                     ToText(f.width()) + "x" + ToText(f.height()),
                     "frame too small (expected at least " + ToText(kMinFrameSide_px) + "x" +
                         ToText(kMinFrameSide_px) + ")");
      width_ = f.width();
      height_ = f.height();
      return;
    }
    DAASIM_REQUIRE(
        f.SameSize(width_, height_), where, ToText(f.width()) + "x" + ToText(f.height()),
        "frame size differs from the first frame's " + ToText(width_) + "x" + ToText(height_));
  }

 private:
  int width_ = -1, height_ = -1;
};

class FolderSource : public FrameSource {
 public:
  explicit FolderSource(std::vector<fs::path> files) : files_(std::move(files)) {}
  bool Next(Image8* frame) override {
    if (next_ >= files_.size()) return false;
    const fs::path& file = files_[next_++];
    current_ = file.string();
    // 8-bit grey PNG (what daasim writes) decodes faster without OpenCV (core/png_gray.h);
    // any other PNG flavour, and the other formats, go through cv::imread (media/codecs.h).
    // A grey PNG the fast path finds broken is still given to libpng, which tolerates more
    // (a malformed IEND, chunks after the image data): only when it refuses too is the file
    // an error, named by the fast path's more precise reason.
    std::optional<Error> broken;
    if (LowerExtension(file) == ".png") {
      try {
        if (png_.DecodeFile(current_, frame)) {
          guard_.Check(*frame, current_);
          return true;
        }
      } catch (const Error& e) {
        broken = e;
      }
    }
    cv::Mat m;
    std::string refused;  // imread's own size check (CV_IO_MAX_IMAGE_PIXELS) throws
    try {
      m = media::ReadImage(current_);
    } catch (const cv::Exception& e) {
      refused = e.err;
    }
    if (m.empty()) {
      if (broken) throw *broken;
      throw Error(
          refused.empty() ? "cannot decode image" : "cannot decode image: OpenCV refused it",
          refused, current_);
    }
    ToGray8(m, current_, frame);
    guard_.Check(*frame, current_);
    return true;
  }
  int FrameCount() const override { return static_cast<int>(files_.size()); }
  std::string CurrentName() const override { return current_; }

 private:
  std::vector<fs::path> files_;
  size_t next_ = 0;
  std::string current_;
  SizeGuard guard_;
  PngGrayDecoder png_;
};

class VideoSource : public FrameSource {
 public:
  explicit VideoSource(const std::string& path) : path_(path), video_(media::OpenVideo(path)) {
    if (video_ == nullptr) {
      throw Error(
          "cannot open as a video (expected a video file OpenCV can read, or a folder "
          "of frames)",
          "", path);
    }
  }
  bool Next(Image8* frame) override {
    if (!video_->Read(&mat_)) return false;
    ++index_;
    const std::string where = CurrentName();
    ToGray8(mat_, where, frame);
    guard_.Check(*frame, where);
    return true;
  }
  int FrameCount() const override { return -1; }
  std::string CurrentName() const override { return path_ + " frame " + ToText(index_); }

 private:
  std::string path_;
  std::unique_ptr<media::VideoReader> video_;
  cv::Mat mat_;
  int index_ = 0;
  SizeGuard guard_;
};

// Reads the first frame now so that a source with no frames, or an unreadable first
// frame, fails before anything is written; later Next() calls replay it first.
class PrimedSource : public FrameSource {
 public:
  PrimedSource(std::unique_ptr<FrameSource> inner, const std::string& path)
      : inner_(std::move(inner)) {
    if (!inner_->Next(&first_)) throw Error("no frames found", "", path);
  }
  bool Next(Image8* frame) override {
    if (!replayed_) {
      replayed_ = true;
      *frame = first_;
      return true;
    }
    return inner_->Next(frame);
  }
  int FrameCount() const override { return inner_->FrameCount(); }
  std::string CurrentName() const override { return inner_->CurrentName(); }

 private:
  std::unique_ptr<FrameSource> inner_;
  Image8 first_;
  bool replayed_ = false;
};

}  // namespace

std::unique_ptr<FrameSource> OpenFrameSource(const std::string& path) {
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  if (ec && ec != std::errc::no_such_file_or_directory) {
    throw Error("cannot open: " + ec.message(), "", path);
  }
  if (ec || !fs::exists(st)) throw Error("no such file or folder", "", path);
  if (fs::is_directory(st)) {
    std::vector<fs::path> files;
    for (const auto& entry : fs::directory_iterator(path, ec)) {
      const fs::path& p = entry.path();
      if (p.filename().string().rfind('.', 0) == 0) continue;  // hidden files
      // A broken entry (a symlink loop, a dangling link) is named, not thrown past us.
      std::error_code entry_ec;
      const bool is_dir = entry.is_directory(entry_ec);
      if (entry_ec) throw Error("cannot read frame: " + entry_ec.message(), "", p.string());
      if (is_dir) continue;
      if (!HasImageExtension(p)) {
        throw Error("not an image frame (expected .png, .jpg, .jpeg, .tif or .tiff)", "",
                    p.string());
      }
      files.push_back(p);
    }
    if (ec) throw Error("cannot read folder: " + ec.message(), "", path);
    if (files.empty()) throw Error("no frames found (folder has no image files)", "", path);
    std::sort(files.begin(), files.end());
    return std::make_unique<PrimedSource>(std::make_unique<FolderSource>(std::move(files)), path);
  }
  {
    std::ifstream probe(path, std::ios::binary);
    if (!probe) throw Error("cannot read file (permission?)", "", path);
    if (probe.peek() == std::ifstream::traits_type::eof()) throw Error("file is empty", "", path);
  }
  if (HasImageExtension(path)) {
    throw Error("a single image is not a sequence (pass the folder that holds the frames)", "",
                path);
  }
  return std::make_unique<PrimedSource>(std::make_unique<VideoSource>(path), path);
}

}  // namespace daasim::pipeline
