#include "daasim/detector/cmo.h"

#include <algorithm>
#include <cstring>

namespace daasim::detector {

void CmoConfig::Validate() const {
  DAASIM_REQUIRE(length >= 3 && length % 2 == 1, "CmoConfig.length", length,
                 "structuring-element length must be odd and >= 3");
  DAASIM_REQUIRE(num_threads >= 1, "CmoConfig.num_threads", num_threads, "must be >= 1");
}

namespace {

// The fast path works on whole rows, one tap at a time: each loop below is a plain
// element-wise min/max over contiguous bytes, which gcc turns into vpmaxub/vpminub on
// full vector registers. Everything a strip touches (a ring of `length` rows for the
// vertical pass, a few padded rows for the horizontal pass) stays in L1.

void MaxInto(uint8_t* __restrict dst, const uint8_t* __restrict src, int n) {
#pragma omp simd
  for (int x = 0; x < n; ++x) dst[x] = std::max(dst[x], src[x]);
}

void MinInto(uint8_t* __restrict dst, const uint8_t* __restrict src, int n) {
#pragma omp simd
  for (int x = 0; x < n; ++x) dst[x] = std::min(dst[x], src[x]);
}

// Sliding 1-D max/min along a padded row: dst[x] = max(src[x .. x + length)).
void SlideMax(const uint8_t* src, int length, uint8_t* dst, int n) {
  std::memcpy(dst, src, n);
  for (int k = 1; k < length; ++k) MaxInto(dst, src + k, n);
}

void SlideMin(const uint8_t* src, int length, uint8_t* dst, int n) {
  std::memcpy(dst, src, n);
  for (int k = 1; k < length; ++k) MinInto(dst, src + k, n);
}

// Replicates the first and last of the n pixels at row[0..n) into `half` pixels on
// each side (row[-half..-1] and row[n..n+half)).
void ReplicateBorder(uint8_t* row, int n, int half) {
  std::memset(row - half, row[0], half);
  std::memset(row + n, row[n - 1], half);
}

// out = min(cv - ov, ch - oh), all of length n.
void CombineRow(const uint8_t* __restrict cv, const uint8_t* __restrict ov,
                const uint8_t* __restrict ch, const uint8_t* __restrict oh, uint8_t* __restrict out,
                int n) {
#pragma omp simd
  for (int x = 0; x < n; ++x) {
    out[x] = std::min(static_cast<uint8_t>(cv[x] - ov[x]), static_cast<uint8_t>(ch[x] - oh[x]));
  }
}

size_t ScratchBytes(int width, int length) {
  const int half = length / 2;
  const size_t padded = static_cast<size_t>(width) + 2 * half;
  return 2 * static_cast<size_t>(length) * width  // vertical rings: dilated, eroded
         + 3 * padded                             // horizontal: input, dilated, eroded
         + 4 * static_cast<size_t>(width);        // close/open rows, both directions
}

// CMO of output rows [r_begin, r_end), any length, one pass per tap. The vertical pass needs the
// dilated/eroded rows r - half .. r + half (clamped), so a strip recomputes `half` rows past each
// end; that is what lets strips run independently on threads.
void CmoStripAnyLength(const Image8& in, Image8* out, int length, int r_begin, int r_end,
                       uint8_t* scratch) {
  const int w = in.width(), h = in.height(), half = length / 2;
  const int padded = w + 2 * half;
  uint8_t* ring_dil = scratch;
  uint8_t* ring_ero = ring_dil + static_cast<size_t>(length) * w;
  uint8_t* pad_in = ring_ero + static_cast<size_t>(length) * w;
  uint8_t* pad_dil = pad_in + padded;
  uint8_t* pad_ero = pad_dil + padded;
  uint8_t* close_v = pad_ero + padded;
  uint8_t* open_v = close_v + w;
  uint8_t* close_h = open_v + w;
  uint8_t* open_h = close_h + w;

  auto clamp_row = [h](int r) { return std::clamp(r, 0, h - 1); };
  auto ring_slot = [length](int r) { return static_cast<size_t>(r % length); };
  // dst = max (or min) over the rows row_of(0 .. length).
  auto max_rows = [&](auto row_of, uint8_t* dst) {
    std::memcpy(dst, row_of(0), w);
    for (int k = 1; k < length; ++k) MaxInto(dst, row_of(k), w);
  };
  auto min_rows = [&](auto row_of, uint8_t* dst) {
    std::memcpy(dst, row_of(0), w);
    for (int k = 1; k < length; ++k) MinInto(dst, row_of(k), w);
  };
  auto dilate_erode_row = [&](int r) {
    auto input_row = [&](int k) { return in.row(clamp_row(r - half + k)); };
    max_rows(input_row, ring_dil + ring_slot(r) * w);
    min_rows(input_row, ring_ero + ring_slot(r) * w);
  };

  // Ring invariant at output row r: it holds rows max(0, r-half) .. min(h-1, r+half),
  // at most `length` consecutive rows, so their slots r % length are distinct.
  for (int r = std::max(0, r_begin - half); r <= std::min(h - 1, r_begin + half - 1); ++r) {
    dilate_erode_row(r);
  }
  for (int r = r_begin; r < r_end; ++r) {
    if (r + half <= h - 1) dilate_erode_row(r + half);
    // Vertical: close = erode(dilated), open = dilate(eroded), rows clamped.
    min_rows([&](int k) { return ring_dil + ring_slot(clamp_row(r - half + k)) * w; }, close_v);
    max_rows([&](int k) { return ring_ero + ring_slot(clamp_row(r - half + k)) * w; }, open_v);

    // Horizontal: each step pads its own input by replication.
    std::memcpy(pad_in + half, in.row(r), w);
    ReplicateBorder(pad_in + half, w, half);
    SlideMax(pad_in, length, pad_dil + half, w);
    SlideMin(pad_in, length, pad_ero + half, w);
    ReplicateBorder(pad_dil + half, w, half);
    ReplicateBorder(pad_ero + half, w, half);
    SlideMin(pad_dil, length, close_h, w);
    SlideMax(pad_ero, length, open_h, w);

    CombineRow(close_v, open_v, close_h, open_h, out->row(r), w);
  }
}

// The same for a length known at compile time: every stage is one pass over the row
// with all taps in registers, and the vertical and horizontal close/open meet in the
// final pass, so each row costs three passes instead of some forty.

// dil[j] = max over t of src[t][j], ero[j] = the min (src[t] = rows, or one row shifted).
template <int kLen>
void DilateErode(const uint8_t* const* src_in, uint8_t* __restrict dil, uint8_t* __restrict ero,
                 int n) {
  const uint8_t* src[kLen];
  for (int t = 0; t < kLen; ++t) src[t] = src_in[t];
#pragma omp simd
  for (int j = 0; j < n; ++j) {
    uint8_t hi = src[0][j], lo = hi;
    for (int t = 1; t < kLen; ++t) {
      const uint8_t v = src[t][j];
      hi = v > hi ? v : hi;
      lo = v < lo ? v : lo;
    }
    dil[j] = hi;
    ero[j] = lo;
  }
}

// out = min(close_v - open_v, close_h - open_h): close_v/open_v from the ring rows of
// dilated/eroded rows, close_h/open_h from the padded dilated/eroded row.
template <int kLen>
void CloseOpenCombine(const uint8_t* const* dil_rows_in, const uint8_t* const* ero_rows_in,
                      const uint8_t* pad_dil, const uint8_t* pad_ero, uint8_t* __restrict out,
                      int n) {
  const uint8_t* dil_rows[kLen];
  const uint8_t* ero_rows[kLen];
  for (int t = 0; t < kLen; ++t) {
    dil_rows[t] = dil_rows_in[t];
    ero_rows[t] = ero_rows_in[t];
  }
#pragma omp simd
  for (int j = 0; j < n; ++j) {
    uint8_t close_v = dil_rows[0][j], open_v = ero_rows[0][j];
    uint8_t close_h = pad_dil[j], open_h = pad_ero[j];
    for (int t = 1; t < kLen; ++t) {
      const uint8_t dv = dil_rows[t][j], ev = ero_rows[t][j];
      const uint8_t dh = pad_dil[j + t], eh = pad_ero[j + t];
      close_v = dv < close_v ? dv : close_v;
      open_v = ev > open_v ? ev : open_v;
      close_h = dh < close_h ? dh : close_h;
      open_h = eh > open_h ? eh : open_h;
    }
    const uint8_t cmo_v = static_cast<uint8_t>(close_v - open_v);
    const uint8_t cmo_h = static_cast<uint8_t>(close_h - open_h);
    out[j] = cmo_v < cmo_h ? cmo_v : cmo_h;
  }
}

template <int kLen>
void CmoStripFixed(const Image8& in, Image8* out, int r_begin, int r_end, uint8_t* scratch) {
  constexpr int kHalf = kLen / 2;
  const int w = in.width(), h = in.height();
  const int padded = w + 2 * kHalf;
  uint8_t* ring_dil = scratch;
  uint8_t* ring_ero = ring_dil + static_cast<size_t>(kLen) * w;
  uint8_t* pad_in = ring_ero + static_cast<size_t>(kLen) * w;
  uint8_t* pad_dil = pad_in + padded;
  uint8_t* pad_ero = pad_dil + padded;
  auto clamp_row = [h](int r) { return std::clamp(r, 0, h - 1); };
  auto ring_slot = [](int r) { return static_cast<size_t>(r % kLen); };
  const uint8_t* taps[kLen];
  const uint8_t* taps2[kLen];
  auto dilate_erode_row = [&](int r) {
    for (int t = 0; t < kLen; ++t) taps[t] = in.row(clamp_row(r - kHalf + t));
    DilateErode<kLen>(taps, ring_dil + ring_slot(r) * w, ring_ero + ring_slot(r) * w, w);
  };
  // Ring invariant as in CmoStripAnyLength.
  for (int r = std::max(0, r_begin - kHalf); r <= std::min(h - 1, r_begin + kHalf - 1); ++r) {
    dilate_erode_row(r);
  }
  for (int r = r_begin; r < r_end; ++r) {
    if (r + kHalf <= h - 1) dilate_erode_row(r + kHalf);
    // Horizontal dilate/erode of the replicate-padded row, then pad their results.
    std::memcpy(pad_in + kHalf, in.row(r), w);
    ReplicateBorder(pad_in + kHalf, w, kHalf);
    for (int t = 0; t < kLen; ++t) taps[t] = pad_in + t;
    DilateErode<kLen>(taps, pad_dil + kHalf, pad_ero + kHalf, w);
    ReplicateBorder(pad_dil + kHalf, w, kHalf);
    ReplicateBorder(pad_ero + kHalf, w, kHalf);
    for (int t = 0; t < kLen; ++t) {
      const size_t slot = ring_slot(clamp_row(r - kHalf + t)) * w;
      taps[t] = ring_dil + slot;
      taps2[t] = ring_ero + slot;
    }
    CloseOpenCombine<kLen>(taps, taps2, pad_dil, pad_ero, out->row(r), w);
  }
}

void CmoStrip(const Image8& in, Image8* out, int length, int r_begin, int r_end, uint8_t* scratch) {
  switch (length) {
    case 3:
      return CmoStripFixed<3>(in, out, r_begin, r_end, scratch);
    case 5:
      return CmoStripFixed<5>(in, out, r_begin, r_end, scratch);
    case 7:
      return CmoStripFixed<7>(in, out, r_begin, r_end, scratch);
    case 9:
      return CmoStripFixed<9>(in, out, r_begin, r_end, scratch);
    default:
      return CmoStripAnyLength(in, out, length, r_begin, r_end, scratch);
  }
}

// Splits the rows into `strips` pieces and runs them on `pool` (one strip per thread).
void CmoRun(const Image8& in, Image8* out, const CmoConfig& config, WorkerPool* pool,
            std::vector<std::vector<uint8_t>>* scratch) {
  config.Validate();
  DAASIM_REQUIRE(out != nullptr, "Cmo", "null", "output image must not be null");
  DAASIM_REQUIRE(out != &in, "Cmo", "in == out", "output must not alias the input");
  if (!out->SameSize(in)) out->Resize(in.width(), in.height());
  if (in.empty()) return;
  const int h = in.height();
  const int strips = pool == nullptr ? 1 : pool->StripCount(h);
  const size_t bytes = ScratchBytes(in.width(), config.length);
  if (static_cast<int>(scratch->size()) < strips) scratch->resize(strips);
  for (int s = 0; s < strips; ++s) {
    if ((*scratch)[s].size() < bytes) (*scratch)[s].resize(bytes);
  }
  auto run_strip = [&](int s) {
    const int r_begin = static_cast<int>(static_cast<long>(h) * s / strips);
    const int r_end = static_cast<int>(static_cast<long>(h) * (s + 1) / strips);
    CmoStrip(in, out, config.length, r_begin, r_end, (*scratch)[s].data());
  };
  if (strips == 1) {
    run_strip(0);
    return;
  }
  pool->ParallelForEach(strips, [&run_strip](int s) { run_strip(s); });
}

// ---- reference ----

// One flat 1-D erosion or dilation with replicated border, pixel by pixel.
Image8 Morph1D(const Image8& in, int length, bool vertical, bool dilate) {
  const int w = in.width(), h = in.height(), half = length / 2;
  Image8 out(w, h);
  for (int r = 0; r < h; ++r) {
    for (int c = 0; c < w; ++c) {
      uint8_t v = dilate ? 0 : 255;
      for (int k = -half; k <= half; ++k) {
        const int rr = vertical ? std::clamp(r + k, 0, h - 1) : r;
        const int cc = vertical ? c : std::clamp(c + k, 0, w - 1);
        v = dilate ? std::max(v, in.at(rr, cc)) : std::min(v, in.at(rr, cc));
      }
      out.at(r, c) = v;
    }
  }
  return out;
}

Image8 CmoOneDirection(const Image8& in, int length, bool vertical) {
  const Image8 closing = Morph1D(Morph1D(in, length, vertical, true), length, vertical, false);
  const Image8 opening = Morph1D(Morph1D(in, length, vertical, false), length, vertical, true);
  Image8 out(in.width(), in.height());
  for (size_t i = 0; i < out.size(); ++i) out.data()[i] = closing.data()[i] - opening.data()[i];
  return out;
}

}  // namespace

void Cmo(const Image8& in, Image8* out, const CmoConfig& config) {
  std::vector<std::vector<uint8_t>> scratch;
  if (config.num_threads > 1) {
    WorkerPool pool(config.num_threads);
    CmoRun(in, out, config, &pool, &scratch);
  } else {
    CmoRun(in, out, config, nullptr, &scratch);
  }
}

Image8 Cmo(const Image8& in, const CmoConfig& config) {
  Image8 out;
  Cmo(in, &out, config);
  return out;
}

void Cmo(const Image8& in, Image8* out, WorkerPool& pool, const CmoConfig& config) {
  std::vector<std::vector<uint8_t>> scratch;
  CmoRun(in, out, config, &pool, &scratch);
}

CmoFilter::CmoFilter(const CmoConfig& config)
    : config_((config.Validate(), config)), pool_(config.num_threads) {}

CmoFilter::~CmoFilter() = default;

void CmoFilter::Apply(const Image8& in, Image8* out) {
  CmoRun(in, out, config_, &pool_, &scratch_);
}

const Image8& CmoFilter::Apply(const Image8& in) {
  Apply(in, &out_);
  return out_;
}

Image8 CmoReference(const Image8& in, const CmoConfig& config) {
  config.Validate();
  const Image8 v = CmoOneDirection(in, config.length, true);
  const Image8 h = CmoOneDirection(in, config.length, false);
  Image8 out(in.width(), in.height());
  for (size_t i = 0; i < out.size(); ++i) out.data()[i] = std::min(v.data()[i], h.data()[i]);
  return out;
}

}  // namespace daasim::detector
