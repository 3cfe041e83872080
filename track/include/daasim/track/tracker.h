#pragma once
// Tracker: bearings-only tracks from each frame's declared positions (HMM, Viterbi or
// both), in world azimuth/elevation. One EKF per track with state [az, el, az_rate,
// el_rate] (constant-rate model, white angular acceleration), greedy global-nearest-
// neighbour association inside a chi-square gate, tentative tracks from unassociated
// measurements, M-of-N confirmation, coasting and deletion. docs/track.md gives the
// equations and the defaults' reasons.

#include <Eigen/Core>
#include <cstdint>
#include <limits>
#include <optional>
#include <span>
#include <string_view>
#include <vector>

#include "daasim/track/size_filter.h"

namespace daasim::track {

// One declaration turned into a bearing. The same declaration type from every detector.
struct BearingMeasurement {
  double t_s = 0;                                    // the frame's time
  Eigen::Vector3d los_W = Eigen::Vector3d::UnitY();  // line of sight, ENU (normalised here)
  double sigma_rad = 0;                              // 1σ per axis; <= 0: TrackerConfig::sigma_rad
  std::optional<double> angular_size_rad;            // θ where the target is resolved
  double statistic = 0;                              // the detector's statistic (higher: stronger)
};

struct TrackerConfig {
  // PSD of the white angular acceleration, rad²/s³, per axis on the unit sphere.
  double accel_psd_rad2_s3 = 1e-5;
  // Measurement σ (rad, per axis) for measurements that give none: the paper's pixel
  // (0.94 mrad) — a declaration is a pixel position.
  double sigma_rad = 9.4e-4;
  // σ of the rates of a new track, rad/s: LOS rates up to ≈ 0.1 rad/s pass the second gate.
  double init_rate_sigma_rad_s = 0.05;
  // Gate on the innovation's squared Mahalanobis distance (2 dof): 11.83 = P 0.9973.
  double gate_chi2 = 11.83;
  // M-of-N over the last N frames (Update calls): confirmed at the M-th hit within N,
  // a tentative track deleted when more than N − M of its last N frames missed.
  int confirm_m = 4;
  int confirm_n = 6;
  // A track not updated for longer than this is deleted.
  double max_coast_s = 1.0;
  // At most this many live tracks; further unassociated measurements spawn none.
  int max_tracks = 32;
  SizeFilterConfig size;

  void Validate(std::string_view where = "TrackerConfig") const;
};

enum class TrackStatus { kTentative, kConfirmed, kCoasting };
std::string_view ToString(TrackStatus s);

inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

struct Track {
  int id = 0;
  TrackStatus status = TrackStatus::kTentative;
  double t_first_s = 0;         // first measurement
  double t_confirmed_s = kNaN;  // NaN before confirmation
  double t_last_update_s = 0;   // last associated measurement
  double t_s = 0;               // time of the state below (the last Update's t_s)
  double az_rad = 0, el_rad = 0, az_rate_rad_s = 0, el_rate_rad_s = 0;
  Eigen::Matrix4d P = Eigen::Matrix4d::Zero();  // covariance of [az, el, az_rate, el_rate]
  int hits = 0;                                 // associated measurements, all told
  int misses = 0;                               // consecutive frames without one
  int frames = 0;                               // Update calls seen (the first included)
  uint32_t history = 0;                         // bit i: a hit i frames ago
  SizeFilter size;
  // The last update's innovation in the tangent plane (rad: [Δaz·cos el, Δel]), its
  // covariance S and the measurement's R (same axes), and ν^T S⁻¹ ν. Valid when updated.
  bool updated = false;  // associated in the last Update
  Eigen::Vector2d innovation = Eigen::Vector2d::Zero();
  Eigen::Matrix2d innovation_cov = Eigen::Matrix2d::Zero();
  Eigen::Matrix2d measurement_cov = Eigen::Matrix2d::Zero();
  double nis = 0;

  Eigen::Vector3d los_W() const;
  // |LOS rate| in the world frame, sqrt((az_rate·cos el)² + el_rate²), and its 1σ from P
  // (along the rate's direction; the larger principal σ when the rate is ≈ 0).
  double los_rate_rad_s() const;
  double los_rate_sigma_rad_s() const;
};

class Tracker {
 public:
  explicit Tracker(const TrackerConfig& config = {});

  // One frame, possibly with no measurements. t_s must increase from call to call;
  // measurements' own t_s are not used (they are the frame's). Bad input (non-finite
  // time or direction, zero direction, non-finite σ or size) throws daasim::Error.
  void Update(double t_s, std::span<const BearingMeasurement> measurements);

  // Live tracks in increasing id order.
  std::span<const Track> tracks() const { return tracks_; }
  const Track* Find(int id) const;
  // Counts over the tracker's life.
  int tracks_created() const { return next_id_ - 1; }
  int tracks_confirmed() const { return confirmed_total_; }
  // Measurements that fell inside a gate of a track updated by another one this frame
  // (e.g. the second detector's declaration of the same target): absorbed, not spawned.
  int measurements_absorbed() const { return absorbed_total_; }
  const TrackerConfig& config() const { return config_; }

 private:
  void Predict(Track& tr, double dt) const;
  void Correct(Track& tr, const Eigen::Vector2d& z, double sigma) const;
  Track Spawn(double t_s, const BearingMeasurement& m, double sigma);

  TrackerConfig config_;
  std::vector<Track> tracks_;
  std::optional<double> t_prev_;
  int next_id_ = 1;
  int confirmed_total_ = 0;
  int absorbed_total_ = 0;
};

}  // namespace daasim::track
