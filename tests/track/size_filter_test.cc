#include "daasim/track/size_filter.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "daasim/core/error.h"
#include "daasim/core/rng.h"
#include "daasim/track/geometry.h"
#include "daasim/track/tracker.h"

namespace daasim::track {
namespace {

constexpr double kT = 1.0 / 15;
constexpr double kPixelRad = 1.0 / 1064;  // the paper's camera
constexpr double kSpan_m = 2.1;           // the Boomerang's span

// Noise-free constant closing: the exact prediction makes τ exact once s is observed.
TEST(SizeFilter, NoiseFreeClosingGivesExactTau) {
  SizeFilterConfig cfg;
  SizeFilter f;
  const double v = 50, r0 = 1500;
  for (int k = 0; k < 150; ++k) {
    const double t = k * kT, range = r0 - v * t;
    if (k == 0) {
      f.Init(t, kSpan_m / range, cfg);
    } else {
      f.Predict(kT, cfg);
      f.Update(t, kSpan_m / range, cfg);
    }
  }
  const double tau_true = (r0 - v * 149 * kT) / v;
  ASSERT_TRUE(f.tau_s());
  EXPECT_NEAR(*f.tau_s() / tau_true, 1.0, 0.01);
  EXPECT_NEAR(f.theta_rad(), kSpan_m / (r0 - v * 149 * kT), 1e-3 * f.theta_rad());
  EXPECT_NEAR(f.theta_rate_rad_s(), f.theta_rad() / *f.tau_s(), 1e-12);
}

TEST(SizeFilter, ConstantSizeHasNoTau) {
  SizeFilterConfig cfg;
  SizeFilter f;
  Rng rng(1);
  f.Init(0, 3e-3, cfg);
  int with_tau = 0;
  for (int k = 1; k < 300; ++k) {
    f.Predict(kT, cfg);
    f.Update(k * kT, 3e-3 * (1 + 0.05 * rng.Normal()), cfg);
    if (k > 100 && f.tau_s() && *f.tau_s() < 120) ++with_tau;
  }
  EXPECT_NEAR(f.inv_tau_per_s, 0, 3 * std::sqrt(f.P(1, 1)));
  EXPECT_EQ(with_tau, 0);  // never a time to collision under 2 min
}

// Through the tracker: a target closing at 50 m/s head-on, its measured extent (px) with
// 0.2 px noise from 2 px (resolved) on; once it spans >= 3 px τ is within 10 % every frame.
TEST(SizeFilter, TauWithinTenPercentOnceTheTargetSpansThreePixels) {
  TrackerConfig cfg;
  cfg.size.rel_sigma = 0.01;
  cfg.size.abs_sigma_rad = 0.2 * kPixelRad;
  Rng rng(99);
  const double v = 50, r0 = 1300, noise_px = 0.2;
  int checked = 0;
  double worst = 0;
  Tracker tracker(cfg);
  for (int k = 0;; ++k) {
    const double t = k * kT, range = r0 - v * t;
    if (range < 200) break;
    const double d_px = kSpan_m / range / kPixelRad;
    BearingMeasurement m;
    m.los_W = AzElToLos_W({0.3, 0.01});
    if (d_px >= 2.0) m.angular_size_rad = (d_px + noise_px * rng.Normal()) * kPixelRad;
    tracker.Update(t, std::span(&m, 1));
    ASSERT_EQ(tracker.tracks().size(), 1u);
    const SizeFilter& f = tracker.tracks()[0].size;
    if (d_px < 3.0) continue;
    ASSERT_TRUE(f.tau_s()) << "frame " << k;
    const double tau_true = range / v;
    worst = std::max(worst, std::abs(*f.tau_s() / tau_true - 1));
    ++checked;
  }
  RecordProperty("worst_tau_rel_error", std::to_string(worst));
  EXPECT_GT(checked, 100);
  EXPECT_LE(worst, 0.10);
}

TEST(SizeFilterConfig, ValidateRejectsBadValues) {
  SizeFilterConfig c;
  EXPECT_NO_THROW(c.Validate());
  c.rel_sigma = 0;
  c.abs_sigma_rad = 0;
  EXPECT_THROW(c.Validate(), Error);
  c = {};
  c.inv_tau_psd = -1;
  EXPECT_THROW(c.Validate(), Error);
}

}  // namespace
}  // namespace daasim::track
