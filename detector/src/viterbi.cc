#include "daasim/detector/viterbi.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <type_traits>

#include "daasim/detector/valid_mask.h"

namespace daasim::detector {

void ViterbiConfig::Validate() const {
  DAASIM_REQUIRE(beta > 0 && beta < 1, "ViterbiConfig.beta", beta, "must be in (0, 1)");
  DAASIM_REQUIRE(nms_radius >= 0, "ViterbiConfig.nms_radius", nms_radius, "must be >= 0");
  DAASIM_REQUIRE(num_threads >= 1, "ViterbiConfig.num_threads", num_threads, "must be >= 1");
}

uint32_t ViterbiBetaQ16(double beta) {
  return static_cast<uint32_t>(std::clamp(std::lround(beta * 65536.0), 1L, 65535L));
}

namespace {

// The row kernels below are element-wise over contiguous pixels so gcc vectorises them
// (-fopenmp-simd; check with -fopt-info-vec). Each old D row is read once into an
// L1-resident line buffer before the row is overwritten in place, so the D images are
// read once and written once per frame.
//
// The fixed-point rule, shared by the fast path and the reference (viterbi.h), with
// A = 2^16 - B: D = (A·256·Y + 2^15 + B·m) >> 16. It is evaluated exactly from 16-bit
// halves of the two products (vpmulhuw/vpmullw: 32 lanes per AVX-512 instruction, where
// uint32 products give 16 and need widening). A·256·Y + 2^15 = y_high·2^16 + y_low;
// B·m = MulHigh·2^16 + MulLow; the sum's >> 16 is the two high halves plus the carry of
// the low halves. The result is <= 255·256 (viterbi.h), so the uint16 sum cannot wrap.
inline uint16_t MulHigh(uint16_t x, uint16_t y) {
  return static_cast<uint16_t>((uint32_t{x} * y) >> 16);
}
// In uint32: uint16 operands would promote to int, and x·y > 2^31 overflows it.
inline uint16_t MulLow(uint16_t x, uint16_t y) { return static_cast<uint16_t>(uint32_t{x} * y); }
inline uint16_t Shifted(uint8_t y) { return static_cast<uint16_t>(y << 8); }
// + 2^15 on the low half: flips its top bit and carries where that bit was set.
inline uint16_t YLow(uint16_t a, uint8_t y) {
  return static_cast<uint16_t>(MulLow(a, Shifted(y)) ^ 0x8000u);
}
inline uint16_t YHigh(uint16_t a, uint8_t y) {
  return static_cast<uint16_t>(MulHigh(a, Shifted(y)) + (MulLow(a, Shifted(y)) >> 15));
}
inline uint16_t Blend(uint16_t y_high, uint16_t y_low, uint16_t b, uint16_t m) {
  const uint16_t low = MulLow(b, m), sum = static_cast<uint16_t>(low + y_low);
  return static_cast<uint16_t>(MulHigh(b, m) + y_high + (sum < low ? 1 : 0));
}

inline float GreyLevel(uint16_t d) { return static_cast<float>(d) * kViterbiStateScale; }

ImageF GreyLevels(const ViterbiState& d) {
  ImageF out(d.width(), d.height());
  for (size_t n = 0; n < d.size(); ++n) out.data()[n] = GreyLevel(d.data()[n]);
  return out;
}

// By value: std::max returns a reference, which can stop gcc vectorising a loop.
template <class T>
inline T Max(T x, T y) {
  return x > y ? x : y;
}

void MaxPairs(const uint16_t* __restrict x, const uint16_t* __restrict y, uint16_t* __restrict dst,
              int n) {
#pragma omp simd
  for (int j = 0; j < n; ++j) dst[j] = Max(x[j], y[j]);
}

// dst[j] = max(src[j], src[j - dcol]) over the in-image neighbours: the horizontal half
// of a cell's 2×2 backward set, taken from an old row before it is overwritten. The
// loop is split at `lead` so that the second part's image accesses are 64-byte aligned.
void HorizontalMax(const uint16_t* src, int dcol, uint16_t* dst, int n, int lead) {
  const int j0 = dcol > 0 ? 1 : 0, j1 = dcol > 0 ? n : n - 1;
  const int mid = std::clamp(lead, j0, std::max(j0, j1));
  MaxPairs(src + j0, src + j0 - dcol, dst + j0, mid - j0);
  MaxPairs(src + mid, src + mid - dcol, dst + mid, j1 - mid);
  if (dcol > 0) {
    dst[0] = src[0];
  } else {
    dst[n - 1] = src[n - 1];
  }
}

// One row of all four cells from the horizontal maxima h of their old rows (row i, and
// the row i-drow it also looks back to): d = Blend(y terms, b, max(h_row_i, h_other));
// the new rows go to d0..d3 in the images and their max (state units) to dmax.
// Returns the row's maximum of D_max as state and puts its sum in *row_sum. Not inlined:
// inlined into the sweep, gcc 12 loses the restrict guarantees and runs the loop scalar.
// Masked (M): D of every cell is 0 where valid[j] is 0 (the lowest state: never the
// estimate, and a zero to its neighbours' backward sets, as if it were outside the image).
template <bool M>
[[gnu::noinline]] uint16_t UpdateRow(const uint8_t* __restrict y, const uint8_t* __restrict valid,
                                     uint16_t a, uint16_t b, const uint16_t* __restrict h0,
                                     const uint16_t* __restrict o0, const uint16_t* __restrict h1,
                                     const uint16_t* __restrict o1, const uint16_t* __restrict h2,
                                     const uint16_t* __restrict o2, const uint16_t* __restrict h3,
                                     const uint16_t* __restrict o3, uint16_t* __restrict d0,
                                     uint16_t* __restrict d1, uint16_t* __restrict d2,
                                     uint16_t* __restrict d3, uint16_t* __restrict dmax,
                                     uint32_t* row_sum, int n) {
  uint16_t row_max = 0;
  uint32_t sum = 0;  // <= 65 280 per pixel: exact for rows up to 65 000 pixels
#pragma omp simd reduction(max : row_max) reduction(+ : sum)
  for (int j = 0; j < n; ++j) {
    const uint16_t y_high = YHigh(a, y[j]), y_low = YLow(a, y[j]);
    uint16_t v0 = Blend(y_high, y_low, b, Max(h0[j], o0[j]));
    uint16_t v1 = Blend(y_high, y_low, b, Max(h1[j], o1[j]));
    uint16_t v2 = Blend(y_high, y_low, b, Max(h2[j], o2[j]));
    uint16_t v3 = Blend(y_high, y_low, b, Max(h3[j], o3[j]));
    if constexpr (M) {
      const uint16_t keep = valid[j] != 0 ? uint16_t{0xFFFF} : uint16_t{0};
      v0 &= keep;
      v1 &= keep;
      v2 &= keep;
      v3 &= keep;
    }
    d0[j] = v0;
    d1[j] = v1;
    d2[j] = v2;
    d3[j] = v3;
    const uint16_t m = Max(Max(v0, v1), Max(v2, v3));
    dmax[j] = m;
    row_max = Max(row_max, m);
    sum += m;
  }
  *row_sum = sum;
  return row_max;
}

static_assert(kViterbiCells[0].drow == 1 && kViterbiCells[0].dcol == 1 &&
                  kViterbiCells[1].drow == 1 && kViterbiCells[1].dcol == -1 &&
                  kViterbiCells[2].drow == -1 && kViterbiCells[2].dcol == 1 &&
                  kViterbiCells[3].drow == -1 && kViterbiCells[3].dcol == -1,
              "the sweep hard-codes the cell order");

// ---- non-maximal suppression of one row ----
// window_max[j] = max of dmax over rows q-R..q+R and columns j-R..j+R, the image edge
// rows/columns repeated: a repeated edge value is inside the window anyway, so the
// maximum is the one over the in-image pixels only. Kept where dmax equals it.

// The horizontal pass on a finished column_max row (kGuard pixels of room either side).
template <int R>
void KeepRow(const uint16_t* __restrict center, uint16_t* __restrict column_max,
             uint8_t* __restrict out, int w) {
  for (int t = 1; t <= R; ++t) {
    column_max[-t] = column_max[0];
    column_max[w - 1 + t] = column_max[w - 1];
  }
#pragma omp simd
  for (int j = 0; j < w; ++j) {
    uint16_t m = column_max[j - R];
    for (int t = 1; t <= 2 * R; ++t) m = Max(m, column_max[j - R + t]);
    out[j] = center[j] >= m;
  }
}

// Radius known at compile time: one pass over the rows, one over the columns.
template <int R>
void SuppressRowFixed(const ViterbiState& dmax, int q, uint16_t* __restrict column_max,
                      uint8_t* __restrict out) {
  const int w = dmax.width(), h = dmax.height();
  const uint16_t* rows[2 * R + 1];
  for (int t = 0; t <= 2 * R; ++t) rows[t] = dmax.row(std::clamp(q - R + t, 0, h - 1));
#pragma omp simd
  for (int j = 0; j < w; ++j) {
    uint16_t m = rows[0][j];
    for (int t = 1; t <= 2 * R; ++t) m = Max(m, rows[t][j]);
    column_max[j] = m;
  }
  KeepRow<R>(rows[R], column_max, out, w);
}

void MaxInto(uint16_t* __restrict dst, const uint16_t* __restrict src, int n) {
#pragma omp simd
  for (int j = 0; j < n; ++j) dst[j] = Max(dst[j], src[j]);
}

// Any radius: one pass per tap.
void SuppressRowAny(const ViterbiState& dmax, int q, int r, uint16_t* __restrict column_max,
                    uint16_t* __restrict window_max, uint8_t* __restrict out) {
  const int w = dmax.width(), h = dmax.height();
  const int r0 = std::max(0, q - r), r1 = std::min(h - 1, q + r);
  std::memcpy(column_max, dmax.row(r0), sizeof(uint16_t) * w);
  for (int rr = r0 + 1; rr <= r1; ++rr) MaxInto(column_max, dmax.row(rr), w);
  std::fill(column_max - r, column_max, column_max[0]);
  std::fill(column_max + w, column_max + w + r, column_max[w - 1]);
  std::memcpy(window_max, column_max - r, sizeof(uint16_t) * w);
  for (int t = 1; t <= 2 * r; ++t) MaxInto(window_max, column_max - r + t, w);
  const uint16_t* center = dmax.row(q);
#pragma omp simd
  for (int j = 0; j < w; ++j) out[j] = center[j] >= window_max[j];
}

// The first column of a row holding `value` at a valid pixel (all of them when valid is
// null), or -1.
int FirstAt(const uint16_t* row, const uint8_t* valid, int w, uint16_t value) {
  for (int j = 0; j < w; ++j) {
    if (row[j] == value && (valid == nullptr || valid[j] != 0)) return j;
  }
  return -1;
}

// The first valid pixel in row-major order (a mask keeps at least one: RequireValidMask).
void FirstValid(const Image8& valid, int* row, int* col) {
  const uint8_t* v = valid.data();
  const long n =
      static_cast<long>(std::find_if(v, v + valid.size(), [](uint8_t x) { return x != 0; }) - v);
  *row = static_cast<int>(n / valid.width());
  *col = static_cast<int>(n % valid.width());
}

int StripBegin(int rows, int strips, int s) {
  return static_cast<int>(static_cast<long>(rows) * s / strips);
}

template <class T>
void RequireFrame(const Image8& y, const ImageT<T>& previous, long frame, const char* where) {
  DAASIM_REQUIRE(!y.empty(), where, ToText(y.width()) + "x" + ToText(y.height()),
                 "frame must be at least 1x1");
  DAASIM_REQUIRE(frame == 0 || previous.SameSize(y), where,
                 ToText(y.width()) + "x" + ToText(y.height()) + " after " +
                     ToText(previous.width()) + "x" + ToText(previous.height()),
                 "frame size differs from the previous frame (call Reset() first)");
}

// Line-buffer layout (StripState::saved and nms_line_): rows at a fixed stride, each with
// kGuard pixels of room on both sides.
constexpr size_t kGuard = 16;  // >= 1 for the sweep; NMS radii above this use their own
template <class T>
constexpr size_t kAlignPixels = 64 / sizeof(T);
template <class T>
size_t RowStride(int w) {
  constexpr size_t align = kAlignPixels<T>;
  return (static_cast<size_t>(w) + 2 * kGuard + align - 1) / align * align;
}
// Room for `rows` rows of width w (and `extra` pixels) after aligning the start.
template <class T>
size_t LineSize(int w, int rows, int extra) {
  return rows * RowStride<T>(w) + extra + 2 * kAlignPixels<T>;
}
// `skew` pixels past a 64-byte boundary: the line rows share the image rows' offset
// within a cache line, so one split point aligns both.
template <class T>
T* AlignedRow(std::vector<T>& line, int w, int index, int skew) {
  auto base = reinterpret_cast<uintptr_t>(line.data());
  const uintptr_t aligned = (base + 63) & ~uintptr_t{63};
  return reinterpret_cast<T*>(aligned) + kGuard + static_cast<size_t>(index) * RowStride<T>(w) +
         skew;
}
// The sweep asks for the rows it will touch this many rows ahead. In the detector loop
// the D images (7.9 MB at 1024×768) are out of cache by the next frame, and the hardware
// prefetcher, following ten streams at once, left HorizontalMax waiting on their first
// loads (docs/performance.md: 1.08 → 0.81 ms a frame in `detect --serial`). For write:
// each line is read and then rewritten in place (D_max only written).
constexpr int kPrefetchRows = 2;
void PrefetchForWrite(const void* row, size_t bytes) {
  // From the line holding the first byte: image rows need not start on a line.
  const uintptr_t first = reinterpret_cast<uintptr_t>(row) & ~uintptr_t{63};
  const uintptr_t end = reinterpret_cast<uintptr_t>(row) + bytes;
  for (uintptr_t line = first; line < end; line += 64) {
    __builtin_prefetch(reinterpret_cast<const void*>(line), 1, 3);
  }
}
// saved: old D rows' horizontal maxima, cell c and row parity p at row 2c + p.
constexpr int kSavedRows = 2 * 4;
// NMS radii with compiled-in kernels (SuppressRowFixed); wider ones take SuppressRowAny.
constexpr int kFixedNmsRadius = 3;

// Calls f(std::integral_constant<int, r>{}) for r in 0..kFixedNmsRadius: one place that
// turns a run-time radius into the compile-time one the kernels are built for.
template <class F>
decltype(auto) WithRadius(int r, F&& f) {
  switch (r) {
    case 1:
      return f(std::integral_constant<int, 1>{});
    case 2:
      return f(std::integral_constant<int, 2>{});
    case 3:
      return f(std::integral_constant<int, 3>{});
    default:
      return f(std::integral_constant<int, 0>{});
  }
}
static_assert(kFixedNmsRadius == 3, "WithRadius lists the radii 1..3");
// nms_line_: column max, window max, and one spare row for radii wider than the guards.
enum LineRow { kColumnMax = 0, kWindowMax = 1, kWideRow = 2, kLineRows = 3 };

}  // namespace

// ---------------------------------------------------------------- ViterbiFilter

ViterbiFilter::ViterbiFilter(const ViterbiConfig& config)
    : config_((config.Validate(), config)),
      a_(static_cast<uint16_t>(65536u - ViterbiBetaQ16(config.beta))),
      b_(static_cast<uint16_t>(ViterbiBetaQ16(config.beta))),
      pool_(config.num_threads) {}

void ViterbiFilter::Reset() {
  output_ = ViterbiOutput{};
  nms_current_ = false;
}

const ViterbiState& ViterbiFilter::state(int i) const {
  DAASIM_REQUIRE(i >= 0 && i < kNumCells, "ViterbiFilter::state", i, "cell index must be 0..3");
  return cells_[i];
}

ImageF ViterbiFilter::cell(int i) const { return GreyLevels(state(i)); }

ImageF ViterbiFilter::dmax() const { return GreyLevels(dmax_); }

const Image8& ViterbiFilter::nms_keep() const {
  UpdateNms();
  return keep_;
}

ImageF ViterbiFilter::suppressed() const {
  UpdateNms();
  ImageF out(dmax_.width(), dmax_.height());
  for (size_t n = 0; n < out.size(); ++n) {
    out.data()[n] = keep_.data()[n] ? GreyLevel(dmax_.data()[n]) : 0.0f;
  }
  return out;
}

const ViterbiOutput& ViterbiFilter::Step(const Image8& y, const Image8* valid) {
  RequireFrame(y, dmax_, output_.frame, "ViterbiFilter::Step");
  if (valid != nullptr) RequireValidMask(y, *valid, "ViterbiFilter::Step");
  DAASIM_REQUIRE(y.width() <= kViterbiMaxWidth, "ViterbiFilter::Step", y.width(),
                 "frame width must be <= " + ToText(kViterbiMaxWidth) +
                     " (the sweep sums a row of D_max in uint32)");
  const int w = y.width(), h = y.height();
  nms_current_ = false;
  if (output_.frame == 0) {
    // D_1 = 0. All allocation happens here (Resize keeps capacity for later frames).
    for (ViterbiState& d : cells_) d.Resize(w, h, 0);
    dmax_.Resize(w, h, 0);
    keep_.Resize(w, h, 1);
    row_sum_.assign(static_cast<size_t>(h), 0.0);
    row_max_.assign(static_cast<size_t>(h), 0.0);
    strips_ = pool_.StripCount(h);  // handed out as threads come free (WorkerPool)
    strip_state_.resize(strips_);
    for (StripState& st : strip_state_) {
      st.above.assign(static_cast<size_t>(kNumCells) * w, 0);
      st.below.assign(static_cast<size_t>(kNumCells) * w, 0);
      st.saved.assign(LineSize<uint16_t>(w, kSavedRows, 0), 0);
    }
    nms_line_.assign(LineSize<uint16_t>(w, kLineRows, 2 * config_.nms_radius), 0);
    const auto offset = reinterpret_cast<uintptr_t>(cells_[0].data()) % 64;
    skew_ = static_cast<int>(offset / sizeof(uint16_t));
    dmax_skew_ =
        static_cast<int>(reinterpret_cast<uintptr_t>(dmax_.data()) % 64 / sizeof(uint16_t));
    constexpr int align = kAlignPixels<uint16_t>;
    lead_ = std::min(w, (align - skew_) % align);
    output_ = ViterbiOutput{1, 0.0f, 0, 0};
    if (valid != nullptr) FirstValid(*valid, &output_.row, &output_.col);
    return output_;
  }

  // Strips update the D images in place; the rows just outside a strip belong to its
  // neighbours, which may overwrite them first, so copy them now.
  for (int s = 0; s < strips_; ++s) {
    const int begin = StripBegin(h, strips_, s), end = StripBegin(h, strips_, s + 1);
    StripState& st = strip_state_[s];
    for (int c = 0; c < kNumCells; ++c) {
      if (begin > 0) std::copy_n(cells_[c].row(begin - 1), w, &st.above[c * w]);
      if (end < h) std::copy_n(cells_[c].row(end), w, &st.below[c * w]);
    }
  }
  frame_ = &y;
  valid_ = valid;
  // Capturing only `this` keeps std::function from allocating.
  pool_.ParallelForEach(strips_, [this](int s) { SweepStrip(s); });
  frame_ = nullptr;
  valid_ = nullptr;

  int best = -1;
  int best_row = 0, best_col = 0;
  for (const StripState& st : strip_state_) {
    if (st.best > best) {  // strict: the earliest strip wins ties (row-major order)
      best = st.best;
      best_row = st.best_row;
      best_col = st.best_col;
    }
  }
  output_ = ViterbiOutput{output_.frame + 1, best < 0 ? 0.0f : GreyLevel(best), best_row, best_col};
  return output_;
}

void ViterbiFilter::UpdateNms() const {
  if (nms_current_) return;
  for (int q = 0; q < dmax_.height(); ++q) SuppressRow(q);
  nms_current_ = true;
}

void ViterbiFilter::SuppressRow(int q) const {
  const int w = dmax_.width();
  uint8_t* out = keep_.row(q);
  uint16_t* column_max = AlignedRow(nms_line_, w, kColumnMax, dmax_skew_);
  const int r = config_.nms_radius;
  if (r == 0) {
    std::memset(out, 1, w);
  } else if (r <= kFixedNmsRadius) {
    WithRadius(r, [&](auto radius) { SuppressRowFixed<radius.value>(dmax_, q, column_max, out); });
  } else {
    // Radii above the guard width get room after the last line row.
    uint16_t* wide = r <= static_cast<int>(kGuard)
                         ? column_max
                         : AlignedRow(nms_line_, w, kWideRow, dmax_skew_) + r;
    SuppressRowAny(dmax_, q, r, wide, AlignedRow(nms_line_, w, kWindowMax, dmax_skew_), out);
  }
}

void ViterbiFilter::SweepStrip(int strip) {
  const int w = dmax_.width(), h = dmax_.height();
  const int begin = StripBegin(h, strips_, strip), end = StripBegin(h, strips_, strip + 1);
  StripState& st = strip_state_[strip];
  // Two line buffers per cell, by row parity, holding the horizontal maxima of old rows:
  // cells 0, 1 (drow = +1) those of rows i-1 and i, cells 2, 3 (drow = -1) those of
  // rows i and i+1. Each old row is read once, before the sweep overwrites it in place.
  auto line = [&](int c, int row) { return AlignedRow(st.saved, w, 2 * c + (row & 1), skew_); };
  auto dcol = [](int c) { return kViterbiCells[c].dcol; };
  if (begin > 0) {
    for (int c : {0, 1}) HorizontalMax(&st.above[c * w], dcol(c), line(c, begin - 1), w, lead_);
  }
  for (int c : {2, 3}) HorizontalMax(cells_[c].row(begin), dcol(c), line(c, begin), w, lead_);
  st.best = -1;
  const size_t row_bytes = sizeof(uint16_t) * static_cast<size_t>(w);
  for (int i = begin; i < end; ++i) {
    // The rows that row i + kPrefetchRows touches first: that row of cells 0, 1 and D_max,
    // and the one below it of cells 2, 3 (drow = -1 looks a row down). Only this strip's:
    // past its end the rows are a neighbour's, and asking for them to write would pull
    // lines from the thread writing them (the sweep reads the row after the end from
    // StripState::below).
    for (int c = 0; c < kNumCells; ++c) {
      const int ahead = i + kPrefetchRows + (kViterbiCells[c].drow < 0 ? 1 : 0);
      if (ahead < end) PrefetchForWrite(cells_[c].row(ahead), row_bytes);
    }
    if (i + kPrefetchRows < end) PrefetchForWrite(dmax_.row(i + kPrefetchRows), row_bytes);
    const uint16_t* current[kNumCells];  // from old row i
    const uint16_t* other[kNumCells];    // from old row i - drow; row i where outside
    for (int c : {0, 1}) {
      uint16_t* row = line(c, i);
      HorizontalMax(cells_[c].row(i), dcol(c), row, w, lead_);
      current[c] = row;
      other[c] = i > 0 ? line(c, i - 1) : row;
    }
    for (int c : {2, 3}) {
      current[c] = line(c, i);
      other[c] = current[c];
      if (i + 1 < h) {
        // Row i+1 is still frame k-1 inside the strip (rows go top-down); past the
        // strip's end a neighbour may have overwritten it, so use the copy from Step.
        uint16_t* row = line(c, i + 1);
        HorizontalMax(i + 1 < end ? cells_[c].row(i + 1) : &st.below[c * w], dcol(c), row, w,
                      lead_);
        other[c] = row;
      }
    }
    uint16_t* dmax = dmax_.row(i);
    // Split at lead_ so that the long part's image accesses are 64-byte aligned.
    uint32_t part_sum = 0;
    const uint8_t* const valid_row = valid_ != nullptr ? valid_->row(i) : nullptr;
    auto update = [&](int j0, int j1) {
      part_sum = 0;
      if (j1 <= j0) return uint16_t{0};
      auto run = [&](auto masked) {
        return UpdateRow<masked.value>(
            frame_->row(i) + j0, masked.value ? valid_row + j0 : nullptr, a_, b_, current[0] + j0,
            other[0] + j0, current[1] + j0, other[1] + j0, current[2] + j0, other[2] + j0,
            current[3] + j0, other[3] + j0, cells_[0].row(i) + j0, cells_[1].row(i) + j0,
            cells_[2].row(i) + j0, cells_[3].row(i) + j0, dmax + j0, &part_sum, j1 - j0);
      };
      return valid_row != nullptr ? run(std::true_type{}) : run(std::false_type{});
    };
    const uint16_t lead_max = update(0, lead_);
    const uint32_t lead_sum = part_sum;
    const uint16_t row_max = Max(lead_max, update(lead_, w));
    row_sum_[i] = lead_sum + part_sum;
    row_max_[i] = row_max;
    if (row_max > st.best) {  // strict: the earliest row wins ties
      // Masked pixels are 0 <= every valid one, so the row's maximum sits at a valid
      // pixel unless the row has none.
      const int col = FirstAt(dmax, valid_row, w, row_max);
      if (col >= 0) {
        st.best = row_max;
        st.best_row = i;
        st.best_col = col;
      }
    }
  }
}

void ViterbiFilter::Peaks(float min_value, int max_count, std::vector<ViterbiPeak>* peaks) const {
  DAASIM_REQUIRE(peaks != nullptr, "ViterbiFilter::Peaks", "null", "peaks must not be null");
  UpdateNms();
  peaks->clear();
  if (max_count <= 0) return;
  for (int i = 0; i < dmax_.height(); ++i) {
    const uint16_t* row = dmax_.row(i);
    const uint8_t* keep = keep_.row(i);
    for (int j = 0; j < dmax_.width(); ++j) {
      const float value = GreyLevel(row[j]);
      if (keep[j] && row[j] > 0 && value >= min_value) peaks->push_back({value, i, j});
    }
  }
  // Stable: equal values keep their row-major order.
  std::stable_sort(peaks->begin(), peaks->end(),
                   [](const ViterbiPeak& p, const ViterbiPeak& q) { return p.value > q.value; });
  if (static_cast<int>(peaks->size()) > max_count) peaks->resize(max_count);
}

// ------------------------------------------------------------- ViterbiReference

ViterbiReference::ViterbiReference(const ViterbiConfig& config)
    : config_((config.Validate(), config)) {}

void ViterbiReference::Reset() { output_ = ViterbiOutput{}; }

const ViterbiState& ViterbiReference::state(int i) const {
  DAASIM_REQUIRE(i >= 0 && i < 4, "ViterbiReference::state", i, "cell index must be 0..3");
  return cells_[i];
}

ImageF ViterbiReference::cell(int i) const { return GreyLevels(state(i)); }

const ViterbiOutput& ViterbiReference::Step(const Image8& y, const Image8* valid) {
  RequireFrame(y, dmax_, output_.frame, "ViterbiReference::Step");
  if (valid != nullptr) RequireValidMask(y, *valid, "ViterbiReference::Step");
  auto masked = [&](int i, int j) { return valid != nullptr && valid->at(i, j) == 0; };
  const int w = y.width(), h = y.height();
  if (output_.frame == 0) {
    for (ViterbiState& d : cells_) d = ViterbiState(w, h, 0);
    dmax_ = ImageF(w, h, 0.0f);
    suppressed_ = ImageF(w, h, 0.0f);
    output_ = ViterbiOutput{1, 0.0f, 0, 0};
    if (valid != nullptr) FirstValid(*valid, &output_.row, &output_.col);
    return output_;
  }
  const uint16_t b = static_cast<uint16_t>(ViterbiBetaQ16(config_.beta));
  const uint16_t a = static_cast<uint16_t>(65536u - b);
  auto inside = [&](int i, int j) { return i >= 0 && i < h && j >= 0 && j < w; };
  for (int c = 0; c < 4; ++c) {
    const ViterbiState prev = cells_[c];
    const int dr = kViterbiCells[c].drow, dc = kViterbiCells[c].dcol;
    for (int i = 0; i < h; ++i) {
      for (int j = 0; j < w; ++j) {
        // Backward set {(i,j), (i-dr,j), (i,j-dc), (i-dr,j-dc)}, outside pixels left out.
        uint16_t m = prev.at(i, j);
        const int is[3] = {i - dr, i, i - dr}, js[3] = {j, j - dc, j - dc};
        for (int n = 0; n < 3; ++n) {
          if (inside(is[n], js[n])) m = std::max(m, prev.at(is[n], js[n]));
        }
        const uint8_t yv = y.at(i, j);
        cells_[c].at(i, j) = masked(i, j) ? uint16_t{0} : Blend(YHigh(a, yv), YLow(a, yv), b, m);
      }
    }
  }
  float best = -1;
  int best_row = 0, best_col = 0;
  for (int i = 0; i < h; ++i) {
    for (int j = 0; j < w; ++j) {
      float m = GreyLevel(cells_[0].at(i, j));
      for (int c = 1; c < 4; ++c) m = std::max(m, GreyLevel(cells_[c].at(i, j)));
      dmax_.at(i, j) = m;
      if (m > best && !masked(i, j)) {
        best = m;
        best_row = i;
        best_col = j;
      }
    }
  }
  output_ = ViterbiOutput{output_.frame + 1, best, best_row, best_col};
  const int r = config_.nms_radius;
  for (int i = 0; i < h; ++i) {
    for (int j = 0; j < w; ++j) {
      bool is_max = true;
      for (int ii = std::max(0, i - r); ii <= std::min(h - 1, i + r); ++ii) {
        for (int jj = std::max(0, j - r); jj <= std::min(w - 1, j + r); ++jj) {
          if (dmax_.at(ii, jj) > dmax_.at(i, j)) is_max = false;
        }
      }
      suppressed_.at(i, j) = is_max ? dmax_.at(i, j) : 0.0f;
    }
  }
  return output_;
}

}  // namespace daasim::detector
