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
// - Arithmetic in float with a = float(1-β), b = float(β): D = fma(b, m, a·Y), a·Y
//   rounded first (where the target has FMA; else a·Y + b·m). Spelled out so that gcc's
//   FMA contraction cannot make the fast path and the reference round differently.
// - Non-maximal suppression: suppressed()[i,j] = D_max[i,j] where D_max[i,j] is the
//   maximum of D_max over the in-image (2r+1)×(2r+1) window around (i,j), else 0. Tied
//   maxima all survive. Peaks() lists the surviving pixels.

#include <array>
#include <cstdint>
#include <vector>

#include "daasim/core/image.h"
#include "daasim/core/parallel.h"

namespace daasim::detector {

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
  const ViterbiOutput& Step(const Image8& y);

  const ViterbiOutput& output() const { return output_; }
  const ImageF& dmax() const { return dmax_; }
  const ImageF& cell(int i) const;  // D_k of cell i (0..3), see kViterbiCells
  const ImageF& suppressed() const { return suppressed_; }  // NMS of dmax()
  // The pixels of suppressed() with value >= min_value, strongest first (ties in
  // row-major order), at most max_count of them, into *peaks (reuses its capacity).
  void Peaks(float min_value, int max_count, std::vector<ViterbiPeak>* peaks) const;

  const ViterbiConfig& config() const { return config_; }

 private:
  struct StripState;
  void SweepStrip(int strip);
  bool NmsInsideStrip(int q, int begin, int end) const;
  void SuppressRow(int q, StripState& st);

  ViterbiConfig config_;
  float a_, b_;  // 1-β and β in the arithmetic's own precision
  WorkerPool pool_;
  int strips_ = 1;
  int skew_ = 0;  // floats from a 64-byte boundary to an image row's start
  int lead_ = 0;  // the first lead_ columns run apart, so the rest are aligned
  std::array<ImageF, kNumCells> cells_;
  ImageF dmax_, suppressed_;
  ViterbiOutput output_;
  const Image8* frame_ = nullptr;  // the frame being integrated, during Step only
  // Per strip: copies of the D rows just outside it (taken before the strips run, since a
  // neighbouring strip overwrites them in place), line buffers, and its best pixel.
  struct StripState {
    std::vector<float> above, below;  // kNumCells rows each
    std::vector<float> line;          // scratch rows for the sweep and for NMS
    float best = -1;
    int best_row = 0, best_col = 0;
  };
  std::vector<StripState> strip_state_;
};

// Plain scalar reference: double-buffered D images, per-pixel neighbour checks, the
// same float rounding, every pixel's window checked for NMS. The tests hold ViterbiFilter to it bit
// for bit.
class ViterbiReference {
 public:
  explicit ViterbiReference(const ViterbiConfig& config = {});
  void Reset();
  const ViterbiOutput& Step(const Image8& y);
  const ViterbiOutput& output() const { return output_; }
  const ImageF& dmax() const { return dmax_; }
  const ImageF& cell(int i) const;
  const ImageF& suppressed() const { return suppressed_; }

 private:
  ViterbiConfig config_;
  std::array<ImageF, 4> cells_;
  ImageF dmax_, suppressed_;
  ViterbiOutput output_;
};

}  // namespace daasim::detector
