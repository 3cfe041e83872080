#include "daasim/track/stats.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "daasim/core/error.h"
#include "daasim/core/rng.h"
#include "synth.h"

namespace daasim::track {
namespace {

constexpr double kT = 1.0 / 15;

TEST(TrackErrorStats, PoolsPerAxisErrorsOfConfirmedTracks) {
  TrackErrorStats s;
  Track t;
  t.id = 3;
  t.status = TrackStatus::kConfirmed;
  t.t_first_s = 1.0;
  t.t_confirmed_s = 1.4;
  t.az_rad = 0.5 + 2e-3;  // at el 60°, 2 mrad of azimuth is 1 mrad of bearing
  t.el_rad = std::acos(0.5) + 1e-3;
  t.az_rate_rad_s = 4e-3;
  t.el_rate_rad_s = 2e-3;
  const TruthBearing truth{0.5, std::acos(0.5), 0, 0};
  s.Add(t, truth);
  s.Add(t, truth);
  Track tentative = t;
  tentative.id = 4;
  tentative.status = TrackStatus::kTentative;
  s.Add(tentative, truth);
  EXPECT_EQ(s.samples(), 2);
  EXPECT_EQ(s.tracks(), 1);
  EXPECT_NEAR(s.rms_bearing_mrad(), 1.0, 1e-9);
  EXPECT_NEAR(s.rms_rate_mrad_s(), 2.0, 1e-9);
  EXPECT_NEAR(s.mean_time_to_confirm_s(), 0.4, 1e-12);
}

// The figures the lead compares with SC-228's parametric model (1 mrad, 1.4 mrad/s):
// a crossing target seen at σ = 1 mrad, Pd 0.9, through the default tracker. The RMS
// errors must be those of the steady-state filter's response to measurement noise.
TEST(TrackErrorStats, ReportsBearingAndRateSigmaOfATrackedTarget) {
  const double sigma = 1e-3, w_az = 0.01, w_el = 0.002;
  TrackerConfig cfg;
  Tracker tracker(cfg);
  TrackErrorStats stats;
  FalseTrackCounter counter(5e-3);
  Rng rng(8);
  for (int k = 0; k < 4500; ++k) {
    const double t = k * kT, az = -0.2 + w_az * t, el = 0.02 + w_el * t;
    std::vector<BearingMeasurement> m;
    if (rng.Uniform() < 0.9) {
      BearingMeasurement b;
      b.los_W = testing::NoisyLos(az, el, sigma, rng);
      b.sigma_rad = sigma;
      m.push_back(b);
    }
    tracker.Update(t, m);
    const Eigen::Vector3d truth_los = AzElToLos_W({az, el});
    counter.Add(t, tracker.tracks(), std::span(&truth_los, 1));
    for (const Track& tr : tracker.tracks()) stats.Add(tr, {az, el, w_az, w_el});
  }
  const Eigen::Matrix2d P = testing::ConstantRateErrorP(cfg.accel_psd_rad2_s3, kT, sigma);
  RecordProperty("rms_bearing_mrad", std::to_string(stats.rms_bearing_mrad()));
  RecordProperty("rms_rate_mrad_s", std::to_string(stats.rms_rate_mrad_s()));
  RecordProperty("time_to_confirm_s", std::to_string(stats.mean_time_to_confirm_s()));
  EXPECT_EQ(stats.tracks(), 1);
  EXPECT_GT(stats.samples(), 4400);
  // Pd 0.9 loses a little over the Pd 1 figure: within 25 %.
  EXPECT_NEAR(stats.rms_bearing_mrad() / (1e3 * std::sqrt(P(0, 0))), 1.0, 0.25);
  EXPECT_NEAR(stats.rms_rate_mrad_s() / (1e3 * std::sqrt(P(1, 1))), 1.0, 0.25);
  EXPECT_LT(stats.rms_bearing_mrad(), 1.0);  // filtering beats one measurement
  // Four hits within six frames at Pd 0.9: 3 to 5 frame intervals.
  EXPECT_GE(stats.mean_time_to_confirm_s(), 3 * kT - 1e-9);
  EXPECT_LE(stats.mean_time_to_confirm_s(), 5 * kT + 1e-9);
  EXPECT_EQ(counter.true_tracks(), 1);
  EXPECT_EQ(counter.false_tracks(), 0);
  EXPECT_NEAR(counter.duration_s(), 4499 * kT, 1e-9);
}

TEST(FalseTracksPerHour, ScalesToAnHour) {
  EXPECT_DOUBLE_EQ(FalseTracksPerHour(3, 1800), 6.0);
  EXPECT_DOUBLE_EQ(FalseTracksPerHour(0, 10), 0.0);
  EXPECT_THROW(FalseTracksPerHour(1, 0), Error);
  EXPECT_THROW(FalseTrackCounter(0), Error);
}

}  // namespace
}  // namespace daasim::track
