#include "daasim/airspace/correlated.h"

#include <gtest/gtest.h>

#include <cmath>
#include <map>

#include "daasim/core/error.h"
#include "daasim/core/units.h"

namespace daasim::airspace {
namespace {

constexpr int kSamples = 100000;

// Upper 0.1 % point of chi^2 with df degrees of freedom (Wilson-Hilferty; within 1 % for
// df >= 3): the tests fail a correct sampler with probability ~0.001 per statistic, and the
// seeds are fixed, so they pass or fail the same way every run.
double ChiSquareCritical(int df) {
  const double z = 3.0902, a = 2.0 / (9.0 * df);
  return df * std::pow(1 - a + z * std::sqrt(a), 3);
}

// Pearson's statistic of observed counts against probabilities (cells with p = 0 must
// stay empty).
void ExpectChiSquare(const std::vector<double>& p, const std::vector<int>& observed,
                     const char* what) {
  double chi2 = 0;
  int df = -1;
  for (size_t k = 0; k < p.size(); ++k) {
    if (p[k] == 0) {
      EXPECT_EQ(observed[k], 0) << what << " cell " << k;
      continue;
    }
    const double e = p[k] * kSamples;
    chi2 += (observed[k] - e) * (observed[k] - e) / e;
    ++df;
  }
  EXPECT_LT(chi2, ChiSquareCritical(df)) << what << " df " << df;
}

TEST(CorrelatedSampler, MarginalsMatchTheTables) {
  const CorrelatedSampler sampler(ReadShippedCorrelatedModel());
  const BayesNet& net = sampler.model().initial;
  // Exact: P(L) (root), P(A, L) = P(L) P(A | L), P(C_1, A, L) = P(A, L) P(C_1 | A, L).
  std::vector<double> pl, pa_l, pc;
  net.Probabilities(1, 0, 0, &pl);
  std::vector<double> p_al(20), p_cal(40);
  for (int l = 0; l < 5; ++l) {
    net.Probabilities(0, l, 0, &pa_l);
    for (int a = 0; a < 4; ++a) {
      p_al[a + 4 * l] = pl[l] * pa_l[a];
      net.Probabilities(4, a + 4 * l, 0, &pc);
      for (int c = 0; c < 2; ++c) p_cal[c + 2 * (a + 4 * l)] = p_al[a + 4 * l] * pc[c];
    }
  }
  std::vector<int> nl(5), nal(20), ncal(40);
  Rng rng(20261217);
  for (int i = 0; i < kSamples; ++i) {
    const CorrelatedEncounter e = sampler.Sample(rng);
    const std::vector<int>& b = e.initial_bins;
    ++nl[b[1]];
    ++nal[b[0] + 4 * b[1]];
    ++ncal[b[4] + 2 * (b[0] + 4 * b[1])];
    ASSERT_EQ(e.altitude_layer, b[1] + 1);
    ASSERT_EQ(static_cast<int>(e.airspace), b[0] + 1);
  }
  ExpectChiSquare(pl, nl, "L");
  ExpectChiSquare(p_al, nal, "A, L");
  ExpectChiSquare(p_cal, ncal, "C_1, A, L");
}

TEST(CorrelatedSampler, ValuesInTheirBinsAndSiUnits) {
  const CorrelatedSampler sampler(ReadShippedCorrelatedModel());
  Rng rng(7);
  for (int i = 0; i < 2000; ++i) {
    const CorrelatedEncounter e = sampler.Sample(rng);
    ASSERT_EQ(e.num_steps(), 50);
    const double layer_ft[] = {1000, 3000, 10000, 18000, 29000, 50000};
    EXPECT_GE(e.altitude_m, layer_ft[e.altitude_layer - 1] * kFoot_m);
    EXPECT_LT(e.altitude_m, layer_ft[e.altitude_layer] * kFoot_m);
    EXPECT_GE(e.hmd_m, 0);
    EXPECT_LE(e.hmd_m, 3 * 1852.0);
    EXPECT_LE(e.vmd_m, 6000 * kFoot_m);
    EXPECT_GE(e.beta_rad, DegToRad(30.0 * e.initial_bins[3]));
    EXPECT_LT(e.beta_rad, DegToRad(30.0 * (e.initial_bins[3] + 1)));
    for (const AircraftTrack& a : e.aircraft) {
      for (int k = 0; k < e.num_steps(); ++k) {
        EXPECT_GE(a.speed_mps[k], 50 * 1852.0 / 3600 - 1e-9);
        EXPECT_LE(a.speed_mps[k], 600 * 1852.0 / 3600 + 1e-9);
        EXPECT_LE(std::abs(a.vertical_rate_mps[k]), 5000 * kFoot_m / 60 + 1e-9);
        EXPECT_LE(std::abs(a.turn_rate_radps[k]), DegToRad(8.0) + 1e-12);
        EXPECT_EQ(a.accel_mps2[k], a.accel_mps2[0]);  // static in cor_v1
      }
    }
    // The zero bin of the vertical rate [-400, 400) ft/min gives exactly 0.
    if (e.initial_bins[10] == 4) {
      EXPECT_EQ(e.aircraft[0].vertical_rate_mps[0], 0);
    }
  }
}

TEST(CorrelatedSampler, SameSeedSameSamples) {
  const CorrelatedSampler sampler(ReadShippedCorrelatedModel());
  Rng a(99), b(99), c(100);
  bool any_differs = false;
  for (int i = 0; i < 50; ++i) {
    const CorrelatedEncounter x = sampler.Sample(a), y = sampler.Sample(b), z = sampler.Sample(c);
    EXPECT_EQ(x.initial_bins, y.initial_bins);
    EXPECT_EQ(x.hmd_m, y.hmd_m);
    EXPECT_EQ(x.altitude_m, y.altitude_m);
    for (int k = 0; k < 2; ++k) {
      EXPECT_EQ(x.aircraft[k].turn_rate_radps, y.aircraft[k].turn_rate_radps);
      EXPECT_EQ(x.aircraft[k].vertical_rate_mps, y.aircraft[k].vertical_rate_mps);
      EXPECT_EQ(x.aircraft[k].speed_mps, y.aircraft[k].speed_mps);
    }
    any_differs |= x.hmd_m != z.hmd_m;
  }
  EXPECT_TRUE(any_differs);
}

TEST(CorrelatedSampler, DynamicVariablesChangeOverTime) {
  const CorrelatedSampler sampler(ReadShippedCorrelatedModel());
  Rng rng(3);
  int changed = 0;
  for (int i = 0; i < 200; ++i) {
    const CorrelatedEncounter e = sampler.Sample(rng);
    for (int k = 1; k < e.num_steps(); ++k) {
      changed += e.aircraft[0].turn_rate_radps[k] != e.aircraft[0].turn_rate_radps[k - 1];
    }
  }
  EXPECT_GT(changed, 100);  // resampling and bin changes both happen
}

TEST(CorrelatedSampler, ImportanceWeightsAreUnbiased) {
  const BayesNetModel model = ReadShippedCorrelatedModel();
  CorrelatedSamplerOptions is;
  is.hmd.bin_factors = {30, 5, 1, 1};  // towards hmd < 500 ft (bin 0)
  is.vmd.bin_factors = {10, 6, 4, 2, 1, 1, 1, 1, 1, 1};
  const CorrelatedSampler plain(model), proposal(model, is);
  const double kHmd_m = 500 * kFoot_m;
  Rng r1(11), r2(12);
  double hits = 0, sum_w = 0, sum_wi = 0, sum_wi2 = 0;
  int proposed_hits = 0;
  for (int i = 0; i < kSamples; ++i) {
    hits += plain.Sample(r1).hmd_m < kHmd_m;
    const CorrelatedEncounter e = proposal.Sample(r2);
    ASSERT_GT(e.weight, 0);
    ASSERT_TRUE(std::isfinite(e.weight));
    const double wi = e.weight * (e.hmd_m < kHmd_m);
    proposed_hits += e.hmd_m < kHmd_m;
    sum_w += e.weight;
    sum_wi += wi;
    sum_wi2 += wi * wi;
  }
  const double p_plain = hits / kSamples, p_is = sum_wi / kSamples;
  const double se_plain = std::sqrt(p_plain * (1 - p_plain) / kSamples);
  const double se_is = std::sqrt((sum_wi2 / kSamples - p_is * p_is) / kSamples);
  EXPECT_NEAR(p_is, p_plain, 4 * std::hypot(se_plain, se_is));
  EXPECT_NEAR(sum_w / kSamples, 1.0, 0.02);
  EXPECT_GT(proposed_hits, 5 * hits);  // the proposal does sample small misses more often
  EXPECT_LT(se_is, se_plain);          // and estimates their probability better
}

TEST(CorrelatedSampler, RejectsUndefinedWeights) {
  const BayesNetModel model = ReadShippedCorrelatedModel();
  CorrelatedSamplerOptions o;
  o.hmd.bin_factors = {1, 0, 1, 1};
  EXPECT_THROW(CorrelatedSampler(model, o), Error);
  o.hmd.bin_factors = {1, 1, 1};
  EXPECT_THROW(CorrelatedSampler(model, o), Error);
  o.hmd.bin_factors = {1, 1, 1, std::nan("")};
  EXPECT_THROW(CorrelatedSampler(model, o), Error);
  o = {};
  o.cpa_step = 50;
  EXPECT_THROW(CorrelatedSampler(model, o), Error);
}

}  // namespace
}  // namespace daasim::airspace
