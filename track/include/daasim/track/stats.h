#pragma once
// Track quality against truth, in the figures RTCA SC-228's parametric EO/IR model uses
// (bearing σ 1 mrad, rate σ 1.4 mrad/s), and false tracks per hour.

#include <Eigen/Core>
#include <set>
#include <span>

#include "daasim/track/tracker.h"

namespace daasim::track {

struct TruthBearing {
  double az_rad = 0, el_rad = 0, az_rate_rad_s = 0, el_rate_rad_s = 0;
};

// Errors of one target's confirmed (and coasting) track, per frame. Bearing and rate
// errors are per axis in the tangent plane ([Δaz·cos el, Δel], [Δaz_rate·cos el, Δel_rate]),
// pooled over both axes: comparable to a per-axis σ.
class TrackErrorStats {
 public:
  // Tentative tracks are ignored. The first sample of each track id records its time
  // from first measurement to confirmation.
  void Add(const Track& track, const TruthBearing& truth);

  int samples() const { return n_; }
  double rms_bearing_mrad() const;
  double rms_rate_mrad_s() const;
  // Mean time from a track's first measurement to its confirmation, s (0 if no track).
  double mean_time_to_confirm_s() const;
  int tracks() const { return static_cast<int>(ids_.size()); }

 private:
  int n_ = 0;
  double sum_b2_ = 0, sum_r2_ = 0, sum_confirm_ = 0;
  std::set<int> ids_;
};

// Counts newly confirmed tracks as true (within match_rad of a true line of sight at
// confirmation) or false, over the time the frames span.
class FalseTrackCounter {
 public:
  explicit FalseTrackCounter(double match_rad);
  // Once per frame, after Tracker::Update.
  void Add(double t_s, std::span<const Track> tracks, std::span<const Eigen::Vector3d> truth_los_W);

  int false_tracks() const { return false_; }
  int true_tracks() const { return true_; }
  double duration_s() const;
  double false_tracks_per_hour() const;

 private:
  double match_rad_;
  int false_ = 0, true_ = 0;
  double t_first_ = 0, t_last_ = 0;
  bool any_ = false;
  std::set<int> seen_;
};

// count / (duration_s / 3600); duration_s must be > 0.
double FalseTracksPerHour(int count, double duration_s);

}  // namespace daasim::track
