#include "daasim/track/threat.h"

#include <gtest/gtest.h>

#include <cmath>

#include "daasim/core/error.h"

namespace daasim::track {
namespace {

// A confirmed track on a collision course (zero LOS rate, rates known to 0.5 mrad/s),
// resolved at 3.5 mrad, with τ = tau_s (a negative value: not growing).
Track Threat(double tau_s, double theta_rad = 3.5e-3) {
  Track t;
  t.status = TrackStatus::kConfirmed;
  t.el_rad = 0.05;
  t.P = Eigen::Matrix4d::Identity() * 1e-6;
  t.P(2, 2) = t.P(3, 3) = 0.25e-6;
  t.size.initialised = true;
  t.size.log_theta = std::log(theta_rad);
  t.size.inv_tau_per_s = 1.0 / tau_s;
  return t;
}

TEST(AssessThreat, AlertLevelsFollowTau) {
  const ThreatConfig cfg;
  EXPECT_EQ(AssessThreat(Threat(20), cfg).level, AlertLevel::kWarning);
  EXPECT_EQ(AssessThreat(Threat(cfg.tau_warning_s), cfg).level, AlertLevel::kWarning);
  EXPECT_EQ(AssessThreat(Threat(45), cfg).level, AlertLevel::kCorrective);
  EXPECT_EQ(AssessThreat(Threat(100), cfg).level, AlertLevel::kAdvisory);
  EXPECT_EQ(AssessThreat(Threat(-30), cfg).level, AlertLevel::kAdvisory);  // receding
  const ThreatAssessment a = AssessThreat(Threat(20), cfg);
  EXPECT_TRUE(a.collision_course);
  ASSERT_TRUE(a.tau_s);
  EXPECT_NEAR(*a.tau_s, 20, 1e-9);
  EXPECT_FALSE(AssessThreat(Threat(-30), cfg).tau_s);
}

TEST(AssessThreat, UnresolvedTargetIsCorrectiveOnlyWhenConfigured) {
  ThreatConfig cfg;
  const Track small = Threat(10, 1e-3);  // 1 mrad < 2.8 mrad: τ not used
  ThreatAssessment a = AssessThreat(small, cfg);
  EXPECT_FALSE(a.tau_s);
  EXPECT_EQ(a.level, AlertLevel::kCorrective);
  cfg.corrective_when_unresolved = false;
  EXPECT_EQ(AssessThreat(small, cfg).level, AlertLevel::kAdvisory);
  Track no_size = Threat(10);
  no_size.size = {};
  EXPECT_EQ(AssessThreat(no_size, cfg).level, AlertLevel::kAdvisory);
}

TEST(AssessThreat, LosRateDecidesCollisionCourseWithItsUncertainty) {
  const ThreatConfig cfg;  // 5 mrad/s, k = 2
  Track t = Threat(20);
  t.el_rate_rad_s = 0.02;  // 20 mrad/s, σ 0.5 mrad/s: clearly crossing
  ThreatAssessment a = AssessThreat(t, cfg);
  EXPECT_NEAR(a.los_rate_rad_s, 0.02, 1e-12);
  EXPECT_NEAR(a.los_rate_sigma_rad_s, 5e-4, 1e-9);
  EXPECT_FALSE(a.collision_course);
  EXPECT_EQ(a.level, AlertLevel::kAdvisory);
  // The same rate known only to 10 mrad/s cannot be told from zero: collision course.
  t.P(3, 3) = 1e-4;
  EXPECT_TRUE(AssessThreat(t, cfg).collision_course);
  EXPECT_EQ(AssessThreat(t, cfg).level, AlertLevel::kWarning);
  // Azimuth rate counts at cos(el): 0.1 rad/s at el 1.4 rad is ≈ 17 mrad/s.
  Track high = Threat(20);
  high.el_rad = 1.4;
  high.az_rate_rad_s = 0.1;
  EXPECT_NEAR(AssessThreat(high, cfg).los_rate_rad_s, 0.1 * std::cos(1.4), 1e-12);
}

TEST(AssessThreat, OnlyConfirmedTracksAlert) {
  ThreatConfig cfg;
  Track t = Threat(20);
  t.status = TrackStatus::kTentative;
  EXPECT_EQ(AssessThreat(t, cfg).level, AlertLevel::kNone);
  t.status = TrackStatus::kCoasting;
  EXPECT_EQ(AssessThreat(t, cfg).level, AlertLevel::kWarning);
  cfg.alert_while_coasting = false;
  EXPECT_EQ(AssessThreat(t, cfg).level, AlertLevel::kNone);
}

TEST(AlertLevel, NamesAsText) {
  EXPECT_EQ(ToString(AlertLevel::kNone), "none");
  EXPECT_EQ(ToString(AlertLevel::kAdvisory), "advisory");
  EXPECT_EQ(ToString(AlertLevel::kCorrective), "corrective");
  EXPECT_EQ(ToString(AlertLevel::kWarning), "warning");
}

TEST(ThreatConfig, ValidateRejectsBadValues) {
  ThreatConfig c;
  EXPECT_NO_THROW(c.Validate());
  c.tau_warning_s = 70;  // above the corrective threshold
  EXPECT_THROW(c.Validate(), Error);
  c = {};
  c.max_los_rate_rad_s = 0;
  EXPECT_THROW(c.Validate(), Error);
  c = {};
  c.rate_sigma_k = -1;
  try {
    c.Validate("threat");
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.where(), "threat.rate_sigma_k");
  }
}

}  // namespace
}  // namespace daasim::track
