#pragma once
// Viterbi-based track-before-detect (dynamic programming), Lai, Mejias & Ford 2011
// §3.2.2, on the CMO output Y:
//   D_1 = 0;  D_k(c)[i,j] = (1-β)·Y_k[i,j] + β·max_{(i',j') ∈ Q̄_ij(c)} D_{k-1}(c)[i',j']
//   D_max,k = max_c D_k(c);  λ_k = max D_max,k;  ς_k = argmax D_max,k
// for four velocity cells c, one per motion quadrant, each with its 4-connected backward
// transition set Q̄ (cell (+row,+col): {(i,j), (i-1,j), (i,j-1), (i-1,j-1)}).
//
// Choices the paper leaves open (docs/detector_cmo_viterbi.md):
// - D_1 = 0 literally: the first frame after Reset() only fixes the image size; its Y is
//   not used, and its output is λ = 0 at (0, 0). Y_2 is the first frame integrated.
// - Neighbours outside the image are not in Q̄ (the max runs over those inside).
// - ς ties: the first maximum in row-major order.
// - A frame whose size differs from the previous one throws daasim::Error; Reset() first.
// - Arithmetic in fixed point (docs/detector_cmo_viterbi.md, "Arithmetic"): D is kept as
//   uint16 in Q8.8 (units of 1/256 grey level; 0 <= D <= 255 since D is a convex
//   combination of 8-bit Y values), β as B = ViterbiBetaQ16(β) = round(β·2^16) in
//   [1, 2^16 - 1], and, with A = 2^16 - B and m the max of the backward set (D and m
//   as state, in units of 1/256),
//     D_k = floor((A·256·Y + B·m + 2^15) / 2^16)     (exact: from the products' 16-bit halves)
//   i.e. the recursion with β_q = B/2^16, rounded to the nearest 1/256 (halves up).
//   Against the recursion in exact arithmetic, after any number of frames:
//   |D_fixed − D_exact(β_q)| < 1/(512·(1 − β_q)) (1/128 for β = 0.75, where β_q = β),
//   and |D_fixed − D_exact(β)| adds at most 255·|β − β_q|/(1 − β). Integer arithmetic,
//   so the vectorised path and the reference agree exactly.
// - Non-maximal suppression: suppressed()[i,j] = D_max[i,j] where D_max[i,j] is the
//   maximum of D_max over the in-image (2r+1)×(2r+1) window around (i,j), else 0. Tied
//   maxima all survive. Peaks() lists the surviving pixels. It is computed on the first
//   call of suppressed(), nms_keep() or Peaks() after a Step, not by Step: neither λ_k
//   nor ς_k needs it, and it was ≈ 30 % of a step (docs/performance.md).

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "daasim/core/image.h"
#include "daasim/core/parallel.h"
#include "daasim/detector/valid_mask.h"

namespace daasim::detector {

// D in Q8.8: state value v means v/256 grey levels.
using ViterbiState = ImageT<uint16_t>;
inline constexpr float kViterbiStateScale = 1.0f / 256;  // exact in float
// Widest frame ViterbiFilter takes: a row's sum of D_max (<= 65 280 per pixel) fits uint32.
inline constexpr int kViterbiMaxWidth = 65535;
// β as used: round(β·2^16), clamped to [1, 2^16 - 1]; β_q = ViterbiBetaQ16(β) / 2^16.
uint32_t ViterbiBetaQ16(double beta);

struct ViterbiConfig {
  double beta = 0.75;   // memory factor β, 0 < β < 1 (paper: 0.75)
  int nms_radius = 2;   // NMS window (2r+1)×(2r+1), ours; 0 keeps every pixel; >= 0
  int num_threads = 1;  // row strips per frame; >= 1
  void Validate() const;
};

// A velocity cell: the sign of the motion it integrates, in pixels per frame.
struct ViterbiCell {
  int drow, dcol;  // +1 or -1
};
// cell(i) integrates motion kViterbiCells[i]; its backward set is
// {(i,j), (i-drow,j), (i,j-dcol), (i-drow,j-dcol)}.
inline constexpr std::array<ViterbiCell, 4> kViterbiCells = {
    ViterbiCell{+1, +1}, ViterbiCell{+1, -1}, ViterbiCell{-1, +1}, ViterbiCell{-1, -1}};

struct ViterbiOutput {
  long frame = 0;        // k: 1 for the first frame after Reset(), 0 before any
  float statistic = 0;   // λ_k = max over the image of D_max,k
  int row = 0, col = 0;  // ς_k = argmax (first in row-major order)
};

struct ViterbiPeak {
  float value = 0;
  int row = 0, col = 0;
};

class ViterbiFilter {
 public:
  static constexpr int kNumCells = 4;

