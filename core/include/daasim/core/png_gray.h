#pragma once
// A fast decoder for the one PNG flavour daasim writes and monochrome footage mostly is:
// non-interlaced, colour type 0 (grey), bit depth 8. ISA-L inflates the IDAT stream
// (libdeflate decides every stream ISA-L does not inflate cleanly), a noisy 1024x768
// frame decodes ~4.5x faster than with cv::imread (docs/performance.md), and the decoder
// keeps its buffers, so a folder of frames decodes with no allocation per frame. Every other PNG
// (colour, palette, alpha, 16-bit, other depths, interlaced) is "not handled": the caller decodes
// it some other way (pipeline's FolderSource falls back to OpenCV).

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "daasim/core/image.h"

struct libdeflate_decompressor;
struct inflate_state;

namespace daasim {

// Raw (filtered) scanline bytes above which a frame is refused: 256 MiB, a 16k x 16k frame.
inline constexpr size_t kPngGrayMaxRawBytes = size_t{1} << 28;

class PngGrayDecoder {
 public:
  PngGrayDecoder();
  ~PngGrayDecoder();
  PngGrayDecoder(const PngGrayDecoder&) = delete;
  PngGrayDecoder& operator=(const PngGrayDecoder&) = delete;

  // Decodes the PNG in data[0, size) into `out` (its buffer kept when the size matches)
  // and returns true; returns false, with `out` untouched, when the bytes are not a PNG,
  // are a PNG of another flavour, or have a fault libpng only warns about (a bad CRC on
  // an ancillary chunk, more image data than the size needs, a wrong Adler-32, a side
  // above libpng's 1 000 000; and any stream libdeflate cannot inflate): the caller's
  // fallback then decides as before. A file that is the handled flavour but broken (a
  // critical chunk's bad CRC, truncated, chunk order, too little data, bad filter byte,
  // an unknown critical chunk, too large)
  // throws daasim::Error "cannot decode image: ..." with `where` = `name`.
  bool Decode(const uint8_t* data, size_t size, const std::string& name, Image8* out);

  // Reads the file at `path` (into a buffer kept across calls) and decodes it as above.
  // A file that cannot be read, is not a regular file, does not start with the PNG
  // signature or is larger than any handled frame returns false without being read
  // whole: the caller's fallback names the problem.
  bool DecodeFile(const std::string& path, Image8* out);

 private:
  libdeflate_decompressor* inflater_;
  std::unique_ptr<inflate_state> isal_;  // ISA-L's inflate state (87 KB), kept across frames
  std::vector<uint8_t> file_;            // DecodeFile's bytes
  std::vector<uint8_t> idat_;            // the IDAT chunks' data, concatenated
  // Inflated scanlines (filter byte + width bytes each). Not a vector: resizing one
  // would zero up to 256 MiB that inflating overwrites anyway.
  std::unique_ptr<uint8_t[]> raw_;
  size_t raw_capacity_ = 0;
  std::vector<uint8_t> zeros_;  // the row above the first row
};

}  // namespace daasim
