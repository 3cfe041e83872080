// ComputeOutcome: closest approach, NMAC and well-clear entries between samples.
#include "daasim/daa/outcome.h"

#include <gtest/gtest.h>

#include <cmath>

#include "daasim/core/error.h"
#include "daasim/core/units.h"
#include "daasim/sim/truth.h"

namespace daasim::daa {
namespace {

// Ownship flying a circle (radius R, speed V) from the origin heading north, intruder
// straight east-to-west at constant altitude offset dz, passing y0 north of the origin.
std::vector<TrajectorySample> TurningEncounter(double dt) {
  constexpr double R = 100, V = 26, W = 25, y0 = 120, dz = 20, t_end = 20;
  std::vector<TrajectorySample> out;
  for (int k = 0; k * dt <= t_end + 1e-9; ++k) {
    const double t = k * dt, a = V * t / R;
    TrajectorySample s;
    s.t_s = t;
    s.ownship_p_W = {R * (1 - std::cos(a)), R * std::sin(a), 300};  // turning right
    s.intruder_p_W = {600 - W * t, y0, 300 + dz};
    out.push_back(s);
  }
  return out;
}

TEST(OutcomeTest, StraightLinesAreExactAtAnySampling) {
  // Head-on along x, 100 m lateral and 20 m vertical miss, CPA at t = 20.3 s.
  auto make = [](double dt) {
    std::vector<TrajectorySample> v;
    for (int k = 0; k * dt <= 40 + 1e-9; ++k) {
      const double t = k * dt;
      v.push_back({t, {26 * t, 0, 500}, {26 * 20.3 + 25 * (20.3 - t), 100, 520}});
    }
    return v;
  };
  const auto coarse = make(2.0);  // no sample at the CPA
  const EncounterOutcome o = ComputeOutcome(coarse, DefaultWellClearVolumes());
  EXPECT_NEAR(o.min_horizontal_m, 100, 1e-9);
  EXPECT_NEAR(o.t_min_horizontal_s, 20.3, 1e-9);
  EXPECT_NEAR(o.min_3d_m, std::hypot(100.0, 20.0), 1e-9);
  EXPECT_NEAR(o.t_min_3d_s, 20.3, 1e-9);
  EXPECT_NEAR(o.vertical_at_min_3d_m, 20, 1e-9);
  EXPECT_NEAR(o.min_vertical_m, 20, 1e-9);
  // 100 m < 152.4 m and 20 m < 30.48 m: an NMAC from when the horizontal range
  // first drops below 152.4 m, sqrt(152.4^2 - 100^2) / 51 s before the CPA.
  ASSERT_TRUE(o.Nmac());
  EXPECT_NEAR(*o.nmac.t_entry_s, 20.3 - std::sqrt(152.4 * 152.4 - 100 * 100) / 51, 1e-9);
  ASSERT_EQ(o.loss_of_well_clear.size(), 2u);
  EXPECT_EQ(o.loss_of_well_clear[0].name, "astm_f3442");
  EXPECT_NEAR(*o.loss_of_well_clear[0].t_entry_s,
              20.3 - std::sqrt(std::pow(2000 * kFoot_m, 2) - 100 * 100) / 51, 1e-9);
  EXPECT_EQ(o.loss_of_well_clear[1].name, "do365_noncoop");
  EXPECT_NEAR(*o.loss_of_well_clear[1].t_entry_s,
              20.3 - std::sqrt(std::pow(2200 * kFoot_m, 2) - 100 * 100) / 51, 1e-9);
}

TEST(OutcomeTest, FineAndCoarseSamplingAgreeOnACurvedTrack) {
  const auto fine = TurningEncounter(0.01), coarse = TurningEncounter(0.5);
  const std::vector<WellClearVolume> vols = DefaultWellClearVolumes();
  const EncounterOutcome a = ComputeOutcome(fine, vols), b = ComputeOutcome(coarse, vols);
  // Linear interpolation of a circle of radius R at speed V cuts each chord by at most
  // R (1 - cos(V dt / 2R)) = 0.21 m at dt = 0.5 s; the intruder moves straight.
  const double kChord_m = 100 * (1 - std::cos(26 * 0.5 / (2 * 100)));
  EXPECT_NEAR(a.min_horizontal_m, b.min_horizontal_m, kChord_m + 1e-3);
  EXPECT_NEAR(a.min_3d_m, b.min_3d_m, kChord_m + 1e-3);
  EXPECT_NEAR(a.t_min_3d_s, b.t_min_3d_s, 0.05);
  ASSERT_EQ(a.Nmac(), b.Nmac());
  for (size_t v = 0; v < vols.size(); ++v) {
    ASSERT_TRUE(a.loss_of_well_clear[v].occurred());
    ASSERT_TRUE(b.loss_of_well_clear[v].occurred());
    // 0.21 m of position at the entry, where the range closes at tens of m/s.
    EXPECT_NEAR(*a.loss_of_well_clear[v].t_entry_s, *b.loss_of_well_clear[v].t_entry_s, 0.05);
  }
  // The coarse samples alone (no interpolation) miss the minimum by more.
  double sampled_min = 1e300;
  for (const auto& s : coarse)
    sampled_min = std::min(sampled_min, (s.intruder_p_W - s.ownship_p_W).norm());
  EXPECT_GT(sampled_min - a.min_3d_m, kChord_m);
}

TEST(OutcomeTest, NmacNeedsBothSeparationsSmallAtTheSameTime) {
  // Horizontal < 500 ft only while vertical is 200 ft, and vertical < 100 ft only
  // when far apart horizontally: no NMAC.
  std::vector<TrajectorySample> v;
  for (int k = 0; k <= 40; ++k) {
    const double t = k * 0.5;
    const double dz = t < 12 ? 61.0 : 61.0 - (t - 12) * 20;  // drops after the pass
    v.push_back({t, {26 * t, 0, 500}, {520 - 25 * t, 0, 500 + dz}});
  }
  const EncounterOutcome o = ComputeOutcome(v, {});
  EXPECT_LT(o.min_horizontal_m, 1.0);
  EXPECT_LT(o.min_vertical_m, 1.0);
  EXPECT_FALSE(o.Nmac());
  EXPECT_TRUE(o.loss_of_well_clear.empty());
}

TEST(OutcomeTest, AlertLeadTimesArePositiveWhenTheAlertComesFirst) {
  std::vector<TrajectorySample> v;
  for (int k = 0; k <= 30; ++k) {
    const double t = k;
    v.push_back({t, {26 * t, 0, 500}, {26 * 20 + 25 * (20 - t), 10, 500}});
  }
  const std::vector<AlertTime> alerts = {{"corrective", 5.0}, {"warning", 19.0}};
  const std::vector<WellClearVolume> vols = {AstmF3442WellClear()};
  const EncounterOutcome o = ComputeOutcome(v, vols, alerts);
  ASSERT_TRUE(o.Nmac());
  const double t_nmac = 20 - std::sqrt(152.4 * 152.4 - 100.0) / 51;
  EXPECT_NEAR(*o.nmac.alert_lead_s[0], t_nmac - 5, 1e-9);
  EXPECT_NEAR(*o.nmac.alert_lead_s[1], t_nmac - 19, 1e-9);
  EXPECT_LT(*o.nmac.alert_lead_s[1], 0) << "a warning after the NMAC has a negative lead";
  EXPECT_EQ(o.AlertIndex("warning"), 1u);
  EXPECT_FALSE(o.AlertIndex("preventive").has_value());
  // No event: no lead.
  std::vector<TrajectorySample> far = v;
  for (auto& s : far) s.intruder_p_W.z() += 1000;
  const EncounterOutcome f = ComputeOutcome(far, vols, alerts);
  EXPECT_FALSE(f.Nmac());
  EXPECT_FALSE(f.nmac.alert_lead_s[0].has_value());
  EXPECT_FALSE(f.loss_of_well_clear[0].occurred());
}

TEST(OutcomeTest, PresetsAreTheStandardsFigures) {
  EXPECT_DOUBLE_EQ(AstmF3442WellClear().horizontal_m, 609.6);
  EXPECT_DOUBLE_EQ(AstmF3442WellClear().vertical_m, 76.2);
  EXPECT_DOUBLE_EQ(Do365NonCooperativeWellClear().horizontal_m, 670.56);
  EXPECT_DOUBLE_EQ(Do365NonCooperativeWellClear().vertical_m, 137.16);
  EXPECT_DOUBLE_EQ(NmacVolume().horizontal_m, sim::kNmacHorizontal_m);
  EXPECT_DOUBLE_EQ(NmacVolume().vertical_m, sim::kNmacVertical_m);
}

TEST(OutcomeTest, BadInputIsAnError) {
  const std::vector<WellClearVolume> vols = DefaultWellClearVolumes();
  EXPECT_THROW(ComputeOutcome({}, vols), Error);
  std::vector<TrajectorySample> v = {{0, {0, 0, 0}, {1, 0, 0}}, {0, {0, 0, 0}, {1, 0, 0}}};
  EXPECT_THROW(ComputeOutcome(v, vols), Error) << "times must increase";
  v[1].t_s = 1;
  v[1].intruder_p_W.x() = std::nan("");
  EXPECT_THROW(ComputeOutcome(v, vols), Error);
  v[1].intruder_p_W.x() = 1;
  const std::vector<WellClearVolume> twice = {AstmF3442WellClear(), AstmF3442WellClear()};
  EXPECT_THROW(ComputeOutcome(v, twice), Error);
  const std::vector<WellClearVolume> bad = {{"x", -1, 10}};
  EXPECT_THROW(ComputeOutcome(v, bad), Error);
  const std::vector<AlertTime> dup = {{"a", 0}, {"a", 1}};
  EXPECT_THROW(ComputeOutcome(v, vols, dup), Error);
  EXPECT_NO_THROW(ComputeOutcome(v, vols));
}

}  // namespace
}  // namespace daasim::daa
