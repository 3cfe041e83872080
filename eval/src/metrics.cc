#include "daasim/eval/metrics.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <type_traits>

#include "daasim/core/error.h"

namespace daasim::eval {
namespace {
constexpr double kFloor = 1e-30;
double Db(double num, double den) {
  return 20.0 * std::log10(std::max(num, kFloor) / std::max(den, kFloor));
}
}  // namespace

void EvalConfig::Validate() const {
  DAASIM_REQUIRE(track_radius_px > 0 && std::isfinite(track_radius_px),
                 "EvalConfig.track_radius_px", track_radius_px, "must be > 0");
  DAASIM_REQUIRE(target_radius_min_px > 0 && std::isfinite(target_radius_min_px),
                 "EvalConfig.target_radius_min_px", target_radius_min_px, "must be > 0");
  DAASIM_REQUIRE(consistent_frames >= 1, "EvalConfig.consistent_frames", consistent_frames,
                 "must be >= 1");
}

const char* TargetValueName(EvalConfig::TargetValue value) {
  return value == EvalConfig::TargetValue::kPeak ? "peak" : "mean";
}

const char* ViterbiMapName(EvalConfig::ViterbiMap value) {
  return value == EvalConfig::ViterbiMap::kNms ? "nms" : "dmax";
}

const char* HmmMinValueName(EvalConfig::HmmMinValue value) {
  return value == EvalConfig::HmmMinValue::kUniform ? "uniform" : "floor";
}

bool AboveHorizon(const HorizonGeometry& g, double u, double v) {
  PixelPos p{u, v};
  if (g.H_rendered_from_scored) p = ApplyHomography(*g.H_rendered_from_scored, p);
  const Eigen::Vector3d ray_W = g.R_WC * PinholeRay(g.camera, p);
  return std::atan2(ray_W.z(), ray_W.head<2>().norm()) > g.elevation_rad;
}

const ObjectSample* ObjectAt(const TruthSample& truth, double u, double v, double radius_px) {
  const ObjectSample* best = nullptr;
  double best_d = 0;
  for (const ObjectSample& o : truth.others) {
    if (!o.in_view) continue;
    const double d = std::hypot(u - o.centre.u, v - o.centre.v);
    if (d <= std::max(radius_px, o.half_extent_px) && (!best || d < best_d)) {
      best = &o;
      best_d = d;
    }
  }
  return best;
}

namespace {

// Row sums of a uint16 map in uint64 (exact for any width); floats add as float, as the
// vectorised float pass always has.
template <class T>
using RowSum = std::conditional_t<std::is_integral_v<T>, uint64_t, float>;

template <class T>
FrameScore ScoreMap(const ScoredMap<T>& map, const TruthSample& truth, const Estimate& estimate,
                    double threshold, const EvalConfig& config) {
  const ImageT<T>& output = map.image;
  const double scale = map.scale;
  DAASIM_REQUIRE(scale > 0 && std::isfinite(scale), "ScoreFrame scale", scale, "must be > 0");
  const size_t h_rows = static_cast<size_t>(output.height());
  DAASIM_REQUIRE(map.row_sum.size() == map.row_max.size() &&
                     (map.row_sum.empty() || map.row_sum.size() == h_rows),
                 "ScoreFrame row sums/maxima", map.row_sum.size(),
                 "must be empty or one per image row (" + std::to_string(h_rows) + ")");
  const bool have_rows = !map.row_sum.empty();
  FrameScore s;
  s.in_view = truth.in_view;
  s.declared = estimate.statistic > threshold;
  const double du = estimate.col - truth.centre.u, dv = estimate.row - truth.centre.v;
  s.error_px = std::sqrt(du * du + dv * dv);
  s.tracked = truth.in_view && s.error_px <= config.track_radius_px;
  // A declaration on the aircraft is not a false alarm even where it is more than the
  // tracking radius from the reference point (a 15 px wide target at close range).
  s.on_target =
      truth.in_view && s.error_px <= std::max(config.track_radius_px, truth.half_extent_px);
  s.false_alarm = s.declared && !s.on_target;
  if (s.false_alarm && !truth.others.empty()) {
    if (const ObjectSample* o =
            ObjectAt(truth, estimate.col, estimate.row, config.track_radius_px)) {
      s.object_id = o->id;
      s.on_bird = o->bird;
      s.false_alarm = o->bird;
    }
  }
  if (s.declared && truth.horizon.known) {
    s.horizon = AboveHorizon(truth.horizon, estimate.col, estimate.row)
                    ? FrameScore::Horizon::kAbove
                    : FrameScore::Horizon::kBelow;
  }

  // One vectorised pass for the sum and the maximum of every row; only the few rows that
  // cross the target disc's bounding box are looked at pixel by pixel.
  const int w = output.width(), h = output.height();
  const double radius = std::max(config.target_radius_min_px, truth.half_extent_px);
  int r0 = h, r1 = -1, c0 = 0, c1 = -1;
  if (truth.in_view) {
    r0 = std::max(0, static_cast<int>(std::floor(truth.centre.v - radius)));
    r1 = std::min(h - 1, static_cast<int>(std::ceil(truth.centre.v + radius)));
    c0 = std::max(0, static_cast<int>(std::floor(truth.centre.u - radius)));
    c1 = std::min(w - 1, static_cast<int>(std::ceil(truth.centre.u + radius)));
  }
  // Values below map.min_value count as min_value in P_T, P_N and P_F (raw maxima too,
  // for the detection window).
  const double lo = map.min_value;
  DAASIM_REQUIRE(lo >= 0 && std::isfinite(lo), "ScoreFrame min_value", lo, "must be >= 0");
  double total = 0, target_sum = 0, target_peak = 0;
  double p_f = -std::numeric_limits<double>::infinity();
  int target_n = 0;
  for (int r = 0; r < h; ++r) {
    const T* row = output.row(r);
    if ((r < r0 || r > r1) && have_rows && lo == 0) {
      total += map.row_sum[static_cast<size_t>(r)];
      p_f = std::max(p_f, map.row_max[static_cast<size_t>(r)]);
      continue;
    }
    if ((r < r0 || r > r1) && lo > 0) {
      double row_sum = 0;
      const double row_lo = lo;
#pragma omp simd reduction(+ : row_sum)
      for (int c = 0; c < w; ++c) {
        const double v = row[c];
        row_sum += v > row_lo ? v : row_lo;
      }
      total += row_sum;
      double row_max = 0;
      if (have_rows) {
        row_max = map.row_max[static_cast<size_t>(r)];
      } else {
        for (int c = 0; c < w; ++c) row_max = std::max<double>(row_max, row[c]);
      }
      p_f = std::max(p_f, row_max);
      continue;
    }
    if (r < r0 || r > r1) {
      RowSum<T> row_sum = 0;
      T row_max = std::numeric_limits<T>::lowest();
#pragma omp simd reduction(+ : row_sum) reduction(max : row_max)
      for (int c = 0; c < w; ++c) {
        row_sum += row[c];
        row_max = row[c] > row_max ? row[c] : row_max;
      }
      total += row_sum;
      p_f = std::max<double>(p_f, row_max);
      continue;
    }
    const double y = r - truth.centre.v;
    for (int c = 0; c < w; ++c) {
      total += std::max<double>(row[c], lo);
      const double x = c - truth.centre.u;
      if (c >= c0 && c <= c1 && x * x + y * y <= radius * radius) {
        target_sum += std::max<double>(row[c], lo);
        target_peak = target_n == 0 ? row[c] : std::max<double>(target_peak, row[c]);
        ++target_n;
      } else {
        p_f = std::max<double>(p_f, row[c]);
      }
    }
  }
  const long nontarget_n = static_cast<long>(w) * h - target_n;
  const bool peak = config.target_value == EvalConfig::TargetValue::kPeak;
  s.target_peak = scale * target_peak;
  s.non_target_peak = std::isfinite(p_f) ? scale * p_f : 0.0;
  s.p_t = target_n == 0 ? 0
          : peak        ? scale * std::max(target_peak, lo)
                        : scale * target_sum / target_n;
  s.p_n = nontarget_n > 0 ? scale * (total - target_sum) / nontarget_n : 0;
  s.p_f = std::isfinite(p_f) ? scale * std::max(p_f, lo) : 0.0;
  s.tdsnr_db = Db(s.p_t, s.p_n);
  s.fdsnr_db = Db(s.p_f, s.p_n);
  s.delta_dsnr_db = Db(s.p_t, s.p_f);
  return s;
}

}  // namespace

FrameScore ScoreFrame(const ImageF& output, const TruthSample& truth, const Estimate& estimate,
                      double threshold, const EvalConfig& config) {
  return ScoreMap(ScoredMap<float>{output}, truth, estimate, threshold, config);
}

FrameScore ScoreFrame(const ScoredMap<float>& map, const TruthSample& truth,
                      const Estimate& estimate, double threshold, const EvalConfig& config) {
  return ScoreMap(map, truth, estimate, threshold, config);
}

FrameScore ScoreFrame(const ScoredMap<uint16_t>& map, const TruthSample& truth,
                      const Estimate& estimate, double threshold, const EvalConfig& config) {
  return ScoreMap(map, truth, estimate, threshold, config);
}

namespace {
const EvalConfig& Validated(const EvalConfig& config) {
  config.Validate();
  return config;
}
}  // namespace

RunScorer::RunScorer(const EvalConfig& config, double frame_rate_hz)
    : config_(Validated(config)),
      frame_rate_hz_(frame_rate_hz),
      window_(config_.consistent_frames) {
  DAASIM_REQUIRE(frame_rate_hz >= 0 && std::isfinite(frame_rate_hz), "RunScorer frame_rate_hz",
                 frame_rate_hz, "must be >= 0");
}

void RunScorer::Add(const TruthSample& truth, const FrameScore& score) {
  RunSummary& s = summary_;
  ++s.frames;
  if (frame_rate_hz_ > 0) s.observed_s = s.frames / frame_rate_hz_;
  if (score.in_view) {
    ++s.frames_in_view;
    sum_tdsnr_ += score.tdsnr_db;
    sum_fdsnr_ += score.fdsnr_db;
    sum_delta_ += score.delta_dsnr_db;
    s.mean_tdsnr_db = sum_tdsnr_ / s.frames_in_view;
    s.mean_fdsnr_db = sum_fdsnr_ / s.frames_in_view;
    s.mean_delta_dsnr_db = sum_delta_ / s.frames_in_view;
  }
  if (score.tracked) ++tracked_;
  s.tracking_fraction = s.frames_in_view > 0 ? static_cast<double>(tracked_) / s.frames_in_view : 0;
  if (score.false_alarm) ++s.false_alarms;
  if (score.false_alarm && !score.on_bird) {
    s.false_alarms_above_horizon += score.horizon == FrameScore::Horizon::kAbove;
    s.false_alarms_below_horizon += score.horizon == FrameScore::Horizon::kBelow;
  }
  if (!truth.others.empty()) {
    RunSummary::ObjectDetections& main = Aircraft(truth.id);
    main.frames_in_view += truth.in_view;
    for (const ObjectSample& o : truth.others) {
      if (!o.bird) Aircraft(o.id).frames_in_view += o.in_view;
    }
    s.bird_false_alarms += score.on_bird && score.declared;
    const bool on_main = score.declared && score.on_target;
    const ObjectSample* hit = nullptr;
    for (const ObjectSample& o : truth.others) {
      if (o.id == score.object_id && !o.bird && score.declared) hit = &o;
    }
    if (on_main || hit) {
      RunSummary::ObjectDetections& d = Aircraft(on_main ? truth.id : hit->id);
      if (d.declared_frames++ == 0) {
        d.first_detection_frame = truth.frame;
        d.first_detection_range_m = on_main ? truth.range_m : hit->range_m;
      }
    }
  }

  const auto events = window_.Add({score.target_peak, score.non_target_peak, score.in_view,
                                   score.declared && score.on_target, score.delta_dsnr_db});
  if (events.consistent) {
    s.consistent_detection = true;
    s.detection_frame = truth.frame;
    s.detection_time_s = truth.t_s;
    s.detection_range_m = truth.range_m;
    s.detection_tti_s = truth.time_to_impact_s;
    s.detection_delta_dsnr_db = events.consistent->mean_delta_dsnr_db;
    s.meets_12_5s_rule = truth.time_to_impact_s >= kRequiredTimeToImpact_s;
  }
  if (events.operational) {
    s.operational_detection_frame = truth.frame;
    s.operational_range_m = truth.range_m;
    s.operational_tti_s = truth.time_to_impact_s;
  }
}

RunSummary::ObjectDetections& RunScorer::Aircraft(int id) {
  for (RunSummary::ObjectDetections& d : summary_.aircraft) {
    if (d.id == id) return d;
  }
  summary_.aircraft.push_back({});
  summary_.aircraft.back().id = id;
  return summary_.aircraft.back();
}

}  // namespace daasim::eval
