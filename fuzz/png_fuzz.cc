// libFuzzer target: a PNG file through PngGrayDecoder (core/png_gray.h), the fast path of
// `daasim detect` on a folder of frames. Each input is decoded twice: as given (most
// mutations then end at a CRC check), and with every chunk's CRC rewritten to match, so
// that mutations reach the IHDR checks, the zlib stream and the filters. What the second
// decodes must be what OpenCV's libpng decodes from the same bytes, pixel for pixel,
// whenever libpng accepts the file too. (Where it calls a file broken that libpng still
// decodes, FolderSource gives the file to libpng: that direction is not a finding.)

#include <libdeflate.h>

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <opencv2/imgcodecs.hpp>
#include <vector>

#include "daasim/core/png_gray.h"
#include "fuzz_util.h"

namespace {

uint32_t Be32(const uint8_t* p) {
  return uint32_t{p[0]} << 24 | uint32_t{p[1]} << 16 | uint32_t{p[2]} << 8 | uint32_t{p[3]};
}

// Rewrites the CRC of every whole chunk after the 8-byte signature.
void FixCrcs(std::vector<uint8_t>* png) {
  size_t pos = 8;
  while (png->size() >= 12 && pos <= png->size() - 12) {
    const uint32_t length = Be32(png->data() + pos);
    if (length > png->size() - pos - 12) break;
    const uint32_t crc = libdeflate_crc32(0, png->data() + pos + 4, size_t{4} + length);
    uint8_t* at = png->data() + pos + 8 + length;
    for (int i = 0; i < 4; ++i) at[i] = static_cast<uint8_t>(crc >> (24 - 8 * i));
    pos += size_t{12} + length;
  }
}

// OpenCV's decode, empty where it refuses: its size limit throws instead.
cv::Mat Imdecode(const std::vector<uint8_t>& png) {
  try {
    return cv::imdecode(png, cv::IMREAD_ANYDEPTH | cv::IMREAD_ANYCOLOR);
  } catch (const cv::Exception&) {
    return {};
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace daasim;
  static PngGrayDecoder decoder;  // reused across inputs, as FolderSource reuses it
  static Image8 image;
  fuzz::LoadsOrRejects([&] { decoder.Decode(data, size, "fuzz.png", &image); });

  std::vector<uint8_t> fixed(data, data + size);
  FixCrcs(&fixed);
  bool decoded = false;
  if (!fuzz::LoadsOrRejects(
          [&] { decoded = decoder.Decode(fixed.data(), fixed.size(), "fuzz.png", &image); }) ||
      !decoded) {
    return 0;
  }
  if (image.width() < 1 || image.height() < 1) fuzz::Finding("decoded an empty image");
  const cv::Mat theirs = Imdecode(fixed);
  if (theirs.empty()) return 0;  // libpng has limits of its own: nothing to compare
  if (theirs.type() != CV_8UC1 || theirs.cols != image.width() || theirs.rows != image.height() ||
      std::memcmp(theirs.data, image.data(), image.size()) != 0) {
    fuzz::Finding("pixels differ from cv::imdecode's");
  }
  return 0;
}
