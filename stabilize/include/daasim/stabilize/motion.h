#pragma once
// The image-based inter-frame motion estimators behind Stabilizer (each keeps a copy of
// the previous frame and its texture map; buffers are reused across frames).

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <vector>

#include "daasim/core/image.h"
#include "daasim/stabilize/stabilizer.h"
#include "daasim/stabilize/texture.h"

namespace daasim::stabilize {

// A search prior (hybrid): the predicted pixel map previous -> current (a rotation
// homography from the gyro, so a roll's shift field is predicted per tile) and the search
// radius around the prediction, px. The votes are then residuals to the prediction, and
// the estimate is the prediction at the principal point plus their consensus.
struct ShiftPrior {
  Eigen::Matrix3d H_cur_from_prev = Eigen::Matrix3d::Identity();
  double cx = 0, cy = 0;  // the principal point, px
  double radius_px = 0;
};

// One candidate shift (from a Lucas-Kanade feature or a template peak).
struct ShiftVote {
  double dx = 0, dy = 0;
  int tile = 0;
  bool lk = false;
};

// Median + inlier consensus of votes (the image method's robust combination).
MotionEstimate CombineVotes(const std::vector<ShiftVote>& votes, const ImageMethodConfig& c);

// The previous frame and the texture maps, shared by the estimators.
struct FrameHistory {
  // Computes cur's texture map, runs estimate() when there is a previous frame (else "first
  // frame"), then keeps cur as the previous frame.
  template <class F>
  MotionEstimate Step(const Image8& cur, int tile_px, F&& estimate) {
    cur_tex.Compute(cur, tile_px, &next);  // copies cur into next in the same pass
    MotionEstimate e;
    if (has_prev) {
      e = estimate();
    } else {
      e.reason = "first frame";
    }
    std::swap(prev_tex, cur_tex);
    std::swap(prev, next);
    has_prev = true;
    return e;
  }
  bool has_prev = false;
  Image8 prev, next;  // next: cur's copy until the swap
  TextureMap prev_tex, cur_tex;
};

class ImageMotion {
 public:
  explicit ImageMotion(const ImageMethodConfig& config);
  // Motion from the previous frame given to Estimate (or Reset) to `cur`; invalid at the first.
  MotionEstimate Estimate(const Image8& cur, const ShiftPrior* prior = nullptr);
  void Reset() { history_.has_prev = false; }
  // The votes of the last estimate (tests, diagnostics).
  const std::vector<ShiftVote>& votes() const { return votes_; }

 private:
  MotionEstimate EstimateFromPrev(const Image8& cur, const ShiftPrior* prior);
  bool CoarseShift(cv::Point2d* shift);
  ImageMethodConfig config_;
  FrameHistory history_;
  std::vector<Tile> tiles_;
  std::vector<ShiftVote> votes_;
  std::vector<double> scratch_x_, scratch_y_;
  std::vector<cv::Point2f> pts_prev_, pts_cur_;
  std::vector<uchar> status_;
  std::vector<float> err_;
  cv::Mat ncc_, corners_;
};

// cv::phaseCorrelate(a, b, hann window) in two steps, with its result up to float rounding
// (a test holds it to OpenCV's): each patch's windowed spectrum once (so a frame's spectra
// can serve two frame pairs), then the whitened cross-power spectrum of two of them (one
// pass), its inverse transform, the peak and its 5x5 weighted centroid. n: the patch side, a
// power of two.
class PhaseCorrelator {
 public:
  explicit PhaseCorrelator(int n);
  // The DFT (CCS-packed, CV_32F) of the patch (CV_32F, n x n) times the Hann window; the
  // patch is overwritten with its windowed values.
  void Spectrum(cv::Mat* patch, cv::Mat* spectrum) const;
  // The shift of b relative to a (cv::phaseCorrelate(a, b)), response as there.
  cv::Point2d Correlate(const cv::Mat& spectrum_a, const cv::Mat& spectrum_b, double* response);

 private:
  int n_;
  cv::Mat window_, whitened_, shifted_;
};

class PhaseMotion {
 public:
  explicit PhaseMotion(const PhaseMethodConfig& config);
  MotionEstimate Estimate(const Image8& cur);
  void Reset() { history_.has_prev = false; }

 private:
  // A patch's spectrum, kept for the next frame pair (its patches usually sit on the same
  // tiles, so each frame's patch is transformed once).
  struct CachedSpectrum {
    long frame = -1;  // serial_ of the frame it came from; -1: empty
    int x = 0, y = 0;
    cv::Mat spectrum;
  };
  MotionEstimate EstimateFromPrev(const Image8& cur);
  // The spectrum of `frame_px`'s patch at t (serial `frame`), from the cache or computed.
  const cv::Mat& SpectrumAt(const cv::Mat& frame_px, long frame, const Tile& t);
  PhaseMethodConfig config_;
  PhaseCorrelator correlator_;
  FrameHistory history_;
  long serial_ = 0;  // counts Estimate calls
  // While a pair is estimated the previous frame may hold its last pair's patches and
  // this pair's (the chosen tiles can all change), the current frame this pair's: 3 ×
  // patches (<= 4) entries always suffice.
  CachedSpectrum cache_[3 * 4];
  std::vector<Tile> tiles_;
  std::vector<double> xs_, ys_;
  std::vector<cv::Point2f> pts_prev_, pts_cur_;
  std::vector<uchar> status_;
  std::vector<float> err_;
  cv::Mat patch_;
};

}  // namespace daasim::stabilize
