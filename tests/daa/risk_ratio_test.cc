// SummarizeRiskRatio and SummarizeLeadTimes on hand-made and synthetic populations.
#include "daasim/daa/risk_ratio.h"

#include <gtest/gtest.h>

#include <cmath>

#include "daasim/core/error.h"
#include "daasim/core/rng.h"

namespace daasim::daa {
namespace {

// An outcome with the given events; the volumes are the two presets' names.
EncounterOutcome Outcome(bool nmac, bool lowc_astm, bool lowc_do365,
                         std::optional<double> t_event = std::nullopt,
                         std::vector<AlertTime> alerts = {}) {
  EncounterOutcome o;
  auto event = [&](std::string name, bool happened) {
    EventOutcome e;
    e.name = std::move(name);
    if (happened) e.t_entry_s = t_event.value_or(30.0);
    for (const AlertTime& a : alerts) {
      e.alert_lead_s.push_back(happened ? std::optional<double>(*e.t_entry_s - a.t_s)
                                        : std::nullopt);
    }
    return e;
  };
  o.nmac = event("nmac", nmac);
  o.loss_of_well_clear = {event("astm_f3442", lowc_astm), event("do365_noncoop", lowc_do365)};
  for (const AlertTime& a : alerts) o.alert_levels.push_back(a.level);
  return o;
}

// No well-clear volumes: only the NMAC.
EncounterOutcome NmacOnly(bool nmac) {
  EncounterOutcome o;
  o.nmac.name = "nmac";
  if (nmac) o.nmac.t_entry_s = 30.0;
  return o;
}

PairedOutcome Pair(bool eq_nmac, bool uneq_nmac, double weight = 1) {
  return {weight, Outcome(eq_nmac, eq_nmac, eq_nmac), Outcome(uneq_nmac, uneq_nmac, true)};
}

TEST(RiskRatioTest, PerfectAvoidanceIsZeroWithATightInterval) {
  std::vector<PairedOutcome> pairs;
  for (int i = 0; i < 200; ++i) pairs.push_back(Pair(false, i % 4 == 0));
  const RiskRatioSummary s = SummarizeRiskRatio(pairs, {});
  ASSERT_TRUE(s.nmac.value.has_value());
  EXPECT_EQ(*s.nmac.value, 0.0);
  ASSERT_TRUE(s.nmac.ci.has_value());
  EXPECT_EQ(s.nmac.ci->low, 0.0);
  EXPECT_EQ(s.nmac.ci->high, 0.0);
  EXPECT_EQ(s.nmac.denominator_count, 50);
  EXPECT_FALSE(s.induced_share.has_value()) << "no equipped NMAC: the share is undefined";
  EXPECT_EQ(s.encounters, 200);
  EXPECT_DOUBLE_EQ(s.effective_sample_size, 200);
}

TEST(RiskRatioTest, IdenticalOutcomesGiveExactlyOne) {
  std::vector<PairedOutcome> pairs;
  Rng rng(3);
  for (int i = 0; i < 300; ++i) {
    const EncounterOutcome o = Outcome(rng.Uniform() < 0.2, rng.Uniform() < 0.5, true);
    pairs.push_back({rng.Uniform(0.5, 3.0), o, o});
  }
  const RiskRatioSummary s = SummarizeRiskRatio(pairs, {});
  EXPECT_EQ(*s.nmac.value, 1.0);
  EXPECT_LE(s.nmac.ci->low, 1.0);
  EXPECT_GE(s.nmac.ci->high, 1.0);
  EXPECT_EQ(*s.loss_of_well_clear[0].value, 1.0);
  EXPECT_EQ(*s.loss_of_well_clear[1].value, 1.0);
  EXPECT_EQ(s.induced_nmac_count, 0);
  EXPECT_EQ(*s.induced_share, 0.0);
  EXPECT_EQ(*s.unresolved_risk_ratio.value, 1.0);
  EXPECT_LT(s.effective_sample_size, 300.0) << "unequal weights lose effective samples";
}

TEST(RiskRatioTest, WeightedAndExpandedAgree) {
  std::vector<PairedOutcome> weighted, expanded;
  Rng rng(11);
  for (int i = 0; i < 120; ++i) {
    const int w = 1 + i % 3;
    PairedOutcome p = Pair(rng.Uniform() < 0.2, rng.Uniform() < 0.5, w);
    p.equipped.loss_of_well_clear[1].t_entry_s =
        rng.Uniform() < 0.3 ? std::optional(1.0) : std::nullopt;
    weighted.push_back(p);
    p.weight = 1;
    for (int k = 0; k < w; ++k) expanded.push_back(p);
  }
  const RiskRatioSummary a = SummarizeRiskRatio(weighted, {}), b = SummarizeRiskRatio(expanded, {});
  EXPECT_EQ(a.total_weight, b.total_weight);
  EXPECT_EQ(*a.nmac.value, *b.nmac.value);
  EXPECT_EQ(*a.induced_share, *b.induced_share);
  EXPECT_EQ(*a.induced_risk_ratio.value, *b.induced_risk_ratio.value);
  for (size_t v = 0; v < 2; ++v) {
    EXPECT_EQ(*a.loss_of_well_clear[v].value, *b.loss_of_well_clear[v].value);
  }
  // Both intervals bracket the common estimate.
  EXPECT_LE(a.nmac.ci->low, *a.nmac.value);
  EXPECT_GE(a.nmac.ci->high, *a.nmac.value);
  EXPECT_LE(b.nmac.ci->low, *b.nmac.value);
  EXPECT_GE(b.nmac.ci->high, *b.nmac.value);
}

TEST(RiskRatioTest, InducedShareOnAHandMadeSet) {
  // 4 unequipped NMACs (weights 1, 1, 2, 2), 2 of them unresolved (weights 1, 2); 3
  // induced NMACs (weights 1, 1, 3); 2 encounters with nothing.
  std::vector<PairedOutcome> pairs = {
      Pair(true, true, 1),  Pair(false, true, 1),  Pair(true, true, 2),
      Pair(false, true, 2), Pair(true, false, 1),  Pair(true, false, 1),
      Pair(true, false, 3), Pair(false, false, 1), Pair(false, false, 4)};
  const RiskRatioSummary s = SummarizeRiskRatio(pairs, {});
  EXPECT_EQ(s.nmac.denominator_weight, 6);
  EXPECT_EQ(s.nmac.numerator_weight, 8);
  EXPECT_DOUBLE_EQ(*s.nmac.value, 8.0 / 6);
  EXPECT_EQ(s.induced_nmac_count, 3);
  EXPECT_EQ(s.induced_nmac_weight, 5);
  EXPECT_DOUBLE_EQ(*s.induced_share, 5.0 / 8);
  EXPECT_DOUBLE_EQ(*s.induced_risk_ratio.value, 5.0 / 6);
  EXPECT_DOUBLE_EQ(*s.unresolved_risk_ratio.value, 3.0 / 6);
  EXPECT_DOUBLE_EQ(*s.induced_risk_ratio.value + *s.unresolved_risk_ratio.value, *s.nmac.value);
  EXPECT_DOUBLE_EQ(s.effective_sample_size, 16.0 * 16 / 38);
}

TEST(RiskRatioTest, NoUnequippedEventIsUndefinedNotNan) {
  std::vector<PairedOutcome> pairs = {Pair(true, false), Pair(false, false)};
  const RiskRatioSummary s = SummarizeRiskRatio(pairs, {});
  EXPECT_FALSE(s.nmac.value.has_value());
  EXPECT_FALSE(s.nmac.ci.has_value());
  EXPECT_EQ(s.nmac.undefined_resamples, 2000);
  EXPECT_EQ(*s.induced_share, 1.0);
  ASSERT_TRUE(s.loss_of_well_clear[1].value.has_value()) << "every unequipped run lost DO-365 WC";
  // One unequipped NMAC in 40 encounters: about a third of the resamples lack it, too
  // many for a 95 % interval's tails.
  std::vector<PairedOutcome> rare(40, Pair(false, false));
  rare[0] = Pair(false, true);
  const RiskRatioSummary r = SummarizeRiskRatio(rare, {});
  EXPECT_EQ(*r.nmac.value, 0.0);
  EXPECT_FALSE(r.nmac.ci.has_value());
  // P(no draw of it in 40) = (39/40)^40 = 0.363: 726 +- 21.5 of 2000 resamples (4 sigma).
  EXPECT_NEAR(r.nmac.undefined_resamples, 2000 * std::pow(39.0 / 40, 40), 86);
}

TEST(RiskRatioTest, TheSameSeedGivesTheSameIntervalAndAnotherSeedAnother) {
  std::vector<PairedOutcome> pairs;
  Rng rng(5);
  for (int i = 0; i < 300; ++i) pairs.push_back(Pair(rng.Uniform() < 0.1, rng.Uniform() < 0.3));
  BootstrapConfig b;
  b.seed = 42;
  const RiskRatioSummary a1 = SummarizeRiskRatio(pairs, b), a2 = SummarizeRiskRatio(pairs, b);
  EXPECT_EQ(a1.nmac.ci->low, a2.nmac.ci->low);
  EXPECT_EQ(a1.nmac.ci->high, a2.nmac.ci->high);
  b.seed = 43;
  const RiskRatioSummary c = SummarizeRiskRatio(pairs, b);
  EXPECT_NE(a1.nmac.ci->high, c.nmac.ci->high);
}

TEST(RiskRatioTest, BootstrapIntervalCoversTheTruthOnABernoulliPopulation) {
  // Unequipped NMAC with p 0.3; equipped NMAC with p 0.2 after an unequipped one and
  // 0.02 otherwise (induced): true risk ratio (0.3 * 0.2 + 0.7 * 0.02) / 0.3.
  constexpr double kTruth = (0.3 * 0.2 + 0.7 * 0.02) / 0.3;
  constexpr int kReps = 200, kEncounters = 400;
  Rng rng(2024);
  BootstrapConfig b;
  b.resamples = 500;
  int covered = 0;
  std::vector<PairedOutcome> pairs(kEncounters);
  for (int rep = 0; rep < kReps; ++rep) {
    for (PairedOutcome& p : pairs) {
      const bool uneq = rng.Uniform() < 0.3;
      const bool eq = rng.Uniform() < (uneq ? 0.2 : 0.02);
      p = {1, NmacOnly(eq), NmacOnly(uneq)};
    }
    b.seed = static_cast<uint64_t>(rep);
    const RiskRatioSummary s = SummarizeRiskRatio(pairs, b);
    ASSERT_TRUE(s.nmac.ci.has_value());
    if (s.nmac.ci->low <= kTruth && kTruth <= s.nmac.ci->high) ++covered;
  }
  EXPECT_GE(covered, 0.90 * kReps) << covered << " of " << kReps;
  EXPECT_LE(covered, kReps - 1) << "an interval that always covers is too wide to mean much";
}

TEST(RiskRatioTest, LeadTimeQuantilesAndMissedAlerts) {
  std::vector<PairedOutcome> pairs;
  // Ten encounters whose unequipped NMAC at t = 30 s had a corrective alert at
  // t = 30 - lead, lead 1..10 s; two more with the NMAC and no alert.
  for (int lead = 1; lead <= 10; ++lead) {
    const std::vector<AlertTime> alerts = {{"corrective", 30.0 - lead}};
    pairs.push_back({1, Outcome(false, false, false, std::nullopt, alerts),
                     Outcome(true, true, true, 30.0, alerts)});
  }
  pairs.push_back({1, Outcome(false, false, false), Outcome(true, true, true, 30.0)});
  pairs.push_back({1, Outcome(false, false, false), Outcome(true, false, false, 30.0)});
  const std::vector<double> probs = {0.0, 0.5, 0.9, 1.0};
  const std::vector<LeadTimeSummary> t = SummarizeLeadTimes(pairs, probs);
  ASSERT_EQ(t.size(), 3u);  // one level x (nmac, two volumes)
  EXPECT_EQ(t[0].level, "corrective");
  EXPECT_EQ(t[0].event, "nmac");
  EXPECT_EQ(t[0].count, 10);
  EXPECT_EQ(t[0].missed, 2);
  EXPECT_EQ(t[0].lead_s, (std::vector<double>{1, 5, 9, 10}));
  EXPECT_EQ(t[1].event, "astm_f3442");
  EXPECT_EQ(t[1].missed, 1);
  // Weights: the 10 s lead weighing as much as the nine others moves the median to 9 s...
  pairs[9].weight = 9;
  const std::vector<LeadTimeSummary> w = SummarizeLeadTimes(pairs, probs);
  EXPECT_EQ(w[0].lead_s[1], 9);
  EXPECT_EQ(w[0].weight, 18);
  const std::vector<double> bad = {1.5};
  EXPECT_THROW(SummarizeLeadTimes(pairs, bad), Error);
}

TEST(RiskRatioTest, BadInputIsAnError) {
  std::vector<PairedOutcome> pairs = {Pair(true, true)};
  EXPECT_THROW(SummarizeRiskRatio({}, {}), Error);
  pairs[0].weight = 0;
  EXPECT_THROW(SummarizeRiskRatio(pairs, {}), Error);
  pairs[0].weight = std::nan("");
  EXPECT_THROW(SummarizeRiskRatio(pairs, {}), Error);
  pairs[0].weight = std::numeric_limits<double>::infinity();
  EXPECT_THROW(SummarizeRiskRatio(pairs, {}), Error);
  pairs[0].weight = 1;
  BootstrapConfig b;
  b.confidence = 1;
  EXPECT_THROW(SummarizeRiskRatio(pairs, b), Error);
  b = {};
  b.resamples = 10;
  EXPECT_THROW(SummarizeRiskRatio(pairs, b), Error);
  pairs.push_back(Pair(true, true));
  pairs[1].unequipped.loss_of_well_clear.pop_back();
  EXPECT_THROW(SummarizeRiskRatio(pairs, {}), Error) << "volumes differ between encounters";
}

}  // namespace
}  // namespace daasim::daa
