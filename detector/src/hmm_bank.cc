#include "daasim/detector/hmm_bank.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>
#include <utility>

#if defined(__AVX512F__)
// gcc 12 flags the intrinsics' internal "undefined" operands as maybe-uninitialized
// once inlined at -O3 (a false positive located in the header).
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include <immintrin.h>
#pragma GCC diagnostic pop
#endif

#include "daasim/core/error.h"
#include "daasim/core/staggered_allocator.h"
#include "daasim/detector/valid_mask.h"

namespace daasim::detector {
namespace {

// Fewer rows per strip than this and a second thread costs more than it saves.
constexpr int kMinStripRows = 8;
// Rows whose B(Y) is computed together; the four filters then sweep them one by one.
constexpr int kBlockRows = 8;
constexpr double kMinRatio = 1e-6, kMaxRatio = 1e6;

// Hand-written AVX-512 row kernel where the target has it; DAASIM_HMM_PORTABLE forces the
// portable loops (the tests run both against the reference).
#if defined(__AVX512F__) && !defined(DAASIM_HMM_PORTABLE)
#define DAASIM_HMM_AVX512 1
#else
#define DAASIM_HMM_AVX512 0
#endif

// gcc 12 with -march=native picks 256-bit vectors on this AVX-512 CPU; the sweep is bound
// by loads and FMAs per instruction, so ask for 16 float lanes where AVX-512 exists.
#if DAASIM_HMM_AVX512
#define DAASIM_HMM_SIMD _Pragma("omp simd simdlen(16)")
#define DAASIM_HMM_SIMD_SUM_MAX \
  _Pragma("omp simd simdlen(16) reduction(+ : sum) reduction(max : mx)")
#else
#define DAASIM_HMM_SIMD _Pragma("omp simd")
#define DAASIM_HMM_SIMD_SUM_MAX _Pragma("omp simd reduction(+ : sum) reduction(max : mx)")
#endif

int Mod(int a, int m) { return ((a % m) + m) % m; }

#if DAASIM_HMM_AVX512
// AVX-512 row kernel: the vertical taps of 16 columns land in a register, and the
// horizontal taps take shifted copies of three neighbouring registers (valignd) instead
// of storing and reloading the vertical result. Per 16 pixels and filter: 6 loads, 2
// stores, 10 FMA-class instructions.
// The maskz/mask forms with an all-ones mask: the unmasked intrinsics trip gcc 12's
// -Wmaybe-uninitialized on their internal undefined source operand.
constexpr __mmask16 kAll = 0xFFFF;

template <int S>
inline __m512 Shifted(__m512 prev, __m512 cur, __m512 next) {
  if constexpr (S == 0) {
    return cur;
  } else if constexpr (S > 0) {  // columns c+S .. c+15+S
    return _mm512_castsi512_ps(
        _mm512_maskz_alignr_epi32(kAll, _mm512_castps_si512(next), _mm512_castps_si512(cur), S));
  } else {
    return _mm512_castsi512_ps(_mm512_maskz_alignr_epi32(kAll, _mm512_castps_si512(cur),
                                                         _mm512_castps_si512(prev), 16 + S));
  }
}

template <int R, int... T>
inline __m512 HorizontalTaps(__m512 prev, __m512 cur, __m512 next, const __m512* wh,
                             std::integer_sequence<int, T...>) {
  __m512 a = _mm512_setzero_ps();
  ((a = _mm512_fmadd_ps(wh[T], Shifted<T - R>(prev, cur, next), a)), ...);
  return a;
}

inline __mmask16 TailMask(int remaining) {
  return remaining >= 16 ? static_cast<__mmask16>(0xFFFF)
                         : static_cast<__mmask16>((1u << remaining) - 1);
}

// One row of one filter; same arithmetic contract as the portable loops in SweepStripR.
// Masked (M): the floor is per pixel, frow[c] (0 at masked pixels, where brow is 0 too).
// src_next: the old row the next call reads (null: none), prefetched ahead of use.
template <int R, bool M>
void SweepRow512(const float* src, const float* src_next, float* newest, const float* const* rows,
                 const float* wv_s, const float* wh_s, const float* brow, const float* frow,
                 float floor_abs, float* out, int w, float* row_sum, float* row_max) {
  constexpr int K = 2 * R + 1;
  __m512 wv[K], wh[K];
  for (int i = 0; i < K; ++i) {
    wv[i] = _mm512_set1_ps(wv_s[i]);
    wh[i] = _mm512_set1_ps(wh_s[i]);
  }
  // Columns at or beyond w read as 0: the image's right border, like the left one.
  // At AOT's 2448×2048 the four states (80 MB) live in DRAM, and the loop waited on the
  // src load more than half its time; the hardware prefetcher does not run far enough
  // ahead. kAhead floats (32 cache lines) ahead, carried into the next row at the end.
  constexpr int kAhead = 512;
  auto vertical = [&](int c) {
    if (c >= w) return _mm512_setzero_ps();
    if (c + kAhead < w) {
      _mm_prefetch(reinterpret_cast<const char*>(src + c + kAhead), _MM_HINT_T0);
    } else if (src_next != nullptr && c + kAhead - w < w) {
      _mm_prefetch(reinterpret_cast<const char*>(src_next + (c + kAhead - w)), _MM_HINT_T0);
    }
    const __mmask16 m = TailMask(w - c);
    const __m512 x = _mm512_maskz_loadu_ps(m, src + c);
    _mm512_mask_storeu_ps(newest + c, m, x);
    __m512 acc = _mm512_mul_ps(wv[K - 1], x);
    for (int i = 0; i < K - 1; ++i) {
      acc = _mm512_fmadd_ps(wv[i], _mm512_maskz_loadu_ps(m, rows[i] + c), acc);
    }
    return acc;
  };
  const __m512 floor_v = _mm512_set1_ps(floor_abs);
  __m512 sum = _mm512_setzero_ps(), mx = _mm512_setzero_ps();
  __m512 prev = _mm512_setzero_ps(), cur = vertical(0);
  for (int c = 0; c < w; c += 16) {
    const __m512 next = vertical(c + 16);
    const __mmask16 m = TailMask(w - c);
    __m512 a = HorizontalTaps<R>(prev, cur, next, wh, std::make_integer_sequence<int, K>{});
    a = _mm512_mul_ps(a, _mm512_maskz_loadu_ps(m, brow + c));
    if constexpr (M) {
      a = _mm512_max_ps(a, _mm512_maskz_loadu_ps(m, frow + c));
    } else {
      a = _mm512_max_ps(a, floor_v);
    }
    _mm512_mask_storeu_ps(out + c, m, a);
    sum = _mm512_mask_add_ps(sum, m, sum, a);
    mx = _mm512_mask_max_ps(mx, m, mx, a);
    prev = cur;
    cur = next;
  }
  *row_sum = _mm512_reduce_add_ps(sum);
  *row_max = _mm512_reduce_max_ps(mx);
}

// B(Y) of one row. A gather costs most of this; CMO output is mostly dim (sky and noise
// read 0..63), so 16 pixels that all do take their ratios from two in-register
// permutes of the table's first 64 entries instead, the same floats.
void LookupRow512(const uint8_t* y, const float* table, float* out, int w) {
  const __m512 t0 = _mm512_loadu_ps(table), t1 = _mm512_loadu_ps(table + 16),
               t2 = _mm512_loadu_ps(table + 32), t3 = _mm512_loadu_ps(table + 48);
  const __m128i above_63 = _mm_set1_epi8(static_cast<char>(0xC0));
  const __m512i bit5 = _mm512_set1_epi32(32);
  int c = 0;
  for (; c + 16 <= w; c += 16) {
    const __m128i bytes = _mm_loadu_si128(reinterpret_cast<const __m128i*>(y + c));
    const __m512i idx = _mm512_maskz_cvtepu8_epi32(kAll, bytes);
    __m512 b;
    if (_mm_test_all_zeros(bytes, above_63)) {
      const __m512 low = _mm512_permutex2var_ps(t0, idx, t1);   // entries 0..31
      const __m512 high = _mm512_permutex2var_ps(t2, idx, t3);  // entries 32..63
      b = _mm512_mask_blend_ps(_mm512_test_epi32_mask(idx, bit5), low, high);
    } else {
      b = _mm512_mask_i32gather_ps(_mm512_setzero_ps(), kAll, idx, table, 4);
    }
    _mm512_storeu_ps(out + c, b);
  }
  for (; c < w; ++c) out[c] = table[y[c]];
}
#endif  // DAASIM_HMM_AVX512

std::string SizeText(int w, int h) { return std::to_string(w) + "x" + std::to_string(h); }

}  // namespace

// ---------------------------------------------------------------------------------------
// Configuration and patches

void HmmConfig::Validate(std::string_view where) const {
  const auto field = [&](const char* name) { return std::string(where) + "." + name; };
  DAASIM_REQUIRE(patch_radius >= 1 && patch_radius <= kHmmMaxPatchRadius, field("patch_radius"),
                 patch_radius, "must be 1, 2 or 3 (3x3, 5x5 or 7x7 transition patch)");
  // The scenario schema holds the static bound [0, kHmmMaxPatchRadius]; this is the same
  // range with the radius in use as its top.
  DAASIM_REQUIRE(
      std::isfinite(patch_bias_px) && patch_bias_px >= 0 && patch_bias_px <= patch_radius,
      field("patch_bias_px"), patch_bias_px,
      "must be in [0, patch_radius] (patch_radius " + std::to_string(patch_radius) + ")");
  DAASIM_REQUIRE(patch_sigma_px == 0 || (std::isfinite(patch_sigma_px) && patch_sigma_px >= 0.05 &&
                                         patch_sigma_px <= 10),
                 field("patch_sigma_px"), patch_sigma_px,
                 "must be 0 (means patch_radius / 2) or in [0.05, 10]");
  DAASIM_REQUIRE(std::isfinite(ewma_length) && ewma_length >= 1 && ewma_length <= 1e6,
                 field("ewma_length"), ewma_length, "must be in [1, 1e6]");
  DAASIM_REQUIRE(std::isfinite(eta0), field("eta0"), eta0, "must be finite");
  DAASIM_REQUIRE(std::isfinite(floor_relative) && floor_relative > 0 && floor_relative <= 1e-2,
                 field("floor_relative"), floor_relative, "must be in (0, 1e-2]");
  DAASIM_REQUIRE(num_threads >= 1 && num_threads <= 64, field("num_threads"), num_threads,
                 "must be in 1..64");
}

std::vector<double> HmmConfig::ForwardKernel() const {
  const int r = patch_radius;
  const double sigma = patch_sigma_px > 0 ? patch_sigma_px : r / 2.0;
  std::vector<double> k(static_cast<size_t>(2 * r + 1));
  double total = 0;
  for (int d = -r; d <= r; ++d) {
    const double z = (d - patch_bias_px) / sigma;
    k[static_cast<size_t>(d + r)] = std::exp(-0.5 * z * z);
    total += k[static_cast<size_t>(d + r)];
  }
  for (double& v : k) v /= total;
  return k;
}

HmmPatch QuadrantPatch(const HmmConfig& config, int filter) {
  config.Validate();
  DAASIM_REQUIRE(filter >= 0 && filter < kHmmNumFilters, "QuadrantPatch", filter,
                 "filter index must be 0..3");
  const std::vector<double> forward = config.ForwardKernel();
  const std::vector<double> backward(forward.rbegin(), forward.rend());
  HmmPatch p;
  p.radius = config.patch_radius;
  p.row_kernel = (filter & 2) ? forward : backward;  // down : up
  p.col_kernel = (filter & 1) ? forward : backward;  // right : left
  return p;
}

// ---------------------------------------------------------------------------------------
// HmmBank

// Each scratch buffer 64-byte aligned at its own offset within a page, whatever heap
// state came before (its rows are then aligned too where the width is a multiple of 16):
// at glibc's 16-byte alignment the row kernel's vector loads of the rings and B(Y) split
// cache lines, and the bank took 1.75 or 2.1–2.2 ms a frame in `daasim detect --serial`
// depending on what the process had loaded before it, 1.2 ms so placed
// (docs/performance.md, eighth session).
using ScratchRow = std::vector<float, StaggeredAllocator<float, 0>>;

struct HmmBank::Strip {
  // Old (previous-frame) rows r − R .. r + R of each filter, ring-indexed by row mod 2R+1:
  // the in-place sweep overwrites row r while rows below it still need its old values.
  std::array<ScratchRow, kHmmNumFilters> ring;
  ScratchRow vpad;  // vertical-pass result with R zeros either side
  ScratchRow brow;  // B(Y) of the current block of rows, shared by the four filters
  ScratchRow frow;  // masked steps: the floor per pixel of the block (0 where masked)
  std::array<float, kHmmNumFilters> max{};
  std::array<long, kHmmNumFilters> argmax{};
};

HmmBank::HmmBank(const HmmConfig& config, LikelihoodTable likelihood)
    : config_(config), likelihood_(std::move(likelihood)) {
  config_.Validate();
  // Clamped to [1e-6, 1e6]: a wider range means near-certainty, which the filter cannot
  // use, and the clamp keeps every float product of the sweep above 1e-28 (no denormals,
  // no overflow) whatever table is loaded.
  for (int y = 0; y < LikelihoodTable::kBins; ++y) {
    ratio_f_[static_cast<size_t>(y)] =
        static_cast<float>(std::clamp(likelihood_.ratio(y), kMinRatio, kMaxRatio));
  }
  for (int f = 0; f < kHmmNumFilters; ++f) patches_[f] = QuadrantPatch(config_, f);
  pool_ = std::make_unique<WorkerPool>(config_.num_threads);
  Reset();
}

HmmBank::~HmmBank() = default;

void HmmBank::Reset() {
  started_ = false;
  rows_valid_ = false;
  output_ = HmmOutput{};
  for (int f = 0; f < kHmmNumFilters; ++f) {
    eta_[f] = config_.eta0;
    mass_[f] = 1;
    posterior_fresh_[f] = false;
    if (!alpha_[f].empty()) {
      std::fill(alpha_[f].data(), alpha_[f].data() + alpha_[f].size(),
                static_cast<float>(1.0 / static_cast<double>(alpha_[f].size())));
    }
  }
}

void HmmBank::Allocate(int width, int height) {
  const int r = config_.patch_radius, k = 2 * r + 1;
  width_ = width;
  height_ = height;
  const float uniform = static_cast<float>(1.0 / (static_cast<double>(width) * height));
  for (auto& a : alpha_) a.Resize(width, height, uniform);
  for (auto& v : row_sum_) v.assign(static_cast<size_t>(height), 0.0);
  for (auto& v : row_max_) v.assign(static_cast<size_t>(height), 0.0);
  // Strips of at least kMinStripRows rows, handed out as threads come free (WorkerPool).
  // The halo copies this costs are 2R rows per boundary.
  const int num_strips = pool_->StripCount(height / kMinStripRows);
  strips_.assign(static_cast<size_t>(num_strips), Strip{});
  strip_begin_.resize(static_cast<size_t>(num_strips) + 1);
  for (int s = 0; s <= num_strips; ++s) {
    strip_begin_[s] = static_cast<int>(static_cast<long>(height) * s / num_strips);
  }
  for (Strip& st : strips_) {
    for (auto& ring : st.ring) ring.assign(static_cast<size_t>(k) * width, 0.0f);
    st.vpad.assign(static_cast<size_t>(width) + 2 * r, 0.0f);
    st.brow.assign(static_cast<size_t>(kBlockRows) * width, 0.0f);
    st.frow.assign(static_cast<size_t>(kBlockRows) * width, 0.0f);
  }
  halo_.assign(static_cast<size_t>(num_strips - 1), {});
  for (auto& boundary : halo_) {
    for (auto& rows : boundary) rows.assign(static_cast<size_t>(2 * r) * width, 0.0f);
  }
  zero_row_.assign(static_cast<size_t>(width), 0.0f);
}

void HmmBank::SaveHalos() {
  const int r = config_.patch_radius;
  for (size_t i = 0; i < halo_.size(); ++i) {
    const int first = strip_begin_[i + 1] - r;
    for (int f = 0; f < kHmmNumFilters; ++f) {
      for (int t = 0; t < 2 * r; ++t) {
        const int j = first + t;
        if (j < 0 || j >= height_) continue;
        std::memcpy(halo_[i][f].data() + static_cast<size_t>(t) * width_, alpha_[f].row(j),
                    sizeof(float) * static_cast<size_t>(width_));
      }
    }
  }
}

const HmmOutput& HmmBank::Step(const Image8& cmo, const Image8* valid) {
  DAASIM_REQUIRE(!cmo.empty(), "HmmBank::Step", SizeText(cmo.width(), cmo.height()),
                 "CMO frame must be at least 1x1");
  if (valid != nullptr) RequireValidMask(cmo, *valid, "HmmBank::Step");
  if (!started_) {
    if (!cmo.SameSize(width_, height_)) Allocate(cmo.width(), cmo.height());
    Reset();
    started_ = true;
  } else {
    DAASIM_REQUIRE(cmo.SameSize(width_, height_), "HmmBank::Step",
                   SizeText(cmo.width(), cmo.height()) + " after " + SizeText(width_, height_),
                   "frame size changed; call Reset() before a new size");
  }
  const int r = config_.patch_radius, k = 2 * r + 1;
  for (int f = 0; f < kHmmNumFilters; ++f) {
    // Divide by last frame's mass here so α_{k-1} acts as the normalised x̂_{k-1}.
    const double inv_mass = 1.0 / mass_[f];
    for (int i = 0; i < k; ++i) {
      vertical_w_[f][i] = static_cast<float>(patches_[f].row_kernel[2 * r - i] * inv_mass);
      horizontal_w_[f][i] = static_cast<float>(patches_[f].col_kernel[2 * r - i]);
    }
  }
  floor_abs_ = static_cast<float>(config_.floor_relative / (static_cast<double>(width_) * height_));
  for (Strip& st : strips_) {
    st.max.fill(-1.0f);
    st.argmax.fill(0);
  }
  SaveHalos();
  valid_ = valid;
  if (strips_.size() == 1) {
    SweepStrip(0, cmo);
  } else {
    // Captures two pointers: fits std::function's small buffer, so no allocation.
    // Results are combined in strip order below.
    pool_->ParallelForEach(static_cast<int>(strips_.size()),
                           [this, &cmo](int s) { SweepStrip(s, cmo); });
  }
  valid_ = nullptr;

  rows_valid_ = true;
  const double decay = (config_.ewma_length - 1) / config_.ewma_length;
  output_.frame += 1;
  for (int f = 0; f < kHmmNumFilters; ++f) {
    // N_k from the row sums in row order, whatever the strips: the same double additions
    // on any number of threads, so the bank's output does not depend on num_threads.
    double sum = 0;
    for (const double row : row_sum_[f]) sum += row;
    float best = -1.0f;
    long best_at = 0;
    for (const Strip& st : strips_) {  // strips in row order: ties keep the earlier pixel
      if (st.max[f] > best) {
        best = st.max[f];
        best_at = st.argmax[f];
      }
    }
    mass_[f] = sum;
    const double log_inv_norm = std::log(sum);  // log(1/N_k): x̂_k = α_k / sum
    eta_[f] = decay * eta_[f] + log_inv_norm / config_.ewma_length;
    posterior_fresh_[f] = false;
    HmmFilterOutput& o = output_.filters[f];
    o.eta = eta_[f];
    o.log_inv_norm = log_inv_norm;
    o.peak = best / sum;
    o.row = static_cast<int>(best_at / width_);
    o.col = static_cast<int>(best_at % width_);
  }
  output_.dominant = 0;
  for (int f = 1; f < kHmmNumFilters; ++f) {
    if (output_.filters[f].eta > output_.filters[output_.dominant].eta) output_.dominant = f;
  }
  const HmmFilterOutput& d = output_.filters[output_.dominant];
  output_.eta = d.eta;
  output_.row = d.row;
  output_.col = d.col;
  return output_;
}

void HmmBank::SweepStrip(int strip, const Image8& cmo) {
  const bool masked = valid_ != nullptr;
  switch (config_.patch_radius) {
    case 1:
      return masked ? SweepStripR<1, true>(strip, cmo) : SweepStripR<1, false>(strip, cmo);
    case 2:
      return masked ? SweepStripR<2, true>(strip, cmo) : SweepStripR<2, false>(strip, cmo);
    default:
      return masked ? SweepStripR<3, true>(strip, cmo) : SweepStripR<3, false>(strip, cmo);
  }
}

// One pass over the strip's rows does, per row and filter: the vertical taps (reading the
// newest old row straight from the state and parking it in the ring), the horizontal taps,
// × B(Y), the floor, the in-place store, the row sum (for N_k) and the row max (for γ_k).
// Masked (M): B and the floor are 0 at masked pixels, so they come out exactly 0, below
// every valid pixel (>= floor): never γ_k, no mass of their own, and only what reaches
// them from valid neighbours is lost. The unmasked instance is the unchanged sweep.
template <int R, bool M>
void HmmBank::SweepStripR(int strip, const Image8& cmo) {
  constexpr int K = 2 * R + 1;
  Strip& st = strips_[static_cast<size_t>(strip)];
  const int w = width_, h = height_;
  const int begin = strip_begin_[strip], end = strip_begin_[strip + 1];
  const float floor_abs = floor_abs_;

  // Previous-frame row j of filter f, from wherever it is intact before the sweep.
  auto old_row = [&](int f, int j) -> const float* {
    if (j < 0 || j >= h) return zero_row_.data();
    if (j < begin) return halo_[strip - 1][f].data() + static_cast<size_t>(j - (begin - R)) * w;
    if (j >= end) return halo_[strip][f].data() + static_cast<size_t>(j - (end - R)) * w;
    return alpha_[f].row(j);
  };
  auto ring_row = [&](int f, int j) {
    return st.ring[f].data() + static_cast<size_t>(Mod(j, K)) * w;
  };

  for (int f = 0; f < kHmmNumFilters; ++f) {
    for (int j = begin - R; j < begin + R; ++j) {
      std::memcpy(ring_row(f, j), old_row(f, j), sizeof(float) * static_cast<size_t>(w));
    }
  }

  const float* const ratio = ratio_f_.data();
  for (int block = begin; block < end; block += kBlockRows) {
    const int block_end = std::min(end, block + kBlockRows);
    // B(Y) of the block's rows once for all four filters; then filter by filter, so one
    // filter's ring (2R+1 rows) stays in L1 while the block is swept.
    for (int r = block; r < block_end; ++r) {
      const uint8_t* y = cmo.row(r);
      float* const b = st.brow.data() + static_cast<size_t>(r - block) * w;
#if DAASIM_HMM_AVX512
      LookupRow512(y, ratio, b, w);
#else
      DAASIM_HMM_SIMD
      for (int c = 0; c < w; ++c) b[c] = ratio[y[c]];
#endif
      if constexpr (M) {
        const uint8_t* v = valid_->row(r);
        float* const fl = st.frow.data() + static_cast<size_t>(r - block) * w;
        DAASIM_HMM_SIMD
        for (int c = 0; c < w; ++c) {
          b[c] = v[c] != 0 ? b[c] : 0.0f;
          fl[c] = v[c] != 0 ? floor_abs : 0.0f;
        }
      }
    }
    for (int f = 0; f < kHmmNumFilters; ++f) {
      float wv[K], wh[K];
      for (int i = 0; i < K; ++i) {
        wv[i] = vertical_w_[f][i];
        wh[i] = horizontal_w_[f][i];
      }
      for (int r = block; r < block_end; ++r) {
        const float* rows[K];
        for (int i = 0; i < K - 1; ++i) rows[i] = ring_row(f, r - R + i);
        float* const newest = ring_row(f, r + R);
        const float* const src = old_row(f, r + R);
        const float* const brow = st.brow.data() + static_cast<size_t>(r - block) * w;
        const float* const frow = M ? st.frow.data() + static_cast<size_t>(r - block) * w : nullptr;
        float* const out = alpha_[f].row(r);
        float sum = 0, mx = 0;
#if DAASIM_HMM_AVX512
        // The old row the next SweepRow512 call reads: this filter's next row, else the
        // next filter's first row of the block, else filter 0's of the next block.
        const float* const src_next = r + 1 < block_end        ? old_row(f, r + 1 + R)
                                      : f + 1 < kHmmNumFilters ? old_row(f + 1, block + R)
                                      : block_end < end        ? old_row(0, block_end + R)
                                                               : nullptr;
        SweepRow512<R, M>(src, src_next, newest, rows, wv, wh, brow, frow, floor_abs, out, w, &sum,
                          &mx);
#else
        float* const vpad = st.vpad.data();
        float* const vmid = vpad + R;
        DAASIM_HMM_SIMD
        for (int c = 0; c < w; ++c) {
          const float x_new = src[c];
          newest[c] = x_new;
          float acc = wv[K - 1] * x_new;
          for (int i = 0; i < K - 1; ++i) acc += wv[i] * rows[i][c];
          vmid[c] = acc;
        }
        if constexpr (M) {
          DAASIM_HMM_SIMD_SUM_MAX
          for (int c = 0; c < w; ++c) {
            float a = wh[0] * vpad[c];
            for (int t = 1; t < K; ++t) a += wh[t] * vpad[c + t];
            a *= brow[c];
            a = a > frow[c] ? a : frow[c];
            out[c] = a;
            sum += a;
            mx = a > mx ? a : mx;
          }
        } else {
          DAASIM_HMM_SIMD_SUM_MAX
          for (int c = 0; c < w; ++c) {
            float a = wh[0] * vpad[c];
            for (int t = 1; t < K; ++t) a += wh[t] * vpad[c + t];
            a *= brow[c];
            a = a > floor_abs ? a : floor_abs;
            out[c] = a;
            sum += a;
            mx = a > mx ? a : mx;
          }
        }
#endif
        row_sum_[f][static_cast<size_t>(r)] = sum;
        row_max_[f][static_cast<size_t>(r)] = mx;
        if (mx > st.max[f]) {  // rare after the first rows: find the first maximum
          int c = 0;
          while (c < w - 1 && out[c] != mx) ++c;
          st.max[f] = mx;
          st.argmax[f] = static_cast<long>(r) * w + c;
        }
      }
    }
  }
}

namespace {
void RequireFilterIndex(int filter, const char* where) {
  DAASIM_REQUIRE(filter >= 0 && filter < kHmmNumFilters, where, filter,
                 "filter index must be 0..3");
}
}  // namespace

const ImageF& HmmBank::posterior_unnormalised(int filter) const {
  RequireFilterIndex(filter, "HmmBank::posterior_unnormalised");
  return alpha_[static_cast<size_t>(filter)];
}

double HmmBank::posterior_mass(int filter) const {
  RequireFilterIndex(filter, "HmmBank::posterior_mass");
  return mass_[static_cast<size_t>(filter)];
}

std::span<const double> HmmBank::posterior_row_sums(int filter) const {
  RequireFilterIndex(filter, "HmmBank::posterior_row_sums");
  if (!rows_valid_) return {};
  return row_sum_[static_cast<size_t>(filter)];
}

std::span<const double> HmmBank::posterior_row_maxima(int filter) const {
  RequireFilterIndex(filter, "HmmBank::posterior_row_maxima");
  if (!rows_valid_) return {};
  return row_max_[static_cast<size_t>(filter)];
}

const ImageF& HmmBank::posterior(int filter) const {
  RequireFilterIndex(filter, "HmmBank::posterior");
  const size_t f = static_cast<size_t>(filter);
  if (!posterior_fresh_[f]) {
    ImageF& p = posterior_[f];
    if (!p.SameSize(alpha_[f])) p.Resize(alpha_[f].width(), alpha_[f].height());
    const float inv = static_cast<float>(1.0 / mass_[f]);
    const float* a = alpha_[f].data();
    float* out = p.data();
    const size_t n = p.size();
#pragma omp simd
    for (size_t i = 0; i < n; ++i) out[i] = a[i] * inv;
    posterior_fresh_[f] = true;
  }
  return posterior_[f];
}

// ---------------------------------------------------------------------------------------
// HmmBankReference

HmmBankReference::HmmBankReference(const HmmConfig& config, LikelihoodTable likelihood)
    : config_(config), likelihood_(std::move(likelihood)) {
  config_.Validate();
  const int r = config_.patch_radius, k = 2 * r + 1;
  for (int f = 0; f < kHmmNumFilters; ++f) {
    const HmmPatch p = QuadrantPatch(config_, f);
    patch2d_[f].assign(static_cast<size_t>(k * k), 0.0);
    for (int dr = -r; dr <= r; ++dr) {
      for (int dc = -r; dc <= r; ++dc) patch2d_[f][(dr + r) * k + (dc + r)] = p.at(dr, dc);
    }
  }
  Reset();
}

void HmmBankReference::Reset() {
  output_ = HmmOutput{};
  eta_.fill(config_.eta0);
  for (auto& p : posterior_) p = ImageT<double>();
}

const HmmOutput& HmmBankReference::Step(const Image8& cmo, const Image8* valid) {
  DAASIM_REQUIRE(!cmo.empty(), "HmmBankReference::Step", SizeText(cmo.width(), cmo.height()),
                 "CMO frame must be at least 1x1");
  if (valid != nullptr) RequireValidMask(cmo, *valid, "HmmBankReference::Step");
  const int w = cmo.width(), h = cmo.height(), r = config_.patch_radius, k = 2 * r + 1;
  const double n = static_cast<double>(w) * h;
  if (output_.frame == 0) {
    for (auto& p : posterior_) p.Resize(w, h, 1.0 / n);  // π uniform
  }
  DAASIM_REQUIRE(cmo.SameSize(posterior_[0]), "HmmBankReference::Step", SizeText(w, h),
                 "frame size changed; call Reset() before a new size");
  const double floor_abs = config_.floor_relative / n;
  const double decay = (config_.ewma_length - 1) / config_.ewma_length;
  output_.frame += 1;
  for (int f = 0; f < kHmmNumFilters; ++f) {
    ImageT<double>& x = posterior_[f];
    scratch_.Resize(w, h);
    double sum = 0;
    for (int row = 0; row < h; ++row) {
      for (int col = 0; col < w; ++col) {
        // (A·x)[m] = Σ_n P(m − n) x[n] over sources n inside the image.
        double pred = 0;
        for (int dr = -r; dr <= r; ++dr) {
          for (int dc = -r; dc <= r; ++dc) {
            const int sr = row - dr, sc = col - dc;
            if (sr < 0 || sr >= h || sc < 0 || sc >= w) continue;
            pred += patch2d_[f][(dr + r) * k + (dc + r)] * x.at(sr, sc);
          }
        }
        const double b = std::clamp(likelihood_.ratio(cmo.at(row, col)), kMinRatio, kMaxRatio);
        const double a =
            valid != nullptr && valid->at(row, col) == 0 ? 0.0 : std::max(b * pred, floor_abs);
        scratch_.at(row, col) = a;
        sum += a;
      }
    }
    double best = -1;
    int best_row = 0, best_col = 0;
    for (int row = 0; row < h; ++row) {
      for (int col = 0; col < w; ++col) {
        const double v = scratch_.at(row, col) / sum;
        x.at(row, col) = v;
        if (v > best) {
          best = v;
          best_row = row;
          best_col = col;
        }
      }
    }
    eta_[f] = decay * eta_[f] + std::log(sum) / config_.ewma_length;
    HmmFilterOutput& o = output_.filters[f];
    o.eta = eta_[f];
    o.log_inv_norm = std::log(sum);
    o.peak = best;
    o.row = best_row;
    o.col = best_col;
  }
  output_.dominant = 0;
  for (int f = 1; f < kHmmNumFilters; ++f) {
    if (output_.filters[f].eta > output_.filters[output_.dominant].eta) output_.dominant = f;
  }
  output_.eta = output_.filters[output_.dominant].eta;
  output_.row = output_.filters[output_.dominant].row;
  output_.col = output_.filters[output_.dominant].col;
  return output_;
}

}  // namespace daasim::detector
