#pragma once
// Scores a detector's per-frame output against the exact truth, with the paper's
// metrics (Lai, Mejias & Ford 2011 §4): TDSNR, FDSNR, ΔDSNR (eqs. 11–13), tracking
// success (estimate within 2 px), consistent detection (a threshold that detects the
// target in W successive frames with zero false alarms) and the jitter rule of thumb.
// eval knows nothing of how the truth was made: the app fills TruthSample from sim.

#include <Eigen/Core>
#include <optional>
#include <span>
#include <vector>

#include "daasim/core/image.h"
#include "daasim/core/pinhole.h"
#include "daasim/eval/detection_window.h"

namespace daasim::eval {

struct EvalConfig {
  // Successful tracking: estimate within this distance of the true centre (paper: 2 px).
  double track_radius_px = 2.0;
  // Target pixels for TDSNR/FDSNR: pixel centres within max(this, the target's projected
  // half-extent) of the true centre; every other pixel is non-target.
  double target_radius_min_px = 1.0;
  // Consistent detection window (paper: 10 successive frames).
  int consistent_frames = 10;
  // P_T, the filter's value "at the target" in TDSNR and ΔDSNR: the maximum over the
  // target pixels (the default), the counterpart of P_F, the highest non-target value,
  // and what reproduces the paper's ΔDSNR figures; or their mean (docs/validation.md,
  // "Which value is P_T").
  enum class TargetValue { kMean, kPeak };
  TargetValue target_value = TargetValue::kPeak;
  // The lowest HMM posterior value P_T, P_N and P_F see (docs/metrics.md): the uniform
  // prior 1/N (values below it count as 1/N; how far below is set by the posterior floor,
  // an arbitrary constant, not by the data), or the floor itself (no clipping).
  enum class HmmMinValue { kFloor, kUniform };
  HmmMinValue hmm_min_value = HmmMinValue::kUniform;
  // The Viterbi map scored: D_max, the filter's output (the default), or D_max after the
  // non-maximum suppression the paper applies "to the output" (docs/metrics.md, item 4.3).
  enum class ViterbiMap { kDmax, kNms };
  ViterbiMap viterbi_map = ViterbiMap::kDmax;
  void Validate() const;
};
// The scenario spelling of a ViterbiMap (eval.viterbi_map: dmax | nms).
const char* ViterbiMapName(EvalConfig::ViterbiMap value);
// The scenario spelling of a TargetValue (eval.target_value: mean | peak).
const char* TargetValueName(EvalConfig::TargetValue value);
// The scenario spelling of an HmmMinValue (eval.hmm_min_value: floor | uniform).
const char* HmmMinValueName(EvalConfig::HmmMinValue value);

// An object beside the main intruder: another aircraft (a declaration on it detects it)
// or a bird (a declaration on it is a false alarm).
struct ObjectSample {
  int id = 0;
  bool bird = false;
  PixelPos centre;
  double half_extent_px = 0;
  bool in_view = false;
  double range_m = 0;
};

// What the horizon split of a frame's declarations needs (pipeline's HorizonGeometryOf
// fills it): the rendered frame's camera, its pose (jitter included) and the elevation of
// the visible horizon seen from it. Plain data, so a TruthSample is copied without
// allocating.
struct HorizonGeometry {
  bool known = false;  // false: not known, and false alarms are not split by the horizon
  Pinhole camera;      // the rendered frame's intrinsics and lens
  Eigen::Matrix3d R_WC = Eigen::Matrix3d::Identity();  // camera to world (world z up)
  double elevation_rad = 0;  // of the visible horizon, from the camera's position
  // The scored frame's pixel to the rendered frame's (a stabiliser's warp undone); absent:
  // the scored frame is the rendered one.
  std::optional<Eigen::Matrix3d> H_rendered_from_scored;
};

// Whether the ray through pixel (u = column, v = row) of the scored frame, taken back to
// the rendered frame, turned into the world, points above the visible horizon. g.known.
bool AboveHorizon(const HorizonGeometry& g, double u, double v);

struct TruthSample {
  int frame = 0;
  double t_s = 0;
  PixelPos centre;            // exact sub-pixel image position of the intruder
  double half_extent_px = 0;  // half the projected size (bbox diagonal / 2)
  bool in_view = false;
  double range_m = 0;
  double time_to_impact_s = 0;       // the paper's straight-line estimate at this frame
  int id = 1;                        // the intruder's object id
  std::vector<ObjectSample> others;  // further aircraft and birds (empty: the intruder alone)
  // Which side of the visible horizon a pixel of the scored frame looks at (AboveHorizon;
  // the caller knows the camera pose and the terrain).
  HorizonGeometry horizon;
};

// The object of `others` a position falls on: within max(radius_px, its half-extent) of
// its centre, in view, the nearest such; null when none.
const ObjectSample* ObjectAt(const TruthSample& truth, double u, double v, double radius_px);

struct Estimate {
  double statistic = 0;  // η (HMM) or λ (Viterbi)
  int row = 0, col = 0;  // γ_k or ς_k
};

struct FrameScore {
  double p_t = 0;              // filter output at the target: peak (or mean) over target pixels
  double p_n = 0;              // mean over non-target pixels
  double p_f = 0;              // highest non-target value
  double target_peak = 0;      // highest target-pixel value (unclipped)
  double non_target_peak = 0;  // highest non-target value (unclipped; p_f may be clipped)
  double tdsnr_db = 0, fdsnr_db = 0, delta_dsnr_db = 0;
  double error_px = 0;  // estimate to truth
  bool in_view = false;
  bool tracked = false;      // in view and error <= track_radius_px (the paper's rule)
  bool on_target = false;    // in view and error <= max(track_radius_px, half_extent_px)
  bool declared = false;     // statistic > operational threshold
  bool false_alarm = false;  // declared but not on the target (nor on another aircraft)
  // Declared on an object of TruthSample::others: its id (-1: none); a bird's is a false
  // alarm, another aircraft's a detection of it.
  int object_id = -1;
  bool on_bird = false;
  // Where a declaration's pixel is (TruthSample::horizon); kUnknown when not declared
  // or when the truth does not say.
  enum class Horizon { kUnknown, kAbove, kBelow };
  Horizon horizon = Horizon::kUnknown;
};

// Scores one frame. `output` is the filter's output map (HMM: the dominant filter's
// posterior; Viterbi: D_max). Decibel ratios use a floor of 1e-30 so an all-zero map
// gives finite numbers.
FrameScore ScoreFrame(const ImageF& output, const TruthSample& truth, const Estimate& estimate,
                      double threshold, const EvalConfig& config);
// A filter's output map as a per-frame scorer takes it, so the filter need not write a
// scaled float copy each frame: pixel value v means v·scale (scale > 0) — the Viterbi
// state in Q8.8 (1/256), the HMM's unnormalised posterior (1/mass). row_sum and
// row_max, where the filter computed them (one value per row, in pixel units, or
// empty), let ScoreFrame read only the rows that cross the target disc.
template <class T>
struct ScoredMap {
  const ImageT<T>& image;
  double scale = 1;
  std::span<const double> row_sum = {}, row_max = {};
  // Pixel values below this (pixel units, >= 0) count as it in P_T, P_N and P_F; 0: none.
  double min_value = 0;
};
// Equal to ScoreFrame on the scaled float map up to the order of the sums.
FrameScore ScoreFrame(const ScoredMap<float>& map, const TruthSample& truth,
                      const Estimate& estimate, double threshold, const EvalConfig& config);
FrameScore ScoreFrame(const ScoredMap<uint16_t>& map, const TruthSample& truth,
                      const Estimate& estimate, double threshold, const EvalConfig& config);

struct RunSummary {
  int frames = 0, frames_in_view = 0;
  // Consistent detection in the paper's sense (DetectionWindow): the first window of W
  // successive frames in which min(target peak) > max(highest non-target value), i.e. a
  // threshold exists that detects the target in all W frames with zero false alarms.
  // Detection is dated at the window's last frame: the moment the decision is available.
  bool consistent_detection = false;
  int detection_frame = -1;
  double detection_time_s = 0, detection_range_m = 0, detection_tti_s = 0;
  double detection_delta_dsnr_db = 0;  // ΔDSNR averaged over the window
  bool meets_12_5s_rule = false;       // time to impact at detection >= 12.5 s (AC 90-48C)
  // At the operational threshold: the first frame ending W successive frames declared
  // on the target, and the false alarms (declared, not on the target) over the run.
  int operational_detection_frame = -1;
  double operational_range_m = 0, operational_tti_s = 0;
  int false_alarms = 0;
  double tracking_fraction = 0;                                         // tracked / in-view frames
  double mean_tdsnr_db = 0, mean_fdsnr_db = 0, mean_delta_dsnr_db = 0;  // over in-view frames
  // With further objects: declarations per aircraft (the intruder, id 1, first) and the
  // false alarms that fell on birds (counted in false_alarms too).
  struct ObjectDetections {
    int id = 0;
    int frames_in_view = 0, declared_frames = 0;
    int first_detection_frame = -1;  // the first frame declared on it
    double first_detection_range_m = 0;
  };
  std::vector<ObjectDetections> aircraft;
  int bird_false_alarms = 0;
  // What clutter costs: the false alarms not on birds, by the side of the visible horizon
  // the declared pixel looks at. Where every frame's horizon is known (a pipeline run),
  // above + below + bird_false_alarms == false_alarms.
  int false_alarms_above_horizon = 0, false_alarms_below_horizon = 0;
  // The time observed: frames / frame rate (0 when the scorer was given no frame rate).
  double observed_s = 0;
  // A count over the run as a rate per hour of observation (0 when nothing was observed).
  double PerHour(int count) const { return observed_s > 0 ? count * 3600.0 / observed_s : 0; }
};

// Accumulates one algorithm's frame scores over a run; O(W) memory.
class RunScorer {
 public:
  // frame_rate_hz > 0 gives RunSummary::observed_s (frames / frame_rate_hz).
  explicit RunScorer(const EvalConfig& config = {}, double frame_rate_hz = 0);
  void Add(const TruthSample& truth, const FrameScore& score);
  const RunSummary& summary() const { return summary_; }

 private:
  EvalConfig config_;
  double frame_rate_hz_ = 0;
  RunSummary summary_;
  DetectionWindow window_;
  int tracked_ = 0;
  RunSummary::ObjectDetections& Aircraft(int id);
  double sum_tdsnr_ = 0, sum_fdsnr_ = 0, sum_delta_ = 0;
};

// Time to impact needed at detection (FAA AC 90-48C).
inline constexpr double kRequiredTimeToImpact_s = 12.5;

// The paper's rule of thumb (eq. 14): tracking succeeds in jitter scenario x when
// ΔDSNR_x > 0.5 · ΔDSNR_0, ΔDSNR_0 being the low-jitter value.
inline bool RuleOfThumbPredictsSuccess(double delta_dsnr_x_db, double delta_dsnr_0_db) {
  return delta_dsnr_x_db > 0.5 * delta_dsnr_0_db;
}

}  // namespace daasim::eval
