#include "daasim/sim/truth.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>

#include "daasim/core/units.h"
#include "daasim/sim/simulation.h"

namespace daasim::sim {
namespace {

std::string TruthCsv(const SimConfig& cfg, uint64_t seed) {
  Simulation sim(cfg, seed);
  std::ostringstream out;
  TruthCsvWriter w(out);
  w.WriteHeader();
  FrameTruth f;
  while (sim.Step(&f)) w.WriteRow(f);
  return out.str();
}

std::string Row(const FrameTruth& f) {
  std::ostringstream out;
  TruthCsvWriter(out).WriteRow(f);
  return out.str();
}

SimConfig HeadOn(double h_miss_m, double v_miss_m) {
  SimConfig c;
  c.encounter.ownship_speed_mps = 26;
  c.encounter.intruder_speed_mps = 25;
  c.encounter.horizontal_miss_m = h_miss_m;
  c.encounter.vertical_miss_m = v_miss_m;
  c.encounter.time_to_cpa_s = 39.2;
  c.encounter.ownship_heading_deg = 35;
  c.duration_s = 42;
  return c;
}

TEST(TruthCsvTest, SameSeedSameBytesDifferentSeedDifferentJitter) {
  SimConfig cfg = PresetEngagement("paper1_head_on");
  cfg.ownship_turbulence.enabled = true;
  const std::string a = TruthCsv(cfg, 42), b = TruthCsv(cfg, 42), c = TruthCsv(cfg, 43);
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);
  // The difference is in the jitter columns (and what they move), not the header.
  EXPECT_EQ(a.substr(0, a.find('\n')), c.substr(0, c.find('\n')));
  Simulation s42(cfg, 42), s43(cfg, 43);
  int differing = 0;
  for (int k = 1; k < 100; ++k) differing += s42.Frame(k).jitter.dx_px != s43.Frame(k).jitter.dx_px;
  EXPECT_GT(differing, 95);
}

TEST(TruthCsvTest, HeaderNamesUnitsAndMatchesRowWidth) {
  const std::string header(TruthCsvHeader());
  EXPECT_NE(header.find("t_s"), std::string::npos);
  EXPECT_NE(header.find("range_m"), std::string::npos);
  EXPECT_NE(header.find("img_u_px"), std::string::npos);
  EXPECT_NE(header.find("area_px2"), std::string::npos);
  EXPECT_NE(header.find("jitter_dx_px"), std::string::npos);
  Simulation sim(PresetEngagement("paper2_head_on"), 1);
  const std::string row = Row(sim.Frame(3));
  EXPECT_EQ(std::count(header.begin(), header.end(), ','), std::count(row.begin(), row.end(), ','));
  EXPECT_EQ(row.back(), '\n');
  EXPECT_EQ(row.find("-0.0000,"), std::string::npos);
}

TEST(TruthCsvTest, BackwardsFrameReplaysIdentically) {
  SimConfig cfg = PresetEngagement("paper1_head_on");
  cfg.intruder_turbulence.enabled = true;
  Simulation a(cfg, 8), b(cfg, 8);
  a.Frame(300);
  EXPECT_EQ(Row(a.Frame(50)), Row(b.Frame(50)));
  EXPECT_EQ(Row(a.Frame(50)), Row(b.Frame(50)));  // the same frame twice
  EXPECT_EQ(Row(a.Frame(51)), Row(b.Frame(51)));
}

TEST(TruthTest, HeadOnCollisionCourseStaysStillInTheImage) {
  // The paper's cue: a collision-course target keeps its bearing, so it barely moves.
  Simulation sim(HeadOn(0, 0), 1);
  FrameTruth f;
  double u_min = 1e9, u_max = -1e9, v_min = 1e9, v_max = -1e9;
  int frames = 0;
  while (sim.Step(&f) && f.range_m > 100) {
    ASSERT_TRUE(f.in_view);
    u_min = std::min(u_min, f.centre_px.u);
    u_max = std::max(u_max, f.centre_px.u);
    v_min = std::min(v_min, f.centre_px.v);
    v_max = std::max(v_max, f.centre_px.v);
    ++frames;
  }
  EXPECT_GT(frames, 500);
  EXPECT_LT(u_max - u_min, 0.01);
  EXPECT_LT(v_max - v_min, 0.01);
  EXPECT_NEAR(u_min, 511.5, 0.01);
}

TEST(TruthTest, CollisionCourseCrossingAlsoStaysStill) {
  // A slow crossing intruder on a collision course sits at a constant bearing
  // atan(8/26) ~ 17 deg: in view, and still.
  SimConfig c;
  c.encounter.encounter_angle_deg = 90;
  c.encounter.ownship_speed_mps = 26;
  c.encounter.intruder_speed_mps = 8;
  c.encounter.time_to_cpa_s = 60;
  c.duration_s = 55;
  Simulation sim(c, 1);
  FrameTruth first = sim.Frame(0), f;
  ASSERT_TRUE(first.in_view);
  EXPECT_NEAR(first.centre_px.u, 511.5 + sim.intrinsics().fx * 8 / 26.0, 1e-6);
  while (sim.Step(&f)) EXPECT_NEAR(f.centre_px.u, first.centre_px.u, 1e-6);
}

TEST(TruthTest, NonCollisionCrossingMovesAcrossTheImage) {
  // A right-angle crossing 400 m ahead at 22 m/s (the old paper3_right_angle preset):
  // its asymptotic bearing atan(22/26) = 40 deg is outside the field of view, so it
  // enters at the right edge and sweeps across the image.
  SimConfig c;
  c.encounter.encounter_angle_deg = 90;
  c.encounter.ownship_speed_mps = 26;
  c.encounter.intruder_speed_mps = 22;
  c.encounter.horizontal_miss_m = -400;
  c.encounter.vertical_miss_m = 20;
  c.encounter.ownship_heading_deg = 0;
  c.encounter.time_to_cpa_s = 57.5;
  c.duration_s = 60.5;
  c.jitter.level = JitterLevel::kNone;
  Simulation sim(c, 1);
  FrameTruth f;
  double u_first = NAN, u_last = NAN, range_first = 0, range_last = 0;
  while (sim.Step(&f)) {
    if (!f.in_view) continue;
    if (std::isnan(u_first)) {
      u_first = f.centre_px.u;
      range_first = f.range_m;
    }
    u_last = f.centre_px.u;
    range_last = f.range_m;
  }
  EXPECT_GT(u_first - u_last, 600);  // right to left, edge to edge
  EXPECT_GT(range_first, 1200);
  EXPECT_LT(range_last, 600);
}

TEST(TruthTest, ProjectedSizeFromRealDimensionsAndAspect) {
  // Head-on Boomerang at ~1 km: bbox width ~ span fx / range, area ~ 0.1 m2 fx fy / r^2.
  Simulation sim(HeadOn(0, 0), 1);
  FrameTruth f = sim.Frame(0);
  int k = 0;
  while (f.range_m > 1000) f = sim.Frame(++k);
  const CameraIntrinsics& in = sim.intrinsics();
  const double r = f.range_m;
  EXPECT_NEAR(f.bbox_px.u_max - f.bbox_px.u_min, 2.1 * in.fx / r, 0.01 * 2.1 * in.fx / r);
  EXPECT_NEAR(f.bbox_px.v_max - f.bbox_px.v_min, 0.35 * in.fy / r, 0.01 * 0.35 * in.fy / r);
  EXPECT_NEAR(f.area_px2, 0.10 * in.fx * in.fy / (r * r), 1e-6);
  // From the side (crossing) the side area shows instead.
  SimConfig c;
  c.encounter.encounter_angle_deg = 90;
  c.encounter.intruder_speed_mps = 8;
  c.encounter.time_to_cpa_s = 60;
  Simulation side(c, 1);
  const FrameTruth s = side.Frame(0);
  const double los_angle = std::atan(8 / 26.0);  // LOS 17 deg off the nose, intruder heading west
  const double expect_m2 = std::cos(los_angle) * 0.25 + std::sin(los_angle) * 0.10;
  const double cos_t = std::cos(los_angle);
  EXPECT_NEAR(s.area_px2,
              expect_m2 * in.fx * in.fy / (s.range_m * s.range_m) / (cos_t * cos_t * cos_t), 1e-9);
}

TEST(TruthTest, TimeToImpactOnConstantVelocityHeadOnIsRangeOverClosingSpeed) {
  Simulation sim(HeadOn(0, 0), 1);
  for (int k : {0, 30, 75, 76, 200, 450}) {
    const FrameTruth f = sim.Frame(k);
    EXPECT_NEAR(f.closing_speed_mps, 51, 1e-9);
    EXPECT_NEAR(f.tti_s, f.range_m / 51, 1e-6) << k;
    EXPECT_NEAR(f.tti_s, 39.2 - f.t_s, 1e-6);
  }
}

TEST(TruthTest, TimeToImpactUsesMeanSpeedsOverTheLast5s) {
  // Ownship slows from 30 to 20 m/s: the estimate must use the 5 s mean, not the
  // instantaneous speed.
  SimConfig c;
  c.trajectory = TrajectoryMode::kWaypoints;
  c.ownship_path.max_accel_mps2 = 2;
  c.ownship_path.points = {{{0, 0, 450}, 30}, {{0, 300, 450}, 20}, {{0, 5000, 450}, 20}};
  c.intruder_path.points = {{{0, 3000, 450}, 25}, {{0, -1000, 450}, 25}};
  Simulation sim(c, 1);
  for (int k = 0; k <= 15 * 20; ++k) {
    const FrameTruth f = sim.Frame(k);
    if (k % 15 || f.t_s < 5) continue;
    // Rebuild the mean from the odometer 5 s back, from a fresh simulation.
    Simulation back(c, 1);
    const FrameTruth b = back.Frame(k - 75);
    const double own_mean = (f.ownship.odometer_m - b.ownship.odometer_m) / 5;
    const double int_mean = (f.intruder.odometer_m - b.intruder.odometer_m) / 5;
    EXPECT_NEAR(f.tti_s, f.range_m / (own_mean + int_mean), 1e-6) << f.t_s;
  }
}

TEST(TruthTest, NmacOnADesignedEncounter) {
  // 100 m horizontal, 20 m vertical at CPA: inside 500 ft / 100 ft only near the CPA.
  Simulation sim(HeadOn(100, 20), 1);
  FrameTruth f;
  int nmac = 0;
  double first_t = -1;
  while (sim.Step(&f)) {
    if (f.nmac) {
      ++nmac;
      if (first_t < 0) first_t = f.t_s;
    }
    EXPECT_EQ(f.nmac, f.horizontal_sep_m < 152.4 && std::abs(f.vertical_sep_m) < 30.48);
  }
  EXPECT_GT(nmac, 0);
  // Horizontal separation reaches 152.4 m when 51 t' = sqrt(152.4^2 - 100^2).
  EXPECT_NEAR(first_t, 39.2 - std::sqrt(152.4 * 152.4 - 100 * 100) / 51, 1.0 / 15 + 1e-9);
  Simulation miss(HeadOn(160, 0), 1), high(HeadOn(0, 31), 1);
  while (miss.Step(&f)) EXPECT_FALSE(f.nmac);
  while (high.Step(&f)) EXPECT_FALSE(f.nmac);
}

TEST(TruthTest, WellClearVolumeIsConfigurable) {
  SimConfig c = HeadOn(0, 0);
  c.well_clear.dmod_m = 200;
  c.well_clear.hmd_m = 200;
  c.well_clear.vertical_m = 50;
  c.well_clear.tau_mod_s = 5;
  Simulation sim(c, 1);
  FrameTruth f;
  double first_lost_range = -1;
  while (sim.Step(&f))
    if (f.well_clear_lost && first_lost_range < 0) first_lost_range = f.range_m;
  // tau_mod = (r^2 - dmod^2)/(r * 51) = 5 s at r ~ 451 m.
  const double r_expect = (5 * 51 + std::sqrt(25.0 * 51 * 51 + 4 * 200.0 * 200)) / 2;
  EXPECT_NEAR(first_lost_range, r_expect, 51.0 / 15 + 1e-6);
  c.well_clear.vertical_m = 10;
  c.encounter.vertical_miss_m = 20;
  Simulation above(c, 1);
  while (above.Step(&f)) EXPECT_FALSE(f.well_clear_lost);
}

TEST(TruthTest, HorizonAndViewFlags) {
  Simulation above(HeadOn(0, 30), 1), below(HeadOn(0, -30), 1);
  EXPECT_TRUE(above.Frame(0).above_horizon);
  EXPECT_FALSE(below.Frame(0).above_horizon);
  // 20 m below at ~2 km is -0.57 deg: under the horizontal but above the curved-earth
  // horizon, dip sqrt(2 * 450 / 6371 km) = 0.68 deg; on a flat earth it is below.
  SimConfig slightly_below = HeadOn(0, -20);
  EXPECT_TRUE(Simulation(slightly_below, 1).Frame(0).above_horizon);
  slightly_below.horizon.curved_earth = false;
  EXPECT_FALSE(Simulation(slightly_below, 1).Frame(0).above_horizon);
  slightly_below.horizon.curved_earth = true;
  slightly_below.horizon.ground_altitude_m = 440;  // 10 m above ground: dip 0.1 deg
  EXPECT_FALSE(Simulation(slightly_below, 1).Frame(0).above_horizon);
  // Past the CPA the intruder is behind: not in front, not in view, NaN image position.
  SimConfig c = HeadOn(0, 30);
  c.duration_s = 45;
  Simulation sim(c, 1);
  const FrameTruth after = sim.Frame(15 * 42);
  EXPECT_FALSE(after.in_front);
  EXPECT_FALSE(after.in_view);
  EXPECT_TRUE(std::isnan(after.centre_px.u));
  EXPECT_NEAR(after.cpa.time_s, 0, 1e-12);  // diverging: CPA is now
}

TEST(TruthTest, PresetsApproximateThePaper) {
  for (const std::string& name : PresetEngagementNames()) {
    SimConfig c = PresetEngagement(name);
    ASSERT_NO_THROW(c.Validate()) << name;
    Simulation sim(c, 1);
    const FrameTruth f0 = sim.Frame(0);
    EXPECT_NEAR(f0.range_m, 2000, 60) << name;
    EXPECT_NEAR(f0.ownship.p_W.z(), 450, 5) << name;
  }
  EXPECT_NEAR(Simulation(PresetEngagement("paper1_head_on"), 1).Frame(0).closing_speed_mps, 51,
              0.1);
  EXPECT_NEAR(Simulation(PresetEngagement("paper2_head_on"), 1).Frame(0).closing_speed_mps, 53,
              0.1);
  // Scenario 3: in view at the paper's detection range (~881-893 m).
  Simulation s3(PresetEngagement("paper3_right_angle"), 1);
  FrameTruth f;
  bool seen_at_detection_range = false;
  while (s3.Step(&f))
    if (std::abs(f.range_m - 887) < 20) seen_at_detection_range |= f.in_view;
  EXPECT_TRUE(seen_at_detection_range);
  // Scenario 1 and 2: in view at their detection ranges, TTI there ~8 s and ~10.6 s.
  for (auto [name, range, tti] :
       {std::tuple{"paper1_head_on", 412.0, 8.08}, std::tuple{"paper2_head_on", 562.0, 10.6}}) {
    Simulation s(PresetEngagement(name), 1);
    while (s.Step(&f) && f.range_m > range) {
    }
    EXPECT_TRUE(f.in_view) << name;
    EXPECT_NEAR(f.tti_s, tti, 0.15) << name;
  }
  EXPECT_THROW(PresetEngagement("paper4"), Error);
}

TEST(TruthTest, AirframePresets) {
  EXPECT_DOUBLE_EQ(PresetAirframe("flamingo").span_m, 4.0);
  EXPECT_DOUBLE_EQ(PresetAirframe("flamingo").length_m, 2.9);
  EXPECT_DOUBLE_EQ(PresetAirframe("boomerang").span_m, 2.1);
  EXPECT_DOUBLE_EQ(PresetAirframe("boomerang").length_m, 1.5);
  EXPECT_DOUBLE_EQ(PresetAirframe("cessna172").span_m, 11.0);
  EXPECT_NEAR(PresetAirframe("cessna172").length_m, 8.3, 0.05);
  EXPECT_NEAR(PresetAirframe("quadcopter").span_m, 0.5, 1e-12);
  for (const auto& n : PresetAirframeNames()) EXPECT_NO_THROW(PresetAirframe(n).Validate());
  try {
    PresetAirframe("concorde");
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.value(), "concorde");
    EXPECT_NE(std::string(e.what()).find("boomerang"), std::string::npos);
  }
}

}  // namespace
}  // namespace daasim::sim
