#include <algorithm>
#include <cfloat>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include "cv_view.h"
#include "daasim/core/error.h"
#include "daasim/stabilize/motion.h"

namespace daasim::stabilize {

PhaseCorrelator::PhaseCorrelator(int n) : n_(n) {
  DAASIM_CHECK(n >= 2 && (n & (n - 1)) == 0);  // even, and its own optimal DFT size
  cv::createHanningWindow(window_, cv::Size(n, n), CV_32F);
}

void PhaseCorrelator::Spectrum(cv::Mat* patch, cv::Mat* spectrum) const {
  DAASIM_CHECK(patch->type() == CV_32FC1 && patch->rows == n_ && patch->cols == n_);
  cv::multiply(window_, *patch, *patch);  // phaseCorrelate's order of operands
  cv::dft(*patch, *spectrum, cv::DFT_REAL_OUTPUT);
}

cv::Point2d PhaseCorrelator::Correlate(const cv::Mat& spectrum_a, const cv::Mat& spectrum_b,
                                       double* response) {
  const int n = n_;
  // phaseCorrelate's mulSpectrums(a, b, conj b), magnitude and divSpectrums by it in one
  // float pass over the CCS layout: each pair c = a * conj(b) scaled to c * |c| / (|c|^2 +
  // FLT_EPSILON) (OpenCV's division by (|c|, 0); 0 where c is), the purely real bins (first
  // and last column's first and last row) a * b / (|a * b| + FLT_EPSILON). OpenCV rounds its
  // products and moduli through double; the result differs in the last bits only.
  whitened_.create(n, n, CV_32FC1);
  const auto whiten = [](float ar, float ai, float br, float bi, float* wr, float* wi) {
    const float cr = ar * br + ai * bi, ci = ai * br - ar * bi;
    const float q = cr * cr + ci * ci;
    const float k = std::sqrt(q) / (q + FLT_EPSILON);
    *wr = cr * k;
    *wi = ci * k;
  };
  for (const int col : {0, n - 1}) {
    for (const int row : {0, n - 1}) {
      const float c = spectrum_a.at<float>(row, col) * spectrum_b.at<float>(row, col);
      whitened_.at<float>(row, col) = c / (std::abs(c) + FLT_EPSILON);
    }
    for (int j = 1; j <= n - 2; j += 2)
      whiten(spectrum_a.at<float>(j, col), spectrum_a.at<float>(j + 1, col),
             spectrum_b.at<float>(j, col), spectrum_b.at<float>(j + 1, col),
             &whitened_.at<float>(j, col), &whitened_.at<float>(j + 1, col));
  }
  for (int r = 0; r < n; ++r) {
    const float* a = spectrum_a.ptr<float>(r);
    const float* b = spectrum_b.ptr<float>(r);
    float* w = whitened_.ptr<float>(r);
    for (int j = 1; j < n - 1; j += 2) whiten(a[j], a[j + 1], b[j], b[j + 1], &w[j], &w[j + 1]);
  }
  cv::idft(whitened_, whitened_);
  // Quadrant swap (zero shift at the centre), then the first maximum in row order.
  const int h = n / 2;
  shifted_.create(n, n, CV_32FC1);
  for (int r = 0; r < n; ++r) {
    const float* s = whitened_.ptr<float>((r + h) % n);
    float* d = shifted_.ptr<float>(r);
    std::copy(s + h, s + n, d);
    std::copy(s, s + h, d + h);
  }
  cv::Point peak;
  cv::minMaxLoc(shifted_, nullptr, nullptr, nullptr, &peak);
  // The weighted centroid of the 5x5 box around the peak (clipped to the matrix).
  double sx = 0, sy = 0, sum = 0;
  for (int y = std::max(peak.y - 2, 0); y <= std::min(peak.y + 2, n - 1); ++y) {
    const float* row = shifted_.ptr<float>(y);
    for (int x = std::max(peak.x - 2, 0); x <= std::min(peak.x + 2, n - 1); ++x) {
      sx += static_cast<double>(x) * row[x];
      sy += static_cast<double>(y) * row[x];
      sum += static_cast<double>(row[x]);
    }
  }
  if (response != nullptr) *response = sum / (n * n);
  sum += DBL_EPSILON;
  return cv::Point2d(n / 2.0 - sx / sum, n / 2.0 - sy / sum);
}

namespace {
const PhaseMethodConfig& Validated(const PhaseMethodConfig& c) {
  c.Validate();
  return c;
}
}  // namespace

// Validated before the correlator sees patch_px, so bad input throws rather than aborts.
PhaseMotion::PhaseMotion(const PhaseMethodConfig& config)
    : config_(Validated(config)), correlator_(config_.patch_px) {}

MotionEstimate PhaseMotion::Estimate(const Image8& cur) {
  ++serial_;
  return history_.Step(cur, config_.patch_px, [&] { return EstimateFromPrev(cur); });
}

const cv::Mat& PhaseMotion::SpectrumAt(const cv::Mat& frame_px, long frame, const Tile& t) {
  CachedSpectrum* slot = nullptr;
  for (CachedSpectrum& s : cache_) {
    if (s.frame == frame && s.x == t.x && s.y == t.y) return s.spectrum;
    // Entries older than the previous frame are free.
    if (slot == nullptr && s.frame < serial_ - 1) slot = &s;
  }
  DAASIM_CHECK(slot != nullptr);
  frame_px(cv::Rect(t.x, t.y, config_.patch_px, config_.patch_px)).convertTo(patch_, CV_32F);
  if (config_.presmooth_sigma_px > 0)
    cv::GaussianBlur(patch_, patch_, cv::Size(0, 0), config_.presmooth_sigma_px);
  correlator_.Spectrum(&patch_, &slot->spectrum);
  slot->frame = frame;
  slot->x = t.x;
  slot->y = t.y;
  return slot->spectrum;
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
    double response = 0;
    const cv::Mat& spectrum_prev = SpectrumAt(prev, serial_ - 1, t);
    const cv::Mat& spectrum_now = SpectrumAt(now, serial_, t);
    const cv::Point2d s = correlator_.Correlate(spectrum_prev, spectrum_now, &response);
    if (response < c.min_response) continue;
    cv::Point2d d = s;
    if (c.refine) {
      // phaseCorrelate's own sub-pixel step (a 5x5 centroid of the whitened correlation)
      // is off by up to 0.5 px under 3.5 DN noise: one Lucas-Kanade window over the
      // patch's central half, started at its estimate, refines it.
      // The region LK reads (its derivatives cover all of it): the window around the patch
      // centre, grown by the shift and a margin for the iterations, the bilinear taps and
      // the Scharr kernel.
      const int win = (c.patch_px / 2) | 1;
      const int grow = static_cast<int>(std::ceil(std::abs(s.x) + std::abs(s.y))) + 2;
      const int side = win + 2 * grow + 2, inset = (c.patch_px - side) / 2;
      const cv::Rect roi = cv::Rect(t.x + inset, t.y + inset, side, side) &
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
