#include "daasim/track/stats.h"

#include <algorithm>
#include <cmath>

#include "daasim/core/error.h"
#include "daasim/track/geometry.h"

namespace daasim::track {

void TrackErrorStats::Add(const Track& t, const TruthBearing& truth) {
  if (t.status == TrackStatus::kTentative) return;
  const double c = std::cos(truth.el_rad);
  const double db_az = WrapPi(t.az_rad - truth.az_rad) * c, db_el = t.el_rad - truth.el_rad;
  const double dr_az = (t.az_rate_rad_s - truth.az_rate_rad_s) * c;
  const double dr_el = t.el_rate_rad_s - truth.el_rate_rad_s;
  sum_b2_ += db_az * db_az + db_el * db_el;
  sum_r2_ += dr_az * dr_az + dr_el * dr_el;
  ++n_;
  if (ids_.insert(t.id).second) sum_confirm_ += t.t_confirmed_s - t.t_first_s;
}

double TrackErrorStats::rms_bearing_mrad() const {
  return n_ ? 1e3 * std::sqrt(sum_b2_ / (2.0 * n_)) : 0.0;
}
double TrackErrorStats::rms_rate_mrad_s() const {
  return n_ ? 1e3 * std::sqrt(sum_r2_ / (2.0 * n_)) : 0.0;
}
double TrackErrorStats::mean_time_to_confirm_s() const {
  return ids_.empty() ? 0.0 : sum_confirm_ / static_cast<double>(ids_.size());
}

FalseTrackCounter::FalseTrackCounter(double match_rad) : match_rad_(match_rad) {
  DAASIM_REQUIRE(std::isfinite(match_rad) && match_rad > 0, "FalseTrackCounter.match_rad",
                 match_rad, "must be finite and > 0");
}

void FalseTrackCounter::Add(double t_s, std::span<const Track> tracks,
                            std::span<const Eigen::Vector3d> truth_los_W) {
  if (!any_) t_first_ = t_s;
  any_ = true;
  t_last_ = t_s;
  for (const Track& t : tracks) {
    if (t.status == TrackStatus::kTentative || !seen_.insert(t.id).second) continue;
    const Eigen::Vector3d los = t.los_W();
    bool matched = false;
    for (const Eigen::Vector3d& truth : truth_los_W) {
      const double cosang = std::clamp(los.dot(truth.normalized()), -1.0, 1.0);
      if (std::acos(cosang) <= match_rad_) matched = true;
    }
    ++(matched ? true_ : false_);
  }
}

double FalseTrackCounter::duration_s() const { return any_ ? t_last_ - t_first_ : 0.0; }

double FalseTrackCounter::false_tracks_per_hour() const {
  return FalseTracksPerHour(false_, duration_s());
}

double FalseTracksPerHour(int count, double duration_s) {
  DAASIM_REQUIRE(std::isfinite(duration_s) && duration_s > 0, "FalseTracksPerHour", duration_s,
                 "duration must be finite and > 0 s");
  return count / (duration_s / 3600.0);
}

}  // namespace daasim::track
