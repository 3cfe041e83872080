#pragma once
// Frame sources for `daasim detect`: a video file OpenCV can read, a folder of image
// frames (sorted by file name), or the built-in synthetic sequence. All give 8-bit gray.

#include <memory>
#include <string>

#include "daasim/core/image.h"

namespace daasim::pipeline {

inline constexpr int kMinFrameSide_px = 8;

class FrameSource {
 public:
  virtual ~FrameSource() = default;
  // Fills `frame` with the next frame; false at the end. Throws daasim::Error for a frame
  // that cannot be decoded or whose size differs from the first frame's.
  virtual bool Next(Image8* frame) = 0;
  // Frame count when known in advance (folders, synthetic), else -1.
  virtual int FrameCount() const = 0;
  // Name of the current frame (file name or "frame N") for messages.
  virtual std::string CurrentName() const = 0;
};

// Opens `path` as a folder of .png/.jpg/.jpeg/.tif/.tiff frames or as a video. Checks
// what can be checked before any frame is processed: existence, readability, a
// non-image file in the folder, zero frames, and the first frame's size (at least
// kMinFrameSide_px on each side). Colour is converted to gray (OpenCV's BGR→gray
// weights); 16-bit frames are scaled to 8 bits by 1/257. 8-bit grey PNG frames are read
// by core's PngGrayDecoder (the same pixels, ~2.5x faster), all others by OpenCV; a grey
// PNG it calls broken is given to OpenCV too, and is an error only if OpenCV refuses it.
std::unique_ptr<FrameSource> OpenFrameSource(const std::string& path);

}  // namespace daasim::pipeline
