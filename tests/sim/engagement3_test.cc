// The paper's engagement 3 preset (`paper3_right_angle`, docs/sim.md "Engagement 3"):
// a right-angle near-collision in which the intruder stays in the forward camera's field
// of view and moves slowly enough on the image for the paper's filters (<= 1 px/frame).
// Every expected value below is derived by hand from the preset's numbers: ownship north
// at v_o = 26 m/s, intruder west at v_i = 12 m/s, horizontal miss 90 m (passes ahead),
// 20 m above, CPA at t_c = 69.9 s; fx = 512 / tan(25.7 deg) = 1063.86 px, 15 Hz.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "daasim/sim/simulation.h"
#include "daasim/sim/truth.h"

namespace daasim::sim {
namespace {

constexpr double kVo = 26, kVi = 12, kMiss = 90, kAbove = 20, kTcpa = 69.9;
const double kVrel = std::hypot(kVo, kVi);  // 28.636 m/s
constexpr double kPi = 3.14159265358979323846;
double Deg(double rad) { return rad * 180 / kPi; }

SimConfig Paper3NoJitter() {
  SimConfig c = PresetEngagement("paper3_right_angle");
  c.jitter.level = JitterLevel::kNone;
  return c;
}

TEST(Engagement3Test, ClosestApproachAndTimeSeparation) {
  Simulation sim(Paper3NoJitter(), 1);
  const FrameTruth f0 = sim.Frame(0);
  // Straight lines: CPA at t_c, sqrt(90^2 + 20^2) = 92.20 m; 2001.6 m along the relative
  // track at t = 0, so range sqrt(2001.6^2 + 92.2^2) = 2003.75 m, closing at
  // |v_rel| * 2001.6 / 2003.75 = 28.61 m/s.
  EXPECT_NEAR(f0.cpa.time_s, kTcpa, 1e-6);
  EXPECT_NEAR(f0.cpa.distance_m, std::hypot(kMiss, kAbove), 1e-3);
  EXPECT_NEAR(f0.cpa_horizontal_m, kMiss, 1e-3);
  EXPECT_NEAR(f0.cpa_vertical_m, kAbove, 1e-3);
  EXPECT_NEAR(f0.range_m, 2003.75, 0.05);
  EXPECT_NEAR(f0.closing_speed_mps, 28.605, 0.005);
  EXPECT_NEAR(f0.vertical_sep_m, kAbove, 1e-6);
  // The tracks are at right angles: ownship heading 0, intruder 270 (from the right).
  EXPECT_NEAR(Deg(f0.ownship.heading_rad), 0, 1e-9);
  EXPECT_NEAR(std::remainder(Deg(f0.intruder.heading_rad) - 270, 360), 0, 1e-9);
  EXPECT_NEAR(f0.intruder.speed_mps, kVi, 1e-9);
  // It crosses the ownship's track ahead of it: at the CPA the intruder sits 90 m along
  // (-v_o, v_i)/|v_rel| = (-81.7, 37.7) m (east, north); the east offset closes at v_i,
  // so the crossing is 81.7 / 12 = 6.81 s before the CPA, 37.7 + 26 * 6.81 = 214.8 m
  // ahead: a time separation of 214.8 / 26 = 8.26 s = miss |v_rel| / (v_o v_i).
  FrameTruth prev = f0, f;
  double cross_t = NAN, cross_ahead_m = NAN;
  while (sim.Step(&f)) {
    const double e0 = prev.intruder.p_W.x() - prev.ownship.p_W.x();
    const double e1 = f.intruder.p_W.x() - f.ownship.p_W.x();
    if (e0 > 0 && e1 <= 0) {
      const double a = e0 / (e0 - e1);
      cross_t = prev.t_s + a * (f.t_s - prev.t_s);
      const double n0 = prev.intruder.p_W.y() - prev.ownship.p_W.y();
      const double n1 = f.intruder.p_W.y() - f.ownship.p_W.y();
      cross_ahead_m = n0 + a * (n1 - n0);
    }
    prev = f;
  }
  EXPECT_NEAR(cross_t, kTcpa - kMiss * kVo / kVrel / kVi, 1e-3);  // 63.09 s
  EXPECT_NEAR(cross_ahead_m, 214.8, 0.1);
  EXPECT_NEAR(cross_ahead_m / kVo, kMiss * kVrel / (kVo * kVi), 1e-3);  // 8.26 s
}

TEST(Engagement3Test, BearingImageRateAndAspectAtThePapersDetectionRange) {
  Simulation sim(Paper3NoJitter(), 1);
  const double fx = sim.intrinsics().fx, fy = sim.intrinsics().fy;
  const FrameTruth f0 = sim.Frame(0);
  // Far away the bearing tends to atan(v_i / v_o) = 24.78 deg, inside the 25.7 deg
  // half-field; passing 90 m ahead takes asin(90 / 2003.7) = 2.57 deg off it:
  // u = 511.5 + fx tan(22.20 deg) = 945.7 at t = 0.
  EXPECT_NEAR(Deg(std::atan(kVi / kVo)), 24.78, 0.01);
  EXPECT_NEAR(f0.centre_px.u, 511.5 + fx * std::tan((24.775 - 2.574) * kPi / 180), 0.3);
  EXPECT_TRUE(f0.in_view);
  // At the paper's detection range (881-893 m): bearing atan2 of the relative position,
  // 18.95 deg; LOS rate miss |v_rel| / r_h^2 = 3.27 mrad/s; image rate
  // fx sec^2(b) rate / 15 Hz = 0.259 px/frame. Vertically, 20 m above at depth
  // Z = r_h cos b = 839 m closing at v_o: dv = fy 20 v_o / (Z^2 15 Hz) = 0.053 px/frame.
  FrameTruth prev = f0, f;
  bool checked = false;
  while (sim.Step(&f)) {
    if (!checked && f.range_m <= 887.7) {
      checked = true;
      const double b = std::atan2(f.intruder.p_W.x() - f.ownship.p_W.x(),
                                  f.intruder.p_W.y() - f.ownship.p_W.y());
      EXPECT_NEAR(Deg(b), 18.95, 0.05);
      EXPECT_NEAR(f.los_azimuth_deg, Deg(b), 1e-6);
      const double r_h = f.horizontal_sep_m;
      const double rate = fx / std::pow(std::cos(b), 2) * kMiss * kVrel / (r_h * r_h) / 15;
      EXPECT_NEAR(rate, 0.259, 0.002);
      EXPECT_NEAR(prev.centre_px.u - f.centre_px.u, rate, 0.003);  // right to left
      const double depth = r_h * std::cos(b);
      EXPECT_NEAR(prev.centre_px.v - f.centre_px.v, fy * kAbove * kVo / (depth * depth) / 15,
                  0.002);
      EXPECT_NEAR(prev.centre_px.v - f.centre_px.v, 0.053, 0.002);
      // Seen mostly from the side (paper §4.2.2: 0.25 m2 vs 0.1 m2 head-on): the line of
      // sight l = (sin b, cos b, 20/r) against the intruder's body axes (west, north,
      // down) gives A = 0.1 sin b + 0.25 cos b + 0.75 * 20/r = 0.286 m2, 2.9x head-on;
      // area_px2 = A fx fy / (r^2 cos^3 theta), theta the angle off the optical axis.
      const double xn = (f.centre_px.u - sim.intrinsics().cx) / fx;
      const double yn = (f.centre_px.v - sim.intrinsics().cy) / fy;
      const double cos_theta = 1 / std::sqrt(1 + xn * xn + yn * yn);
      const double area_m2 =
          f.area_px2 * f.range_m * f.range_m * std::pow(cos_theta, 3) / (fx * fy);
      EXPECT_NEAR(area_m2, 0.1 * std::sin(b) + 0.25 * std::cos(b) + 0.75 * kAbove / f.range_m,
                  2e-3);
      EXPECT_NEAR(area_m2, 0.286, 0.003);
    }
    prev = f;
  }
  EXPECT_TRUE(checked);
}

// The image rate stays within the filters' 1 px/frame wherever the range is >= 450 m.
// Horizontally fx sec^2(b) miss |v_rel| / (15 r^2): 0.92 px/frame at 450 m (b = 14.1 deg,
// sec^2 = 1.06); vertically fy 20 v_o / (15 Z^2) = 0.19 px/frame (Z = 436 m); together
// 0.96 px/frame, reaching 1 px/frame at 442 m. Both grow as the range shrinks, so the
// largest rate beyond 450 m is the last one.
TEST(Engagement3Test, ImageRateBelowOnePixelPerFrameBeyond450m) {
  Simulation sim(Paper3NoJitter(), 1);
  FrameTruth prev = sim.Frame(0), f;
  double max_rate = 0, last_rate = 0;
  int frames = 0;
  while (sim.Step(&f) && f.range_m >= 450) {
    ASSERT_TRUE(prev.in_view && f.in_view) << f.frame;
    const double rate =
        std::hypot(f.centre_px.u - prev.centre_px.u, f.centre_px.v - prev.centre_px.v);
    max_rate = std::max(max_rate, rate);
    last_rate = rate;
    ++frames;
    prev = f;
  }
  // (2003.75 - 450) m at ~28.5 m/s closing: about 817 frames.
  EXPECT_NEAR(frames, 817, 3);
  EXPECT_LE(max_rate, 1.0);
  EXPECT_NEAR(max_rate, 0.964, 0.005);  // the bound is tight
  EXPECT_DOUBLE_EQ(max_rate, last_rate);
  // Below 442 m it exceeds the bound: the filters can follow it only beyond that.
  while (sim.Step(&f) && f.range_m > 300) prev = f;
  EXPECT_GT(std::abs(f.centre_px.u - prev.centre_px.u), 1.0);
}

// With the preset's moderate jitter (pointing leash 10 px = 0.54 deg, overshot by at most
// one 3 px step when the walk is pulled back) the intruder is on
// the image from t = 0 (u = 946, 78 px inside the right edge) until it leaves at the left
// edge: bearing -25.7 deg = 24.78 - asin(90 / r_h) at r_h = 116.7 m. It never needs to
// "enter" the field of view (paper §4.2.1: it should emerge gradually).
TEST(Engagement3Test, InViewFromTheStartUntilItLeavesTheLeftEdge) {
  for (const uint64_t seed : {1u, 2u, 3u}) {
    Simulation sim(PresetEngagement("paper3_right_angle"), seed);
    FrameTruth f;
    double last_in_view_range = NAN, max_u = 0;
    bool left_left = false;
    while (sim.Step(&f)) {
      if (f.range_m > 150) {
        ASSERT_TRUE(f.in_view) << "seed " << seed << " frame " << f.frame;
        ASSERT_TRUE(f.above_horizon) << f.frame;  // 20 m above: seen against the sky
        max_u = std::max(max_u, f.centre_px.u);
      }
      if (f.in_view) last_in_view_range = f.range_m;
      if (!f.in_view && f.frame > 0) left_left |= f.centre_px.u < 0;
    }
    EXPECT_LT(max_u, 946.0 + 10 + 3);
    EXPECT_NEAR(last_in_view_range, std::hypot(116.7, kAbove), 3);
    EXPECT_TRUE(left_left);
  }
}

}  // namespace
}  // namespace daasim::sim