  explicit ViterbiFilter(const ViterbiConfig& config = {});
  ViterbiFilter(const ViterbiFilter&) = delete;
  ViterbiFilter& operator=(const ViterbiFilter&) = delete;

  // Forgets all frames: the next Step is frame 1 and may have any size.
  void Reset();
  // Integrates one CMO frame (any size >= 1×1; the same size as the previous frame).
  // With `valid` (valid_mask.h; null: every pixel valid, the same sweep as before), D of
  // every cell is 0 at masked pixels, the lowest state: never ς_k (ties go to valid
  // pixels), never an NMS peak, and a 0 in its neighbours' backward sets.
  const ViterbiOutput& Step(const Image8& y, const Image8* valid = nullptr);

  const ViterbiOutput& output() const { return output_; }
  // D_max,k: as state (Q8.8, what Step writes), and as grey levels (a float copy made on
  // each call). Per-frame consumers read the state: a float D_max would double the bytes
  // each frame writes, and writing them is most of the filter's time.
  const ViterbiState& dmax_state() const { return dmax_; }
  ImageF dmax() const;
  // Each row's sum and maximum of dmax_state(), from the sweep; with them a scorer reads
  // only the rows near the target. Zero after the first frame (D_1 = 0), empty before.
  std::span<const double> dmax_row_sums() const { return row_sum_; }
  std::span<const double> dmax_row_maxima() const { return row_max_; }
  // D_k of cell i (0..3, see kViterbiCells): the state itself, and as grey levels (a
  // float copy made on each call).
  const ViterbiState& state(int i) const;
  ImageF cell(int i) const;
  // NMS of D_max in grey levels (a float image made on each call from D_max and the mask).
  // These three compute the NMS mask on their first call after a Step (so, although
  // const, they must not run concurrently with each other).
  ImageF suppressed() const;
  const Image8& nms_keep() const;  // 1 where NMS keeps dmax(), else 0
  // The pixels of suppressed() with value >= min_value, strongest first (ties in
  // row-major order), at most max_count of them, into *peaks (reuses its capacity).
  void Peaks(float min_value, int max_count, std::vector<ViterbiPeak>* peaks) const;

  const ViterbiConfig& config() const { return config_; }

 private:
  struct StripState;
  void SweepStrip(int strip);
  void UpdateNms() const;  // keep_ from dmax_, unless it is current
  void SuppressRow(int q) const;

  ViterbiConfig config_;
  uint16_t a_, b_;  // 2^16 - B and B = ViterbiBetaQ16(β), both in [1, 2^16 - 1]
  WorkerPool pool_;
  int strips_ = 1;
  int skew_ = 0;       // pixels from a 64-byte boundary to a state row's start
  int dmax_skew_ = 0;  // the same for dmax_ (nms_line_'s rows)
  int lead_ = 0;       // the first lead_ columns run apart, so the rest are aligned
  std::array<ViterbiState, kNumCells> cells_;
  ViterbiState dmax_;
  std::vector<double> row_sum_, row_max_;  // of dmax_, per row (state units)
  mutable Image8 keep_;  // 1 where NMS keeps the pixel of dmax_, when nms_current_
  mutable bool nms_current_ = false;
  mutable std::vector<uint16_t> nms_line_;  // NMS scratch rows (column and window maxima)
  ViterbiOutput output_;
  const Image8* frame_ = nullptr;  // the frame being integrated, during Step only
  const Image8* valid_ = nullptr;  // its mask (null: all valid), during Step only
  // Per strip: copies of the D rows just outside it (taken before the strips run, since a
  // neighbouring strip overwrites them in place), line buffers, and its best pixel.
  struct StripState {
    std::vector<uint16_t> above, below;  // kNumCells rows each
    std::vector<uint16_t> saved;         // horizontal maxima of old rows, for the sweep
    int best = -1;                       // the strip's largest D_max, as state
    int best_row = 0, best_col = 0;
  };
  std::vector<StripState> strip_state_;
};

// Plain scalar reference: double-buffered D images, per-pixel neighbour checks, the same
// fixed-point arithmetic, every pixel's window checked for NMS. The tests hold
// ViterbiFilter to it exactly.
class ViterbiReference {
 public:
  explicit ViterbiReference(const ViterbiConfig& config = {});
  void Reset();
  const ViterbiOutput& Step(const Image8& y, const Image8* valid = nullptr);
  const ViterbiOutput& output() const { return output_; }
  const ImageF& dmax() const { return dmax_; }
  const ViterbiState& state(int i) const;
  ImageF cell(int i) const;
  const ImageF& suppressed() const { return suppressed_; }

 private:
  ViterbiConfig config_;
  std::array<ViterbiState, 4> cells_;
  ImageF dmax_, suppressed_;
  ViterbiOutput output_;
};

}  // namespace daasim::detector
