#include "daasim/core/png_gray.h"

#include <isa-l/igzip_lib.h>
#include <libdeflate.h>
#include <sys/stat.h>

#if defined(__SSE2__)
#include <immintrin.h>
#endif

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <new>

#include "daasim/core/error.h"

namespace daasim {
namespace {

constexpr uint8_t kSignature[8] = {137, 'P', 'N', 'G', '\r', '\n', 26, '\n'};
// Deflate emits at most 258 bytes per 2 bits (a 1-bit length code and a 1-bit distance
// code), so no valid stream of n bytes inflates to more than 1032 n. Checking this before
// allocating keeps a 60-byte file that claims 16k x 16k from costing 256 MiB.
constexpr uint64_t kMaxDeflateRatio = 1032;
// libpng's default limit on each side (PNG_USER_WIDTH_MAX, PNG_USER_HEIGHT_MAX): a larger
// frame is cv::imread's to refuse, as it was before this decoder.
constexpr uint32_t kLibpngMaxSide = 1000000;
// A file larger than any handled frame's scanlines plus this much (chunk overhead, stored
// blocks, ancillary chunks) is left to the fallback without being read.
constexpr uint64_t kMaxFileSlackBytes = uint64_t{1} << 24;

uint32_t Be32(const uint8_t* p) {
  return uint32_t{p[0]} << 24 | uint32_t{p[1]} << 16 | uint32_t{p[2]} << 8 | uint32_t{p[3]};
}

bool IsLetter(uint8_t c) { return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z'); }

// Chunk types are four ASCII letters; anything else is shown escaped by Error.
std::string TypeText(const uint8_t* t) { return std::string(reinterpret_cast<const char*>(t), 4); }

[[noreturn]] void Bad(const std::string& what, const std::string& value, const std::string& name) {
  throw Error("cannot decode image: " + what, value, name);
}

uint8_t Paeth(int a, int b, int c) {
  const int p = a + b - c;
  const int pa = std::abs(p - a), pb = std::abs(p - b), pc = std::abs(p - c);
  if (pa <= pb && pa <= pc) return static_cast<uint8_t>(a);
  return static_cast<uint8_t>(pb <= pc ? b : c);
}

// Reverses one row's filter (PNG spec 9.2, one byte per pixel). `prev` is the row above
// as decoded, all zeros for the first row.
void Unfilter(int filter, const uint8_t* in, const uint8_t* prev, int width, uint8_t* out) {
  switch (filter) {
    case 0:
      std::memcpy(out, in, width);
      break;
    case 1: {
      // A prefix sum (mod 256). Byte by byte each waits for its left neighbour; 16 at a
      // time it is four shifted adds and the carry of the block before.
      int i = 0;
      uint8_t left = 0;
#if defined(__SSE2__)
      __m128i carry = _mm_setzero_si128();
      for (; i + 16 <= width; i += 16) {
        __m128i x = _mm_loadu_si128(reinterpret_cast<const __m128i*>(in + i));
        x = _mm_add_epi8(x, _mm_slli_si128(x, 1));
        x = _mm_add_epi8(x, _mm_slli_si128(x, 2));
        x = _mm_add_epi8(x, _mm_slli_si128(x, 4));
        x = _mm_add_epi8(x, _mm_slli_si128(x, 8));
        x = _mm_add_epi8(x, carry);
        _mm_storeu_si128(reinterpret_cast<__m128i*>(out + i), x);
        // Byte 15 everywhere (SSE2 has no byte shuffle).
        const __m128i last = _mm_srli_si128(x, 15);
        carry = _mm_shuffle_epi32(_mm_shufflelo_epi16(_mm_unpacklo_epi8(last, last), 0), 0);
      }
      if (i > 0) left = out[i - 1];
#endif
      for (; i < width; ++i) out[i] = left = static_cast<uint8_t>(in[i] + left);
      break;
    }
    case 2:
#pragma omp simd
      for (int i = 0; i < width; ++i) out[i] = static_cast<uint8_t>(in[i] + prev[i]);
      break;
    case 3: {
      int left = 0;
      for (int i = 0; i < width; ++i) {
        out[i] = static_cast<uint8_t>(in[i] + ((left + prev[i]) >> 1));
        left = out[i];
      }
      break;
    }
    case 4: {
      int left = 0, up_left = 0;
      for (int i = 0; i < width; ++i) {
        out[i] = static_cast<uint8_t>(in[i] + Paeth(left, prev[i], up_left));
        left = out[i];
        up_left = prev[i];
      }
      break;
    }
    default:
      DAASIM_CHECK(false);  // filter bytes are checked before
  }
}

}  // namespace

PngGrayDecoder::PngGrayDecoder()
    : inflater_(libdeflate_alloc_decompressor()), isal_(std::make_unique<inflate_state>()) {
  if (inflater_ == nullptr) throw std::bad_alloc();
}

PngGrayDecoder::~PngGrayDecoder() { libdeflate_free_decompressor(inflater_); }

bool PngGrayDecoder::Decode(const uint8_t* data, size_t size, const std::string& name,
                            Image8* out) {
  if (size < sizeof(kSignature) || std::memcmp(data, kSignature, sizeof(kSignature)) != 0) {
    return false;  // not a PNG: the fallback reports it (or reads another format)
  }
  // Walks the chunks: every length within the file, every CRC, IHDR first, IDATs
  // consecutive, IEND last. Nothing is written to `out` until the image is known good.
  size_t pos = sizeof(kSignature);
  uint32_t width = 0, height = 0;
  bool have_ihdr = false, seen_idat = false, idat_ended = false, have_iend = false;
  idat_.clear();
  while (pos < size && !have_iend) {
    if (size - pos < 12) Bad("truncated chunk header", ToText(size - pos) + " bytes left", name);
    const uint32_t length = Be32(data + pos);
    const uint8_t* type = data + pos + 4;
    const uint8_t* body = data + pos + 8;
    if (length > 0x7fffffffu) Bad("chunk length above 2^31-1", ToText(length), name);
    if (length > size - pos - 12) {
      Bad("truncated file: chunk " + TypeText(type) + " runs past the end of the file",
          ToText(length) + " bytes", name);
    }
    if (!std::all_of(type, type + 4, IsLetter)) Bad("invalid chunk type", TypeText(type), name);
    const uint32_t crc = libdeflate_crc32(0, type, size_t{4} + length);
    if (crc != Be32(body + length)) {
      // libpng only warns on an ancillary chunk's bad CRC (its pixels are fine): its call.
      if ((type[0] & 0x20) != 0) return false;
      Bad("CRC mismatch in chunk " + TypeText(type), "", name);
    }
    pos += size_t{12} + length;

    const bool is_idat = std::memcmp(type, "IDAT", 4) == 0;
    if (!have_ihdr) {
      if (std::memcmp(type, "IHDR", 4) != 0) Bad("first chunk is not IHDR", TypeText(type), name);
      if (length != 13) Bad("IHDR length is not 13", ToText(length), name);
      width = Be32(body);
      height = Be32(body + 4);
      const uint8_t depth = body[8], colour = body[9], compression = body[10], filter = body[11],
                    interlace = body[12];
      // Another flavour (or an invalid combination, which libpng then names) is not ours.
      if (depth != 8 || colour != 0 || interlace != 0) return false;
      if (width == 0 || height == 0 || width > 0x7fffffffu || height > 0x7fffffffu) {
        Bad("image size must be 1..2^31-1 on each side", ToText(width) + "x" + ToText(height),
            name);
      }
      if (width > kLibpngMaxSide || height > kLibpngMaxSide) return false;
      if (compression != 0) Bad("unknown compression method", ToText(int{compression}), name);
      if (filter != 0) Bad("unknown filter method", ToText(int{filter}), name);
      have_ihdr = true;
    } else if (is_idat) {
      if (idat_ended) Bad("IDAT chunks are not consecutive", "", name);
      seen_idat = true;
      idat_.insert(idat_.end(), body, body + length);
    } else {
      idat_ended = seen_idat;
      if (std::memcmp(type, "IEND", 4) == 0) {
        if (length != 0) Bad("IEND chunk is not empty", ToText(length) + " bytes", name);
        have_iend = true;
      } else if (std::memcmp(type, "IHDR", 4) == 0) {
        Bad("second IHDR chunk", "", name);
      } else if (std::memcmp(type, "PLTE", 4) == 0) {
        // Forbidden in a grey image; libpng ignores it with a warning. Its call.
        return false;
      } else if ((type[0] & 0x20) == 0) {
        // libpng refuses unknown critical chunks too; we say which one.
        Bad("unknown critical chunk", TypeText(type), name);
      }
      // Ancillary chunks (tEXt, gAMA, pHYs, tRNS, ...) change no pixel values as
      // cv::imread returns them: skipped.
    }
  }
  if (!have_iend) Bad("truncated file: no IEND chunk", "", name);
  if (!seen_idat) Bad("no IDAT chunk", "", name);

  const uint64_t raw_bytes = uint64_t{height} * (uint64_t{width} + 1);
  if (raw_bytes > kPngGrayMaxRawBytes) {
    Bad("image too large (at most " + ToText(kPngGrayMaxRawBytes) + " bytes of scanlines)",
        ToText(width) + "x" + ToText(height), name);
  }
  if (raw_bytes > kMaxDeflateRatio * idat_.size()) {
    Bad("IDAT data too short for the image size", ToText(width) + "x" + ToText(height), name);
  }
  if (raw_capacity_ < raw_bytes) {
    raw_.reset(new uint8_t[raw_bytes]);
    raw_capacity_ = raw_bytes;
  }
  // ISA-L inflates these frames ~1.7x faster than libdeflate (its AVX2/AVX-512 Huffman
  // decoding), and checks the zlib header and Adler-32 as libdeflate does. Only a stream
  // it inflates whole into exactly raw_bytes is taken from it; for every other stream
  // libdeflate's verdict decides, so what is decoded, refused or left to the fallback is
  // what it was.
  isal_inflate_init(isal_.get());
  isal_->crc_flag = ISAL_ZLIB;
  isal_->next_in = idat_.data();
  isal_->avail_in = static_cast<uint32_t>(idat_.size());
  isal_->next_out = raw_.get();
  isal_->avail_out = static_cast<uint32_t>(raw_bytes);
  const bool inflated = idat_.size() <= UINT32_MAX &&
                        isal_inflate_stateless(isal_.get()) == ISAL_DECOMP_OK &&
                        isal_->total_out == raw_bytes;
  // Without an actual-size pointer libdeflate demands exactly raw_bytes of output.
  switch (inflated ? LIBDEFLATE_SUCCESS
                   : libdeflate_zlib_decompress(inflater_, idat_.data(), idat_.size(), raw_.get(),
                                                raw_bytes, nullptr)) {
    case LIBDEFLATE_SUCCESS:
      break;
    case LIBDEFLATE_SHORT_OUTPUT:
      Bad("image data ends early (expected " + ToText(raw_bytes) + " bytes of scanlines)", "",
          name);
    case LIBDEFLATE_INSUFFICIENT_SPACE:
      return false;  // more data than the image needs: libpng warns and decodes; its call
    default:
      // libdeflate says BAD_DATA for a broken stream and for a wrong Adler-32 alike; libpng
      // refuses the first and only warns on the second: its call.
      return false;
  }

  const int w = static_cast<int>(width), h = static_cast<int>(height);
  const size_t stride = size_t{width} + 1;
  for (int r = 0; r < h; ++r) {
    const uint8_t filter = raw_[static_cast<size_t>(r) * stride];
    if (filter > 4) Bad("bad filter type in row " + ToText(r), ToText(int{filter}), name);
  }
  if (zeros_.size() < width) zeros_.assign(width, 0);
  if (!out->SameSize(w, h)) out->Resize(w, h);
  for (int r = 0; r < h; ++r) {
    const uint8_t* in = raw_.get() + static_cast<size_t>(r) * stride;
    Unfilter(in[0], in + 1, r == 0 ? zeros_.data() : out->row(r - 1), w, out->row(r));
  }
  return true;
}

bool PngGrayDecoder::DecodeFile(const std::string& path, Image8* out) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (f == nullptr) return false;
  // Only a regular file of a plausible size whose first bytes are a PNG's is read whole:
  // anything else (a directory, a 100 GB file named .png) is the fallback's to name.
  struct stat st;
  uint8_t head[sizeof(kSignature)];
  bool ok = ::fstat(::fileno(f), &st) == 0 && S_ISREG(st.st_mode) &&
            static_cast<uint64_t>(st.st_size) <= kPngGrayMaxRawBytes + kMaxFileSlackBytes &&
            std::fread(head, 1, sizeof(head), f) == sizeof(head) &&
            std::memcmp(head, kSignature, sizeof(head)) == 0;
  if (ok) {
    file_.resize(static_cast<size_t>(st.st_size));
    std::memcpy(file_.data(), head, sizeof(head));
    const size_t rest = file_.size() - sizeof(head);
    ok = std::fread(file_.data() + sizeof(head), 1, rest, f) == rest &&
         std::fgetc(f) == EOF;  // the file did not grow while being read
  }
  std::fclose(f);
  return ok && Decode(file_.data(), file_.size(), path, out);
}

}  // namespace daasim
