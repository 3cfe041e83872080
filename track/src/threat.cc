#include "daasim/track/threat.h"

#include "validate.h"

namespace daasim::track {

void ThreatConfig::Validate(std::string_view where) const {
  using internal::RequirePositive;
  using internal::RequireRange;
  RequirePositive(where, "max_los_rate_rad_s", max_los_rate_rad_s, 10.0);
  RequireRange(where, "rate_sigma_k", rate_sigma_k, 0.0, 10.0);
  RequirePositive(where, "min_resolved_size_rad", min_resolved_size_rad, 1.0);
  RequirePositive(where, "tau_corrective_s", tau_corrective_s, 3600.0);
  RequirePositive(where, "tau_warning_s", tau_warning_s, tau_corrective_s);
}

std::string_view ToString(AlertLevel level) {
  switch (level) {
    case AlertLevel::kNone:
      return "none";
    case AlertLevel::kAdvisory:
      return "advisory";
    case AlertLevel::kCorrective:
      return "corrective";
    case AlertLevel::kWarning:
      return "warning";
  }
  return "?";
}

ThreatAssessment AssessThreat(const Track& track, const ThreatConfig& config) {
  ThreatAssessment a;
  a.los_rate_rad_s = track.los_rate_rad_s();
  a.los_rate_sigma_rad_s = track.los_rate_sigma_rad_s();
  // Not excluded at k·σ from a near-zero rate: the conservative reading of collision course.
  a.collision_course =
      a.los_rate_rad_s - config.rate_sigma_k * a.los_rate_sigma_rad_s <= config.max_los_rate_rad_s;
  const SizeFilter& size = track.size;
  const bool resolved = size.initialised && size.theta_rad() >= config.min_resolved_size_rad;
  if (resolved && size.theta_rate_rad_s() > 0) a.tau_s = size.tau_s();
  const bool alerting = track.status == TrackStatus::kConfirmed ||
                        (track.status == TrackStatus::kCoasting && config.alert_while_coasting);
  if (!alerting) return a;
  a.level = AlertLevel::kAdvisory;
  if (!a.collision_course) return a;
  if (a.tau_s) {
    if (*a.tau_s <= config.tau_warning_s) {
      a.level = AlertLevel::kWarning;
    } else if (*a.tau_s <= config.tau_corrective_s) {
      a.level = AlertLevel::kCorrective;
    }
  } else if (!resolved && config.corrective_when_unresolved) {
    a.level = AlertLevel::kCorrective;
  }
  return a;
}

}  // namespace daasim::track
