#pragma once
// The stabilisation stage scored against the truth, per frame and per run: the motion
// estimate's error (estimate − true background motion at the image centre) and the
// background motion left in the stabilised frames, which is what the detectors see.

#include <Eigen/Core>
#include <limits>
#include <string>
#include <vector>

#include "daasim/core/image.h"
#include "daasim/core/pinhole.h"  // ApplyHomography
#include "daasim/sim/camera.h"
#include "daasim/sim/truth.h"
#include "daasim/stabilize/stabilizer.h"

namespace daasim::pipeline {

// A pixel of the stabilised frame back in the raw frame (rounded to the pixel grid).
void ToRawFrame(const Eigen::Matrix3d& H_out_from_raw, int* row, int* col);

// RMS, 95th percentile and maximum of a set of magnitudes; NaN when empty.
struct MagnitudeStats {
  int count = 0;
  double rms = std::numeric_limits<double>::quiet_NaN();
  double p95 = std::numeric_limits<double>::quiet_NaN();
  double max = std::numeric_limits<double>::quiet_NaN();
  // Fraction of the values above 1 px and above 3 px (the paper's low / moderate bands).
  double over_1px = std::numeric_limits<double>::quiet_NaN();
  double over_3px = std::numeric_limits<double>::quiet_NaN();
};
MagnitudeStats Summarize(std::vector<double> values);

// One frame of the stage.
struct StabilizationRecord {
  bool applied = false;
  stabilize::MotionEstimate estimate;
  Eigen::Matrix3d H_out_from_raw = Eigen::Matrix3d::Identity();
  // estimate − true motion, px (NaN without an estimate or a true motion).
  double error_dx_px = std::numeric_limits<double>::quiet_NaN();
  double error_dy_px = std::numeric_limits<double>::quiet_NaN();
  // Background motion at the image centre between the previous and this stabilised
  // frame, px (NaN at the first frame); the raw motion when the stage is off.
  double residual_dx_px = std::numeric_limits<double>::quiet_NaN();
  double residual_dy_px = std::numeric_limits<double>::quiet_NaN();
};

struct StabilizationSummary {
  std::string method = "none";
  int frames = 0;                   // frames with a true inter-frame motion (all but the first)
  int frames_without_estimate = 0;  // of those
  double no_estimate_fraction = std::numeric_limits<double>::quiet_NaN();
  MagnitudeStats estimate_error_px;   // |estimate − truth| over frames with an estimate
  MagnitudeStats residual_motion_px;  // |motion left in the frames the detectors see|
  MagnitudeStats raw_motion_px;       // |true background motion of the rendered frames|
};

// Scores each frame and accumulates the run's summary.
class StabilizationScorer {
 public:
  StabilizationScorer(std::string method, const sim::CameraIntrinsics& intrinsics);
  // The frame's record; `stage` null (or not applied): the frames go to the detectors raw.
  StabilizationRecord Score(const sim::FrameTruth& truth, const stabilize::StabilizedFrame* stage);
  StabilizationSummary summary() const;

 private:
  std::string method_;
  sim::CameraIntrinsics k_;
  Eigen::Matrix3d previous_H_ = Eigen::Matrix3d::Identity();
  int frames_ = 0, without_ = 0;
  std::vector<double> error_, residual_, raw_;
};

}  // namespace daasim::pipeline
