#include "daasim/track/tracker.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "daasim/core/error.h"
#include "daasim/core/rng.h"
#include "daasim/core/units.h"
#include "daasim/track/geometry.h"
#include "daasim/track/stats.h"
#include "synth.h"

namespace daasim::track {
namespace {

using testing::NoisyLos;
using testing::SteadyStateP;

constexpr double kT = 1.0 / 15;  // the paper's camera rate

BearingMeasurement Meas(const Eigen::Vector3d& los, double sigma = 0) {
  BearingMeasurement m;
  m.los_W = los;
  m.sigma_rad = sigma;
  return m;
}

// A constant-rate target, σ = 1 mrad: the tracker's innovations give back σ, its mean
// NIS is the 2 a consistent filter has, and its reported rate covariance is the model's
// Riccati steady state, which also bounds the rate error.
TEST(Tracker, RecoversMeasurementSigmaAndRateOfAConstantRateTarget) {
  const double sigma = 1e-3, az0 = 0.3, el0 = 0.1, w_az = 0.02, w_el = -0.004;
  TrackerConfig cfg;
  Tracker tracker(cfg);
  Rng rng(2024);
  double sum_nu2 = 0, sum_pred = 0, sum_nis = 0, sum_el_rate_err2 = 0;
  int n = 0, missed = 0;
  const int frames = 3000, burn_in = 300;
  for (int k = 0; k < frames; ++k) {
    const double t = k * kT;
    const BearingMeasurement m[] = {
        Meas(NoisyLos(az0 + w_az * t, el0 + w_el * t, sigma, rng), sigma)};
    tracker.Update(t, m);
    // 0.27 % of the measurements fall outside the gate: they spawn a tentative track that
    // dies, and track 1 coasts over that frame.
    const Track* found = tracker.Find(1);
    ASSERT_NE(found, nullptr) << "frame " << k;
    const Track& tr = *found;
    if (!tr.updated) ++missed;
    if (k < burn_in || !tr.updated) continue;
    sum_nu2 += tr.innovation.squaredNorm();
    sum_pred += (tr.innovation_cov - tr.measurement_cov).trace();
    sum_nis += tr.nis;
    sum_el_rate_err2 += std::pow(tr.el_rate_rad_s - w_el, 2);
    ++n;
  }
  // E[ν νᵀ] = H P⁻ Hᵀ + R, so σ² = (Σ|ν|² − Σ tr(H P⁻ Hᵀ)) / 2n.
  const double sigma_hat = std::sqrt((sum_nu2 - sum_pred) / (2.0 * n));
  EXPECT_NEAR(sigma_hat / sigma, 1.0, 0.10);
  EXPECT_NEAR(sum_nis / n, 2.0, 0.2);
  EXPECT_LE(missed, 30);  // ≈ 8 expected

  const Track& tr = *tracker.Find(1);
  EXPECT_EQ(tr.id, 1);
  EXPECT_EQ(tr.status, TrackStatus::kConfirmed);
  const Eigen::Matrix2d P_ss = SteadyStateP(cfg.accel_psd_rad2_s3, kT, sigma);
  // The elevation axis is exactly the scalar model; its reported variance must be its.
  EXPECT_NEAR(tr.P(3, 3) / P_ss(1, 1), 1.0, 0.01);
  const double rate_sigma = std::sqrt(P_ss(1, 1));
  // The target has no acceleration, so its actual rate error is the steady filter's
  // response to measurement noise alone. Errors are correlated over the filter's memory,
  // so the RMS over 2700 frames is known to ≈ 20 %; each final error lies within 4σ of P.
  const double rate_rms_expected =
      std::sqrt(testing::ConstantRateErrorP(cfg.accel_psd_rad2_s3, kT, sigma)(1, 1));
  EXPECT_NEAR(std::sqrt(sum_el_rate_err2 / n) / rate_rms_expected, 1.0, 0.25);
  EXPECT_LE(std::abs(tr.el_rate_rad_s - w_el), 4 * rate_sigma);
  EXPECT_LE(std::abs(tr.az_rate_rad_s - w_az) * std::cos(tr.el_rad), 4 * rate_sigma);
  EXPECT_LT(rate_sigma, 2e-3);  // the defaults give rates to ≈ 1 mrad/s at σ 1 mrad
}

// A target whose azimuth crosses ±pi (due south, moving west to east through south): one
// track throughout, its azimuth error never jumps and its rate stays the target's.
TEST(Tracker, AzimuthWrapAroundGivesNoJump) {
  const double sigma = 1e-3, w_az = 0.05;
  Tracker tracker;
  Rng rng(5);
  double worst = 0;
  for (int k = 0; k < 300; ++k) {
    const double t = k * kT;
    const double az = WrapPi(kPi - 0.5 + w_az * t);  // crosses pi at t = 10 s
    const BearingMeasurement m[] = {Meas(NoisyLos(az, 0.05, sigma, rng), sigma)};
    tracker.Update(t, m);
    ASSERT_NE(tracker.Find(1), nullptr) << "frame " << k;
    const Track& tr = *tracker.Find(1);
    EXPECT_GT(tr.az_rad, -kPi);
    EXPECT_LE(tr.az_rad, kPi);
    if (k > 60) {
      worst = std::max(worst, std::abs(WrapPi(tr.az_rad - az)));
      EXPECT_NEAR(tr.az_rate_rad_s, w_az, 0.01) << "frame " << k;
    }
  }
  EXPECT_LT(worst, 5 * sigma);
  EXPECT_EQ(tracker.tracks_confirmed(), 1);
}

// Feeds a noise-free fixed bearing on the frames where `hit` is true.
std::vector<int> RunPattern(Tracker& tracker, const std::vector<bool>& hit, double dt,
                            std::vector<TrackStatus>* status = nullptr) {
  std::vector<int> sizes;
  for (size_t k = 0; k < hit.size(); ++k) {
    std::vector<BearingMeasurement> m;
    if (hit[k]) m.push_back(Meas(AzElToLos_W({0.2, 0.05})));
    tracker.Update(k * dt, m);
    sizes.push_back(static_cast<int>(tracker.tracks().size()));
    if (status && !tracker.tracks().empty()) status->push_back(tracker.tracks()[0].status);
  }
  return sizes;
}

TEST(Tracker, ConfirmsAtTheMthHitWithinN) {
  // 4 of 6: hits on frames 0, 1, 3, 5 — the 4th hit (frame 5) is within the first 6 frames.
  Tracker tracker;
  std::vector<TrackStatus> st;
  RunPattern(tracker, {true, true, false, true, false, true}, 0.1, &st);
  ASSERT_EQ(st.size(), 6u);
  for (int k = 0; k < 5; ++k) EXPECT_EQ(st[k], TrackStatus::kTentative) << k;
  EXPECT_EQ(st[5], TrackStatus::kConfirmed);
  ASSERT_EQ(tracker.tracks().size(), 1u);
  EXPECT_DOUBLE_EQ(tracker.tracks()[0].t_confirmed_s, 0.5);
  EXPECT_DOUBLE_EQ(tracker.tracks()[0].t_first_s, 0.0);
  EXPECT_EQ(tracker.tracks()[0].hits, 4);
  EXPECT_EQ(tracker.tracks_confirmed(), 1);

  // Four in a row: confirmed on the 4th frame.
  Tracker fast;
  std::vector<TrackStatus> st2;
  RunPattern(fast, {true, true, true, true}, 0.1, &st2);
  EXPECT_EQ(st2[2], TrackStatus::kTentative);
  EXPECT_EQ(st2[3], TrackStatus::kConfirmed);
  EXPECT_DOUBLE_EQ(fast.tracks()[0].t_confirmed_s, 3 * 0.1);
}

TEST(Tracker, DeletesATentativeTrackThatCannotReachMofN) {
  // Hits on 0, 2, 4: by frame 5 three of the six frames missed (> N − M = 2): deleted
  // then, never confirmed; frame 6's hit starts a new track with the next id.
  Tracker tracker;
  const std::vector<int> sizes =
      RunPattern(tracker, {true, false, true, false, true, false, true}, 0.1);
  EXPECT_EQ(sizes, (std::vector<int>{1, 1, 1, 1, 1, 0, 1}));
  EXPECT_EQ(tracker.tracks_confirmed(), 0);
  ASSERT_EQ(tracker.tracks().size(), 1u);
  EXPECT_EQ(tracker.tracks()[0].id, 2);
}

TEST(Tracker, CoastsThenDeletesAfterMaxCoast) {
  TrackerConfig cfg;
  cfg.max_coast_s = 0.55;
  Tracker tracker(cfg);
  std::vector<bool> hit(6, true);
  hit.resize(20, false);
  std::vector<TrackStatus> st;
  const std::vector<int> sizes = RunPattern(tracker, hit, 0.1, &st);
  // Last update at t = 0.5; coasting while t − 0.5 <= 0.55, i.e. through t = 1.0 (frame 10).
  for (int k = 3; k <= 5; ++k) EXPECT_EQ(st[k], TrackStatus::kConfirmed) << k;
  for (int k = 6; k <= 10; ++k) {
    EXPECT_EQ(sizes[k], 1) << k;
    EXPECT_EQ(st[k], TrackStatus::kCoasting) << k;
  }
  EXPECT_EQ(sizes[11], 0);
  // While coasting, the covariance grows.
  EXPECT_EQ(tracker.tracks_created(), 1);
}

TEST(Tracker, CoastingTrackResumesOnAHitAndItsCovarianceGrowsMeanwhile) {
  Tracker tracker;
  std::vector<bool> hit(8, true);
  hit.insert(hit.end(), {false, false, false, true});
  std::vector<double> var;
  std::vector<TrackStatus> st;
  for (size_t k = 0; k < hit.size(); ++k) {
    std::vector<BearingMeasurement> m;
    if (hit[k]) m.push_back(Meas(AzElToLos_W({0.2, 0.05})));
    tracker.Update(k * kT, m);
    var.push_back(tracker.tracks()[0].P(0, 0));
    st.push_back(tracker.tracks()[0].status);
  }
  EXPECT_GT(var[9], var[8]);
  EXPECT_GT(var[10], var[9]);
  EXPECT_EQ(st[10], TrackStatus::kCoasting);
  EXPECT_EQ(st[11], TrackStatus::kConfirmed);
  EXPECT_EQ(tracker.tracks()[0].misses, 0);
  EXPECT_EQ(tracker.tracks()[0].hits, 9);
}

// Two detectors declaring the same target (HMM and Viterbi, a pixel apart), plus a
// second target far away: two tracks, the duplicate absorbed each frame.
TEST(Tracker, MergesTwoDetectorsDeclarationsOfOneTarget) {
  Tracker tracker;
  Rng rng(3);
  const double sigma = 9.4e-4;
  for (int k = 0; k < 30; ++k) {
    const double t = k * kT;
    const std::vector<BearingMeasurement> m = {
        Meas(NoisyLos(0.1 + 0.01 * t, 0.02, sigma, rng)),
        Meas(NoisyLos(0.1 + 0.01 * t + sigma, 0.02, sigma, rng)),
        Meas(NoisyLos(-0.4, 0.1, sigma, rng))};
    tracker.Update(t, m);
  }
  EXPECT_EQ(tracker.tracks().size(), 2u);
  EXPECT_EQ(tracker.tracks_created(), 2);
  EXPECT_EQ(tracker.measurements_absorbed(), 30);
  for (const Track& tr : tracker.tracks()) EXPECT_EQ(tr.status, TrackStatus::kConfirmed);
  EXPECT_LT(tracker.tracks()[0].id, tracker.tracks()[1].id);
}

// Clutter: Poisson(λ) uniform bearings per frame over the paper's field of view
// (51.4° × 39.5°), one hour at 15 Hz. With 4 of 6 and the default gate, confirmed false
// tracks are rare; 2 of 3 (a looser rule) gives many more — the count depends on the rule.
double ClutterFalseTracksPerHour(const TrackerConfig& cfg, double lambda, uint64_t seed) {
  Tracker tracker(cfg);
  Rng rng(seed);
  FalseTrackCounter counter(0.01);
  const int frames = 15 * 3600;
  const double half_az = DegToRad(51.4) / 2, half_el = DegToRad(39.5) / 2;
  std::vector<BearingMeasurement> m;
  for (int k = 0; k < frames; ++k) {
    m.clear();
    const int count = rng.Poisson(lambda);
    for (int i = 0; i < count; ++i) {
      m.push_back(
          Meas(AzElToLos_W({rng.Uniform(-half_az, half_az), rng.Uniform(-half_el, half_el)})));
    }
    tracker.Update(k * kT, m);
    counter.Add(k * kT, tracker.tracks(), {});
  }
  EXPECT_EQ(counter.false_tracks(), tracker.tracks_confirmed());
  EXPECT_EQ(counter.true_tracks(), 0);
  return counter.false_tracks_per_hour();
}

TEST(Tracker, ClutterGivesFewFalseConfirmedTracks) {
  const double strict = ClutterFalseTracksPerHour(TrackerConfig{}, 5.0, 77);
  TrackerConfig loose;
  loose.confirm_m = 2;
  loose.confirm_n = 3;
  const double lax = ClutterFalseTracksPerHour(loose, 5.0, 77);
  RecordProperty("false_tracks_per_hour_4of6", std::to_string(strict));
  RecordProperty("false_tracks_per_hour_2of3", std::to_string(lax));
  EXPECT_LE(strict, 5.0);
  EXPECT_GT(lax, 10 * std::max(strict, 1.0));
}

TEST(Tracker, SpawnsNoMoreThanMaxTracks) {
  TrackerConfig cfg;
  cfg.max_tracks = 3;
  Tracker tracker(cfg);
  std::vector<BearingMeasurement> m;
  for (int i = 0; i < 6; ++i) m.push_back(Meas(AzElToLos_W({0.1 * i, 0})));
  tracker.Update(0, m);
  EXPECT_EQ(tracker.tracks().size(), 3u);
}

TEST(Tracker, RejectsBadInput) {
  Tracker tracker;
  tracker.Update(1.0, {});
  EXPECT_THROW(tracker.Update(1.0, {}), Error);  // time must increase
  EXPECT_THROW(tracker.Update(kNaN, {}), Error);
  const BearingMeasurement zero[] = {Meas(Eigen::Vector3d::Zero())};
  EXPECT_THROW(tracker.Update(2.0, zero), Error);
  BearingMeasurement bad_size = Meas(Eigen::Vector3d::UnitY());
  bad_size.angular_size_rad = -1;
  EXPECT_THROW(tracker.Update(3.0, std::span(&bad_size, 1)), Error);
}

TEST(TrackerConfig, ValidateNamesTheField) {
  auto where_of = [](TrackerConfig c) -> std::string {
    try {
      c.Validate();
    } catch (const Error& e) {
      return e.where();
    }
    return "";
  };
  TrackerConfig c;
  EXPECT_EQ(where_of(c), "");
  c.confirm_m = 7;
  EXPECT_EQ(where_of(c), "TrackerConfig.confirm_m");
  c = {};
  c.sigma_rad = 0;
  EXPECT_EQ(where_of(c), "TrackerConfig.sigma_rad");
  c = {};
  c.gate_chi2 = kNaN;
  EXPECT_EQ(where_of(c), "TrackerConfig.gate_chi2");
  c = {};
  c.max_coast_s = -1;
  EXPECT_EQ(where_of(c), "TrackerConfig.max_coast_s");
  c = {};
  c.accel_psd_rad2_s3 = -1e-6;
  EXPECT_EQ(where_of(c), "TrackerConfig.accel_psd_rad2_s3");
  c = {};
  c.size.init_inv_tau_sigma = 0;
  EXPECT_EQ(where_of(c), "TrackerConfig.size.init_inv_tau_sigma");
  c = {};
  c.max_tracks = 0;
  EXPECT_THROW(Tracker{c}, Error);
  EXPECT_EQ(ToString(TrackStatus::kCoasting), "coasting");
}

}  // namespace
}  // namespace daasim::track
