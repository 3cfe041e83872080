#include "daasim/pipeline/stabilization_stats.h"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>

namespace daasim::pipeline {

void ToRawFrame(const Eigen::Matrix3d& H_out_from_raw, int* row, int* col) {
  const PixelPos raw = ApplyHomography(
      H_out_from_raw.inverse(), PixelPos{static_cast<double>(*col), static_cast<double>(*row)});
  *col = static_cast<int>(std::lround(raw.u));
  *row = static_cast<int>(std::lround(raw.v));
}

MagnitudeStats Summarize(std::vector<double> values) {
  MagnitudeStats s;
  s.count = static_cast<int>(values.size());
  if (values.empty()) return s;
  std::sort(values.begin(), values.end());
  double sum2 = 0;
  int over1 = 0, over3 = 0;
  for (double v : values) {
    sum2 += v * v;
    over1 += v > 1;
    over3 += v > 3;
  }
  const double n = static_cast<double>(values.size());
  s.rms = std::sqrt(sum2 / n);
  // Nearest rank: the smallest value with at least 95 % of the values at or below it.
  const size_t rank = static_cast<size_t>(std::ceil(0.95 * n));
  s.p95 = values[std::max<size_t>(rank, 1) - 1];
  s.max = values.back();
  s.over_1px = over1 / n;
  s.over_3px = over3 / n;
  return s;
}

StabilizationScorer::StabilizationScorer(std::string method, const sim::CameraIntrinsics& k)
    : method_(std::move(method)), k_(k) {}

StabilizationRecord StabilizationScorer::Score(const sim::FrameTruth& t,
                                               const stabilize::StabilizedFrame* stage) {
  StabilizationRecord r;
  r.applied = stage != nullptr;
  if (stage) {
    r.estimate = stage->estimate;
    r.H_out_from_raw = stage->H_out_from_raw;
  }
  const sim::FrameMotion& m = t.motion;
  if (m.valid) {
    ++frames_;
    raw_.push_back(std::hypot(m.dx_px, m.dy_px));
    if (r.estimate.valid) {
      r.error_dx_px = r.estimate.dx_px - m.dx_px;
      r.error_dy_px = r.estimate.dy_px - m.dy_px;
      error_.push_back(std::hypot(r.error_dx_px, r.error_dy_px));
    } else {
      ++without_;
    }
    // The previous stabilised frame's centre, back to its raw frame, along the true
    // rotation into this raw frame (a point at infinity), then through this warp.
    const PixelPos centre{k_.cx, k_.cy};
    const PixelPos raw_prev = ApplyHomography(previous_H_.inverse(), centre);
    const Eigen::Vector3d ray_prev = sim::BackProject(k_, raw_prev);
    const auto raw_cur = sim::Project(k_, m.R_prev_cur.transpose() * ray_prev);
    if (raw_cur) {
      const PixelPos out = ApplyHomography(r.H_out_from_raw, *raw_cur);
      r.residual_dx_px = out.u - centre.u;
      r.residual_dy_px = out.v - centre.v;
      residual_.push_back(std::hypot(r.residual_dx_px, r.residual_dy_px));
    }
  }
  previous_H_ = r.H_out_from_raw;
  return r;
}

StabilizationSummary StabilizationScorer::summary() const {
  StabilizationSummary s;
  s.method = method_;
  s.frames = frames_;
  s.frames_without_estimate = without_;
  if (frames_ > 0) s.no_estimate_fraction = static_cast<double>(without_) / frames_;
  s.estimate_error_px = Summarize(error_);
  s.residual_motion_px = Summarize(residual_);
  s.raw_motion_px = Summarize(raw_);
  return s;
}

}  // namespace daasim::pipeline
