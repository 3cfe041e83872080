#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include "cv_view.h"
#include "daasim/stabilize/motion.h"

namespace daasim::stabilize {

PhaseMotion::PhaseMotion(const PhaseMethodConfig& config) : config_(config) {
  config_.Validate();
  cv::createHanningWindow(window_, cv::Size(config_.patch_px, config_.patch_px), CV_32F);
}

MotionEstimate PhaseMotion::Estimate(const Image8& cur) {
  return history_.Step(cur, config_.patch_px, [&] { return EstimateFromPrev(cur); });
}

MotionEstimate PhaseMotion::EstimateFromPrev(const Image8& cur) {
  const PhaseMethodConfig& c = config_;
  MotionEstimate e;
  history_.prev_tex.Best(c.patches, c.min_texture, 0, &tiles_);
  if (tiles_.empty()) {
    e.reason = "featureless: no patch reaches min_texture " + ToText(c.min_texture);
    return e;
  }
  const cv::Mat prev = internal::View(history_.prev), now = internal::View(cur);
  xs_.clear();
  ys_.clear();
  double response_sum = 0;
  for (const Tile& t : tiles_) {
    const cv::Rect r(t.x, t.y, c.patch_px, c.patch_px);
    prev(r).convertTo(a_, CV_32F);
    now(r).convertTo(b_, CV_32F);
    if (c.presmooth_sigma_px > 0) {
      cv::GaussianBlur(a_, a_, cv::Size(0, 0), c.presmooth_sigma_px);
      cv::GaussianBlur(b_, b_, cv::Size(0, 0), c.presmooth_sigma_px);
    }
    double response = 0;
    const cv::Point2d s = cv::phaseCorrelate(a_, b_, window_, &response);
    if (response < c.min_response) continue;
    cv::Point2d d = s;
    if (c.refine) {
      // phaseCorrelate's own sub-pixel step (a 5x5 centroid of the whitened correlation)
      // is off by up to 0.5 px under 3.5 DN noise: one Lucas-Kanade window over the
      // patch's central half, started at its estimate, refines it.
      const int win = (c.patch_px / 2) | 1;
      const int grow = static_cast<int>(std::ceil(std::abs(s.x) + std::abs(s.y))) + 2;
      const cv::Rect roi =
          cv::Rect(t.x - grow, t.y - grow, c.patch_px + 2 * grow, c.patch_px + 2 * grow) &
          cv::Rect(0, 0, cur.width(), cur.height());
      const cv::Point2f p0(t.x + c.patch_px / 2.0f - 0.5f - roi.x,
                           t.y + c.patch_px / 2.0f - 0.5f - roi.y);
      pts_prev_.assign(1, p0);
      pts_cur_.assign(1, p0 + cv::Point2f(static_cast<float>(s.x), static_cast<float>(s.y)));
      cv::calcOpticalFlowPyrLK(
          prev(roi), now(roi), pts_prev_, pts_cur_, status_, err_, cv::Size(win, win), 0,
          cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 10, 0.003),
          cv::OPTFLOW_USE_INITIAL_FLOW);
      if (!status_[0]) continue;
      d = pts_cur_[0] - pts_prev_[0];
      if (std::hypot(d.x - s.x, d.y - s.y) > 1.5) continue;  // refinement ran off
    }
    xs_.push_back(d.x);
    ys_.push_back(d.y);
    response_sum += response;
  }
  const int n = static_cast<int>(xs_.size());
  if (n == 0) {
    e.reason =
        "no patch's phase-correlation response reaches min_response " + ToText(c.min_response);
    return e;
  }
  // With several patches, all must agree with the median (one patch on a moving cloud
  // edge or a repeated pattern must not pass).
  std::vector<double> sx = xs_, sy = ys_;
  std::nth_element(sx.begin(), sx.begin() + n / 2, sx.end());
  std::nth_element(sy.begin(), sy.begin() + n / 2, sy.end());
  const double mx = sx[n / 2], my = sy[n / 2];
  double ax = 0, ay = 0;
  for (int i = 0; i < n; ++i) {
    if (std::hypot(xs_[i] - mx, ys_[i] - my) > c.agree_px) {
      e.reason = "patches disagree: (" + ToText(xs_[i]) + ", " + ToText(ys_[i]) + ") vs median (" +
                 ToText(mx) + ", " + ToText(my) + ")";
      return e;
    }
    ax += xs_[i];
    ay += ys_[i];
  }
  e.dx_px = ax / n;
  e.dy_px = ay / n;
  e.support = n;
  if (std::hypot(e.dx_px, e.dy_px) > c.max_shift_px) {
    e.reason = "shift " + ToText(std::hypot(e.dx_px, e.dy_px)) + " px exceeds max_shift_px " +
               ToText(c.max_shift_px);
    return e;
  }
  e.valid = true;
  e.confidence = std::min(1.0, response_sum / n) * n / static_cast<double>(c.patches);
  return e;
}

}  // namespace daasim::stabilize
