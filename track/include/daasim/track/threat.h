#pragma once
// Threat assessment without range: collision course from a near-zero line-of-sight rate,
// time to collision τ = θ/θ̇ from the growth of the angular size. docs/track.md gives
// the logic and the reasons for each default.

#include <optional>
#include <string_view>

#include "daasim/track/tracker.h"

namespace daasim::track {

struct ThreatConfig {
  // Collision course when |LOS rate| − rate_sigma_k · σ <= max_los_rate_rad_s.
  double max_los_rate_rad_s = 0.005;
  double rate_sigma_k = 2.0;
  // τ is used only once θ >= this (rad): 3 px of the paper's 0.94 mrad pixels.
  double min_resolved_size_rad = 2.8e-3;
  // τ thresholds (time to collision, s): DO-365B's 55 s / 25 s before loss of well clear,
  // plus the ≈ 7 s from LoWC (2200 ft) to collision at 100 m/s closing.
  double tau_corrective_s = 62;
  double tau_warning_s = 32;
  // A confirmed collision-course track with unknown τ (unresolved) is corrective: at the
  // paper's detection ranges (0.4–0.9 km, 8–10 s to impact) an unresolved find is close.
  bool corrective_when_unresolved = true;
  // A coasting track (confirmed, missed lately) keeps alerting rather than flickering.
  bool alert_while_coasting = true;

  void Validate(std::string_view where = "ThreatConfig") const;
};

enum class AlertLevel { kNone, kAdvisory, kCorrective, kWarning };
// "none", "advisory", "corrective", "warning".
std::string_view ToString(AlertLevel level);

struct ThreatAssessment {
  bool collision_course = false;
  double los_rate_rad_s = 0;        // |LOS rate| in the world frame
  double los_rate_sigma_rad_s = 0;  // its 1σ
  std::optional<double> tau_s;      // when resolved and growing
  AlertLevel level = AlertLevel::kNone;
};

ThreatAssessment AssessThreat(const Track& track, const ThreatConfig& config);

}  // namespace daasim::track
