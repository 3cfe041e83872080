#pragma once
// A small PNG writer for the decoder's tests: grey 8-bit images with the filter of each row
// chosen by the test, the zlib stream split into IDAT chunks of any size, Adam7 interlace,
// and the chunk list open to editing so that a test can break one thing at a time. It
// shares no code with core/src/png_gray.cc (the filters here are the forward ones).

#include <libdeflate.h>

#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <vector>

#include "daasim/core/image.h"

namespace daasim::testing {

struct PngChunk {
  std::string type;
  std::vector<uint8_t> data;
  bool bad_crc = false;
};

inline void PutBe32(std::vector<uint8_t>* out, uint32_t v) {
  for (int s = 24; s >= 0; s -= 8) out->push_back(static_cast<uint8_t>(v >> s));
}

inline std::vector<uint8_t> PngBytes(const std::vector<PngChunk>& chunks) {
  std::vector<uint8_t> out = {137, 'P', 'N', 'G', '\r', '\n', 26, '\n'};
  for (const PngChunk& c : chunks) {
    PutBe32(&out, static_cast<uint32_t>(c.data.size()));
    std::vector<uint8_t> typed(c.type.begin(), c.type.end());
    typed.insert(typed.end(), c.data.begin(), c.data.end());
    out.insert(out.end(), typed.begin(), typed.end());
    PutBe32(&out, libdeflate_crc32(0, typed.data(), typed.size()) ^ (c.bad_crc ? 1u : 0u));
  }
  return out;
}

inline PngChunk Ihdr(uint32_t w, uint32_t h, uint8_t depth = 8, uint8_t colour = 0,
                     uint8_t interlace = 0) {
  PngChunk c{"IHDR", {}};
  PutBe32(&c.data, w);
  PutBe32(&c.data, h);
  c.data.insert(c.data.end(), {depth, colour, 0, 0, interlace});
  return c;
}

inline std::vector<uint8_t> Zlib(const std::vector<uint8_t>& raw, int level = 6) {
  libdeflate_compressor* c = libdeflate_alloc_compressor(level);
  std::vector<uint8_t> z(libdeflate_zlib_compress_bound(c, raw.size()));
  z.resize(libdeflate_zlib_compress(c, raw.data(), raw.size(), z.data(), z.size()));
  libdeflate_free_compressor(c);
  return z;
}

inline int PaethPredictor(int a, int b, int c) {
  const int p = a + b - c, pa = std::abs(p - a), pb = std::abs(p - b), pc = std::abs(p - c);
  return pa <= pb && pa <= pc ? a : pb <= pc ? b : c;
}

// One row filtered with `filter` (0..4; any other value is written as is, for tests of
// bad filter bytes, with the row unfiltered). `prev` is the row above, nullptr for none.
inline void FilterRow(int filter, const uint8_t* row, const uint8_t* prev, int w,
                      std::vector<uint8_t>* out) {
  out->push_back(static_cast<uint8_t>(filter));
  for (int i = 0; i < w; ++i) {
    const int a = i > 0 ? row[i - 1] : 0, b = prev ? prev[i] : 0,
              c = prev && i > 0 ? prev[i - 1] : 0;
    int predicted = 0;
    switch (filter) {
      case 1:
        predicted = a;
        break;
      case 2:
        predicted = b;
        break;
      case 3:
        predicted = (a + b) / 2;
        break;
      case 4:
        predicted = PaethPredictor(a, b, c);
        break;
      default:
        break;
    }
    out->push_back(static_cast<uint8_t>(row[i] - predicted));
  }
}

// The filtered scanlines of `image`, row r with filters[r % filters.size()].
inline std::vector<uint8_t> Scanlines(const Image8& image, const std::vector<int>& filters) {
  std::vector<uint8_t> raw;
  for (int r = 0; r < image.height(); ++r) {
    FilterRow(filters[r % filters.size()], image.row(r), r > 0 ? image.row(r - 1) : nullptr,
              image.width(), &raw);
  }
  return raw;
}

// IHDR, the zlib stream of `raw` in IDATs of `idat_size` bytes, IEND.
inline std::vector<PngChunk> GrayChunks(int w, int h, const std::vector<uint8_t>& raw,
                                        size_t idat_size = 8192, uint8_t interlace = 0) {
  std::vector<PngChunk> chunks = {Ihdr(w, h, 8, 0, interlace)};
  const std::vector<uint8_t> z = Zlib(raw);
  for (size_t p = 0; p < z.size(); p += idat_size) {
    const size_t n = std::min(idat_size, z.size() - p);
    chunks.push_back({"IDAT", std::vector<uint8_t>(z.begin() + p, z.begin() + p + n)});
  }
  chunks.push_back({"IEND", {}});
  return chunks;
}

inline std::vector<uint8_t> GrayPng(const Image8& image, const std::vector<int>& filters,
                                    size_t idat_size = 8192) {
  return PngBytes(GrayChunks(image.width(), image.height(), Scanlines(image, filters), idat_size));
}

// Adam7 (PNG spec 8.2): seven sub-images, each row filtered with None; empty passes have
// no scanlines at all.
inline std::vector<uint8_t> InterlacedGrayPng(const Image8& image) {
  static const int kPass[7][4] = {{0, 0, 8, 8}, {4, 0, 8, 8}, {0, 4, 4, 8}, {2, 0, 4, 4},
                                  {0, 2, 2, 4}, {1, 0, 2, 2}, {0, 1, 1, 2}};
  std::vector<uint8_t> raw;
  for (const auto& p : kPass) {
    if (p[0] >= image.width() || p[1] >= image.height()) continue;
    for (int r = p[1]; r < image.height(); r += p[3]) {
      raw.push_back(0);
      for (int c = p[0]; c < image.width(); c += p[2]) raw.push_back(image.at(r, c));
    }
  }
  return PngBytes(GrayChunks(image.width(), image.height(), raw, 8192, 1));
}

}  // namespace daasim::testing
