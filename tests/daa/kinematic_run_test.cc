// FlyUnequipped and ClosedLoopKinematic with a perfect sensor on a zero-miss head-on.
#include "daasim/daa/kinematic_run.h"

#include <gtest/gtest.h>

#include "daasim/core/error.h"
#include "daasim/sim/simulation.h"

namespace daasim::daa {
namespace {

constexpr double kTimeToCpa_s = 30;

// Head-on, zero horizontal and vertical miss at t = 30 s: an NMAC unequipped.
sim::SimConfig HeadOn() {
  sim::SimConfig c;
  c.encounter.encounter_angle_deg = 0;
  c.encounter.horizontal_miss_m = 0;
  c.encounter.vertical_miss_m = 0;
  c.encounter.time_to_cpa_s = kTimeToCpa_s;
  c.duration_s = kTimeToCpa_s + 10;
  return c;
}

// A perfect sensor that alerts from `lead_s` before the CPA on (every frame after).
AlertCallback AlertBeforeCpa(double lead_s) {
  return [lead_s](const sim::FrameTruth& f) -> std::optional<Alert> {
    if (f.t_s < kTimeToCpa_s - lead_s - 1e-9) return std::nullopt;
    return TrueThreatAlert(f, "corrective");
  };
}

TEST(KinematicRunTest, FlyUnequippedMatchesTheSimulationAtAnySampling) {
  const sim::SimConfig c = sim::PresetEngagement("paper3_right_angle");
  sim::Simulation sim(c, 7);
  const std::vector<TrajectorySample> s = FlyUnequipped(c, 7, 0.25);
  ASSERT_EQ(static_cast<int>(s.size()), static_cast<int>(c.duration_s / 0.25) + 1);
  for (size_t i = 0; i < s.size(); i += 10) {
    // Frame times of the preset (15 Hz) that are multiples of 0.25 s: every 15/4 frames.
    if (i % 4 != 0) continue;
    const sim::FrameTruth f = sim.Frame(static_cast<int>(i / 4 * 15));
    EXPECT_NEAR(s[i].t_s, f.t_s, 1e-9);
    EXPECT_LT((s[i].ownship_p_W - f.ownship.p_W).norm(), 1e-6) << "t = " << f.t_s;
    EXPECT_LT((s[i].intruder_p_W - f.intruder.p_W).norm(), 1e-6) << "t = " << f.t_s;
  }
  EXPECT_THROW(FlyUnequipped(c, 7, 0), Error);
}

TEST(KinematicRunTest, HeadOnNmacIsAvoidedWithATimelyAlertAndNotWithoutOne) {
  const sim::SimConfig c = HeadOn();
  const std::vector<WellClearVolume> vols = DefaultWellClearVolumes();
  const ManoeuvreConfig m;  // 5 s delay, turn and climb
  const EncounterOutcome unequipped =
      ComputeOutcome(FlyUnequipped(c, 1, 1 / c.frame_rate_hz), vols);
  ASSERT_TRUE(unequipped.Nmac());
  EXPECT_LT(unequipped.min_3d_m, 1.0);
  EXPECT_NEAR(unequipped.t_min_3d_s, kTimeToCpa_s, 0.05);

  // In time: alert 25 s before the CPA.
  const ClosedLoopResult timely = ClosedLoopKinematic(c, 1, m).Run(AlertBeforeCpa(25));
  ASSERT_TRUE(timely.t_alert_s && timely.t_manoeuvre_start_s);
  EXPECT_NEAR(*timely.t_alert_s, kTimeToCpa_s - 25, 1.0 / 15);
  EXPECT_NEAR(*timely.t_manoeuvre_start_s, *timely.t_alert_s + m.delay_s, 1e-9);
  ASSERT_EQ(timely.alerts.size(), 1u);
  EXPECT_EQ(timely.alerts[0].level, "corrective");
  const EncounterOutcome avoided = ComputeOutcome(timely.samples, vols, timely.alerts);
  EXPECT_FALSE(avoided.Nmac()) << "min 3-D " << avoided.min_3d_m << " m";
  EXPECT_GT(avoided.min_3d_m, 100);

  // Suppressed: no alert, the same NMAC as unequipped.
  const ClosedLoopResult none = ClosedLoopKinematic(c, 1, m).Run(nullptr);
  EXPECT_FALSE(none.t_alert_s.has_value());
  const EncounterOutcome suppressed = ComputeOutcome(none.samples, vols);
  EXPECT_TRUE(suppressed.Nmac());
  EXPECT_EQ(suppressed.min_3d_m, unequipped.min_3d_m);

  // Late: 6 s before the CPA leaves 1 s of manoeuvre, not enough.
  const ClosedLoopResult late = ClosedLoopKinematic(c, 1, m).Run(AlertBeforeCpa(6));
  ASSERT_TRUE(late.t_manoeuvre_start_s.has_value());
  EXPECT_TRUE(ComputeOutcome(late.samples, vols, late.alerts).Nmac());
}

TEST(KinematicRunTest, FlyPairedKinematicScoresLeadTimesAgainstTheUnequippedEvents) {
  const sim::SimConfig c = HeadOn();
  const std::vector<WellClearVolume> vols = DefaultWellClearVolumes();
  const PairedOutcome p =
      FlyPairedKinematic(c, 1, ManoeuvreConfig{}, AlertBeforeCpa(25), vols, 2.5);
  EXPECT_EQ(p.weight, 2.5);
  EXPECT_FALSE(p.equipped.Nmac());
  ASSERT_TRUE(p.unequipped.Nmac());
  ASSERT_EQ(p.unequipped.alert_levels, std::vector<std::string>{"corrective"});
  // The unmitigated NMAC starts 152.4 m / 51 m/s before the CPA; the alert came ~25 s
  // before the CPA.
  EXPECT_NEAR(*p.unequipped.nmac.alert_lead_s[0], 25 - 152.4 / 51, 1.0 / 15 + 1e-6);
  const PairedOutcome pairs[] = {p};
  const RiskRatioSummary s = SummarizeRiskRatio(pairs, {});
  EXPECT_EQ(*s.nmac.value, 0.0);
}

}  // namespace
}  // namespace daasim::daa
