#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include "cv_view.h"
#include "daasim/stabilize/motion.h"
#include "daasim/stabilize/stabilizer.h"

namespace daasim::stabilize {
namespace {

// Vertex of the parabola through (-1, a), (0, b), (1, c), in (-0.5, 0.5).
double ParabolaPeak(double a, double b, double c) {
  const double d = a - 2 * b + c;
  if (d >= 0) return 0;
  return std::clamp(0.5 * (a - c) / d, -0.5, 0.5);
}

// The best interior peak of a correlation map and its sub-pixel offset; false when the
// maximum sits on the map's edge (the true peak may lie outside the search).
bool Peak(const cv::Mat& ncc, double* px, double* py, double* value) {
  double maxv;
  cv::Point at;
  cv::minMaxLoc(ncc, nullptr, &maxv, nullptr, &at);
  *value = maxv;
  if (at.x <= 0 || at.y <= 0 || at.x >= ncc.cols - 1 || at.y >= ncc.rows - 1) return false;
  const auto v = [&](int dy, int dx) {
    return static_cast<double>(ncc.at<float>(at.y + dy, at.x + dx));
  };
  *px = at.x + ParabolaPeak(v(0, -1), v(0, 0), v(0, 1));
  *py = at.y + ParabolaPeak(v(-1, 0), v(0, 0), v(1, 0));
  return true;
}

double Median(std::vector<double>* v) {
  const size_t mid = v->size() / 2;
  std::nth_element(v->begin(), v->begin() + mid, v->end());
  double m = (*v)[mid];
  if (v->size() % 2 == 0) m = 0.5 * (m + *std::max_element(v->begin(), v->begin() + mid));
  return m;
}

}  // namespace

MotionEstimate CombineVotes(const std::vector<ShiftVote>& votes, const ImageMethodConfig& c) {
  MotionEstimate e;
  const int n = static_cast<int>(votes.size());
  if (n < c.min_support) {
    e.reason = "too few features: " + std::to_string(n) + " < " + std::to_string(c.min_support);
    return e;
  }
  std::vector<double> xs(n), ys(n);
  for (int i = 0; i < n; ++i) {
    xs[i] = votes[i].dx;
    ys[i] = votes[i].dy;
  }
  const double mx = Median(&xs), my = Median(&ys);
  int inliers = 0, lk_inliers = 0;
  double sx = 0, sy = 0, lx = 0, ly = 0;
  uint64_t tiles = 0;
  // Agreement is judged within inlier_px (wide enough for terrain parallax); the result
  // averages only the votes within average_px, so the parallax tails do not pull it.
  for (const ShiftVote& v : votes) {
    const double d = std::hypot(v.dx - mx, v.dy - my);
    if (d > c.inlier_px) continue;
    ++inliers;
    tiles |= uint64_t{1} << (v.tile % 64);
    if (d > c.average_px) continue;
    sx += v.dx;
    sy += v.dy;
    if (v.lk) {
      ++lk_inliers;
      lx += v.dx;
      ly += v.dy;
    }
  }
  int averaged = 0;
  for (const ShiftVote& v : votes) averaged += std::hypot(v.dx - mx, v.dy - my) <= c.average_px;
  e.support = inliers;
  const double fraction = static_cast<double>(inliers) / n;
  if (inliers < c.min_support) {
    e.reason = "too few agreeing features: " + std::to_string(inliers) + " < " +
               std::to_string(c.min_support);
    return e;
  }
  if (fraction < c.min_inlier_fraction) {
    e.reason = "estimates disagree: " + std::to_string(inliers) + " of " + std::to_string(n) +
               " within " + ToText(c.inlier_px) + " px of the median";
    return e;
  }
  if (__builtin_popcountll(tiles) < 2) {
    e.reason = "the agreeing features lie in one tile only";
    return e;
  }
  // Lucas-Kanade is the more precise sub-pixel measure; templates back it up.
  if (lk_inliers >= 3) {
    e.dx_px = lx / lk_inliers;
    e.dy_px = ly / lk_inliers;
  } else if (averaged > 0) {
    e.dx_px = sx / averaged;
    e.dy_px = sy / averaged;
  } else {
    e.dx_px = mx;
    e.dy_px = my;
  }
  if (std::hypot(e.dx_px, e.dy_px) > c.max_shift_px) {
    e.reason = "shift " + ToText(std::hypot(e.dx_px, e.dy_px)) + " px exceeds max_shift_px " +
               ToText(c.max_shift_px);
    return e;
  }
  e.valid = true;
  e.confidence = fraction * std::min(1.0, inliers / (2.0 * c.min_support));
  return e;
}

ImageMotion::ImageMotion(const ImageMethodConfig& config) : config_(config) { config_.Validate(); }

MotionEstimate ImageMotion::Estimate(const Image8& cur, const ShiftPrior* prior) {
  return history_.Step(cur, config_.tile_px, [&] { return EstimateFromPrev(cur, prior); });
}

bool ImageMotion::CoarseShift(cv::Point2d* shift) {
  constexpr int kR = TextureMap::kReduce;
  const int s = static_cast<int>(std::ceil(config_.max_shift_px / kR)) + 1;
  const int rt = config_.tile_px / kR;
  scratch_x_.clear();
  scratch_y_.clear();
  for (const Tile& t : tiles_) {
    const cv::Mat tmpl = history_.prev_tex.reduced()(cv::Rect(t.x / kR, t.y / kR, rt, rt));
    const cv::Mat area =
        history_.cur_tex.reduced()(cv::Rect(t.x / kR - s, t.y / kR - s, rt + 2 * s, rt + 2 * s));
    cv::matchTemplate(area, tmpl, ncc_, cv::TM_CCOEFF_NORMED);
    double px, py, value;
    if (!Peak(ncc_, &px, &py, &value) || value < config_.min_ncc) continue;
    scratch_x_.push_back((px - s) * kR);
    scratch_y_.push_back((py - s) * kR);
  }
  if (scratch_x_.empty()) return false;
  *shift = {Median(&scratch_x_), Median(&scratch_y_)};
  return true;
}

MotionEstimate ImageMotion::EstimateFromPrev(const Image8& cur, const ShiftPrior* prior) {
  MotionEstimate e;
  const ImageMethodConfig& c = config_;
  const int margin = static_cast<int>(std::ceil(c.max_shift_px)) + 8 + c.lk_window_px;
  history_.prev_tex.Best(c.max_tiles, c.min_texture, margin, &tiles_);
  if (static_cast<int>(tiles_.size()) < c.min_tiles) {
    e.reason = "featureless: " + std::to_string(tiles_.size()) + " textured tiles < min_tiles " +
               std::to_string(c.min_tiles);
    return e;
  }
  // The predicted displacement at a previous-frame pixel: the coarse match's constant,
  // or the prior's pixel map.
  cv::Point2d coarse;
  int radius = 3;  // the coarse match's error is below 2 px
  if (prior != nullptr) {
    radius = std::max(1, static_cast<int>(std::ceil(prior->radius_px)));
  } else if (!CoarseShift(&coarse)) {
    e.reason = "no coarse template match reaches min_ncc " + ToText(c.min_ncc);
    return e;
  }
  const auto predict = [&](double x, double y) {
    if (prior == nullptr) return coarse;
    const Eigen::Vector3d q = prior->H_cur_from_prev * Eigen::Vector3d(x, y, 1);
    return cv::Point2d(q.x() / q.z() - x, q.y() / q.z() - y);
  };
  const cv::Mat prev = internal::View(history_.prev), now = internal::View(cur);
  const int half = c.tile_px / 2, quarter = c.tile_px / 4;
  const int w = cur.width(), h = cur.height();
  votes_.clear();
  for (size_t ti = 0; ti < tiles_.size(); ++ti) {
    const Tile& t = tiles_[ti];
    const double centre_x = t.x + c.tile_px / 2.0 - 0.5, centre_y = t.y + c.tile_px / 2.0 - 0.5;
    const cv::Point2d pred = predict(centre_x, centre_y);
    const int cx = static_cast<int>(std::lround(pred.x)),
              cy = static_cast<int>(std::lround(pred.y));
    // Template: the tile's central half, searched +-radius around the prediction.
    const int tx = t.x + quarter, ty = t.y + quarter;
    const cv::Rect area(tx + cx - radius, ty + cy - radius, half + 2 * radius, half + 2 * radius);
    cv::Point2d init = pred;
    if ((area & cv::Rect(0, 0, w, h)) == area) {
      cv::matchTemplate(now(area), prev(cv::Rect(tx, ty, half, half)), ncc_, cv::TM_CCOEFF_NORMED);
      double px, py, value;
      if (Peak(ncc_, &px, &py, &value) && value >= c.min_ncc) {
        init = {cx - radius + px, cy - radius + py};
        votes_.push_back({init.x - pred.x, init.y - pred.y, static_cast<int>(ti), false});
      }
    }
    // Lucas-Kanade on Shi-Tomasi corners of the tile, inside a region around it that holds
    // the shifted window (both frames cut at the same place).
    cv::goodFeaturesToTrack(prev(cv::Rect(t.x, t.y, c.tile_px, c.tile_px)), corners_,
                            c.features_per_tile, 0.05, std::max(3, quarter));
    if (corners_.empty()) continue;
    const int grow = std::abs(cx) + std::abs(cy) + radius + c.lk_window_px / 2 + 4;
    const cv::Rect roi =
        cv::Rect(t.x - grow, t.y - grow, c.tile_px + 2 * grow, c.tile_px + 2 * grow) &
        cv::Rect(0, 0, w, h);
    pts_prev_.clear();
    pts_cur_.clear();
    for (int i = 0; i < corners_.rows; ++i) {
      const cv::Point2f p = corners_.at<cv::Point2f>(i) + cv::Point2f(t.x - roi.x, t.y - roi.y);
      pts_prev_.push_back(p);
      pts_cur_.push_back(p + cv::Point2f(static_cast<float>(init.x), static_cast<float>(init.y)));
    }
    cv::calcOpticalFlowPyrLK(
        prev(roi), now(roi), pts_prev_, pts_cur_, status_, err_,
        cv::Size(c.lk_window_px, c.lk_window_px), 1,
        cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, c.lk_iterations, 0.005),
        cv::OPTFLOW_USE_INITIAL_FLOW);
    for (size_t i = 0; i < pts_prev_.size(); ++i) {
      if (!status_[i]) continue;
      const cv::Point2d fp = predict(pts_prev_[i].x + roi.x, pts_prev_[i].y + roi.y);
      votes_.push_back({pts_cur_[i].x - pts_prev_[i].x - fp.x,
                        pts_cur_[i].y - pts_prev_[i].y - fp.y, static_cast<int>(ti), true});
    }
  }
  // Residual votes: the max-shift test applies to the whole shift, not the residual.
  ImageMethodConfig cc = c;
  cc.max_shift_px = 1e9;
  e = CombineVotes(votes_, cc);
  if (!e.valid) return e;
  if (prior != nullptr && std::hypot(e.dx_px, e.dy_px) > prior->radius_px + 1) {
    e.valid = false;
    e.reason = "image shift lies outside the prior's search radius";
    return e;
  }
  const cv::Point2d base = predict(prior ? prior->cx : 0, prior ? prior->cy : 0);
  e.dx_px += base.x;
  e.dy_px += base.y;
  if (std::hypot(e.dx_px, e.dy_px) > c.max_shift_px) {
    e.valid = false;
    e.reason = "shift " + ToText(std::hypot(e.dx_px, e.dy_px)) + " px exceeds max_shift_px " +
               ToText(c.max_shift_px);
  }
  return e;
}

}  // namespace daasim::stabilize
