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
    cur_tex.Compute(cur, tile_px);
    MotionEstimate e;
    if (has_prev) {
      e = estimate();
    } else {
      e.reason = "first frame";
    }
    std::swap(prev_tex, cur_tex);
    prev = cur;
    has_prev = true;
    return e;
  }
  bool has_prev = false;
  Image8 prev;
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

class PhaseMotion {
 public:
  explicit PhaseMotion(const PhaseMethodConfig& config);
  MotionEstimate Estimate(const Image8& cur);
  void Reset() { history_.has_prev = false; }

 private:
  MotionEstimate EstimateFromPrev(const Image8& cur);
  PhaseMethodConfig config_;
  FrameHistory history_;
  std::vector<Tile> tiles_;
  std::vector<double> xs_, ys_;
  std::vector<cv::Point2f> pts_prev_, pts_cur_;
  std::vector<uchar> status_;
  std::vector<float> err_;
  cv::Mat window_, a_, b_;
};

}  // namespace daasim::stabilize
