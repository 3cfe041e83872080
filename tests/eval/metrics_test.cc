#include "daasim/eval/metrics.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "daasim/core/error.h"

namespace daasim::eval {
namespace {

TruthSample TruthAt(double u, double v, int frame = 0) {
  TruthSample t;
  t.frame = frame;
  t.t_s = frame / 15.0;
  t.centre = {u, v};
  t.in_view = true;
  t.range_m = 2000 - 10.0 * frame;
  t.time_to_impact_s = t.range_m / 50.0;
  return t;
}

TEST(ScoreFrameTest, DsnrMatchesHandComputation) {
  // 10x10 map of 1s; target disc (radius 1 around (4,4): 5 pixels) at 100; one false peak 10.
  ImageF map(10, 10, 1.0f);
  map.at(4, 4) = 100;
  map.at(3, 4) = map.at(5, 4) = map.at(4, 3) = map.at(4, 5) = 100;
  map.at(8, 1) = 10;
  EvalConfig config;
  config.target_radius_min_px = 1.0;
  const FrameScore s = ScoreFrame(map, TruthAt(4, 4), {5.0, 4, 5}, 2.0, config);
  const double p_t = 100, p_n = (94 * 1.0 + 10) / 95, p_f = 10;  // 95 non-target pixels
  EXPECT_DOUBLE_EQ(s.p_t, p_t);
  EXPECT_NEAR(s.p_n, p_n, 1e-12);
  EXPECT_DOUBLE_EQ(s.p_f, p_f);
  EXPECT_NEAR(s.tdsnr_db, 20 * std::log10(p_t / p_n), 1e-9);
  EXPECT_NEAR(s.fdsnr_db, 20 * std::log10(p_f / p_n), 1e-9);
  EXPECT_NEAR(s.delta_dsnr_db, 20.0, 1e-9);  // 20 log10(100/10)
  EXPECT_TRUE(s.tracked);
  EXPECT_TRUE(s.declared);
  EXPECT_FALSE(s.false_alarm);
  EXPECT_DOUBLE_EQ(s.error_px, 1.0);
}

// target_value = peak (the default): P_T is the largest target pixel; mean: their mean.
// P_N, P_F and everything else stay as they are.
TEST(ScoreFrameTest, PeakTargetValueUsesTheLargestTargetPixel) {
  EXPECT_EQ(EvalConfig{}.target_value, EvalConfig::TargetValue::kPeak);
  ImageF map(10, 10, 1.0f);
  map.at(4, 4) = 100;  // the target disc (radius 1 around (4,4)): 100, 40, 40, 40, 40
  map.at(3, 4) = map.at(5, 4) = map.at(4, 3) = map.at(4, 5) = 40;
  map.at(8, 1) = 10;
  EvalConfig config;
  config.target_radius_min_px = 1.0;
  config.target_value = EvalConfig::TargetValue::kMean;
  const FrameScore mean = ScoreFrame(map, TruthAt(4, 4), {5.0, 4, 4}, 2.0, config);
  config.target_value = EvalConfig::TargetValue::kPeak;
  const FrameScore peak = ScoreFrame(map, TruthAt(4, 4), {5.0, 4, 4}, 2.0, config);
  EXPECT_DOUBLE_EQ(mean.p_t, 52.0);  // (100 + 4·40) / 5
  EXPECT_DOUBLE_EQ(peak.p_t, 100.0);
  EXPECT_DOUBLE_EQ(peak.p_n, mean.p_n);
  EXPECT_DOUBLE_EQ(peak.p_f, 10.0);
  EXPECT_NEAR(peak.delta_dsnr_db, 20.0, 1e-9);  // 20 log10(100 / 10)
  EXPECT_NEAR(peak.tdsnr_db - mean.tdsnr_db, 20 * std::log10(100.0 / 52.0), 1e-9);
}

// min_value (the HMM's uniform reference): values below it count as it in P_T, P_N and
// P_F, with and without the per-row sums; the detection window's raw maxima are kept.
TEST(ScoreFrameTest, MinValueClipsPValuesButNotTheRawMaxima) {
  ImageF map(10, 10, 1e-9f);  // a "floor" far below the reference 0.01
  map.at(4, 4) = 0.5f;
  map.at(8, 1) = 0.001f;  // the highest non-target value, below the reference
  map.at(8, 8) = 0.2f;    // a second row with a value above it
  EvalConfig config;
  config.target_radius_min_px = 1.0;
  std::vector<double> sums, maxima;
  for (int r = 0; r < 10; ++r) {
    double sum = 0, mx = 0;
    for (int c = 0; c < 10; ++c) {
      sum += map.at(r, c);
      mx = std::max<double>(mx, map.at(r, c));
    }
    sums.push_back(sum);
    maxima.push_back(mx);
  }
  for (bool rows : {false, true}) {
    ScoredMap<float> m{map, 1.0};
    if (rows) {
      m.row_sum = sums;
      m.row_max = maxima;
    }
    m.min_value = 0.01;
    const FrameScore s = ScoreFrame(m, TruthAt(4, 4), {5.0, 4, 4}, 2.0, config);
    // 95 non-target pixels: 0.2 and 94 clipped to 0.01.
    EXPECT_NEAR(s.p_n, (0.2 + 94 * 0.01) / 95, 1e-7) << rows;
    EXPECT_NEAR(s.p_f, 0.2, 1e-7);
    EXPECT_NEAR(s.p_t, 0.5, 1e-7);
    EXPECT_NEAR(s.non_target_peak, 0.2, 1e-7);
    map.at(8, 8) = 1e-9f;  // now every non-target value is below the reference
    if (rows) maxima[8] = 0.001;
    const FrameScore t = ScoreFrame(m, TruthAt(4, 4), {5.0, 4, 4}, 2.0, config);
    EXPECT_NEAR(t.p_f, 0.01, 1e-9) << rows;
    EXPECT_NEAR(t.non_target_peak, 0.001, 1e-9) << rows;
    EXPECT_NEAR(t.delta_dsnr_db, 20 * std::log10(0.5 / 0.01), 1e-5);
    map.at(8, 8) = 0.2f;
    if (rows) maxima[8] = 0.2;
  }
}

// The Viterbi state is scored as uint16 with its scale (1/256): the same figures as the
// float map of grey levels, up to the order of the sums.
TEST(ScoreFrameTest, FixedPointMapScoresLikeItsFloatCopy) {
  ImageT<uint16_t> state(37, 29);
  ImageF grey(37, 29);
  uint32_t x = 12345;
  for (size_t n = 0; n < state.size(); ++n) {
    x = x * 1103515245u + 12345u;
    state.data()[n] = static_cast<uint16_t>((x >> 8) % 65281);
    grey.data()[n] = state.data()[n] / 256.0f;
  }
  state.at(10, 12) = 65280;  // the target's peak
  grey.at(10, 12) = 255.0f;
  EvalConfig config;
  for (const TruthSample& truth : {TruthAt(12, 10), TruthAt(0.4, 28.6), TruthAt(-50, -50)}) {
    const FrameScore f = ScoreFrame(grey, truth, {30.0, 10, 12}, 20.0, config);
    const FrameScore q =
        ScoreFrame(ScoredMap<uint16_t>{state, 1.0 / 256}, truth, {30.0, 10, 12}, 20.0, config);
    EXPECT_NEAR(q.p_t, f.p_t, 1e-9 * f.p_t);
    EXPECT_NEAR(q.p_n, f.p_n, 1e-6 * f.p_n);  // the float path sums rows in float
    EXPECT_DOUBLE_EQ(q.p_f, f.p_f);
    EXPECT_DOUBLE_EQ(q.target_peak, f.target_peak);
    EXPECT_NEAR(q.delta_dsnr_db, f.delta_dsnr_db, 1e-5);
    EXPECT_EQ(q.tracked, f.tracked);
    EXPECT_EQ(q.false_alarm, f.false_alarm);
    // A float map with a scale (the HMM's unnormalised posterior and 1/mass).
    ImageF four = grey;
    for (size_t n = 0; n < four.size(); ++n) four.data()[n] *= 4;
    const FrameScore g =
        ScoreFrame(ScoredMap<float>{four, 0.25}, truth, {30.0, 10, 12}, 20.0, config);
    EXPECT_NEAR(g.p_t, f.p_t, 1e-9 * f.p_t);
    EXPECT_NEAR(g.p_n, f.p_n, 1e-6 * f.p_n);
    EXPECT_DOUBLE_EQ(g.p_f, f.p_f);
    // With the producer's row sums and maxima only the target's rows are read: poison
    // the others in a copy and the score stays the same.
    std::vector<double> sums(state.height()), maxima(state.height());
    for (int r = 0; r < state.height(); ++r) {
      for (int c = 0; c < state.width(); ++c) {
        sums[r] += state.at(r, c);
        maxima[r] = std::max<double>(maxima[r], state.at(r, c));
      }
    }
    ImageT<uint16_t> poisoned = state;
    for (int r = 0; r < poisoned.height(); ++r) {
      if (truth.in_view && std::abs(r - truth.centre.v) <= config.target_radius_min_px + 1)
        continue;
      for (int c = 0; c < poisoned.width(); ++c) poisoned.at(r, c) = 65535;
    }
    const FrameScore rows = ScoreFrame(ScoredMap<uint16_t>{poisoned, 1.0 / 256, sums, maxima},
                                       truth, {30.0, 10, 12}, 20.0, config);
    EXPECT_NEAR(rows.p_t, q.p_t, 1e-12 * q.p_t);
    EXPECT_NEAR(rows.p_n, q.p_n, 1e-12 * q.p_n);
    EXPECT_DOUBLE_EQ(rows.p_f, q.p_f);
  }
  EXPECT_THROW(ScoreFrame(ScoredMap<float>{grey, 0.0}, TruthAt(1, 1), {}, 1.0, config), Error);
  const std::vector<double> short_rows(3, 0.0);
  EXPECT_THROW(ScoreFrame(ScoredMap<float>{grey, 1.0, short_rows, short_rows}, TruthAt(1, 1), {},
                          1.0, config),
               Error);
}

TEST(ScoreFrameTest, FarEstimateIsAFalseAlarmAndZeroMapIsFinite) {
  ImageF map(8, 8, 0.0f);
  const FrameScore s = ScoreFrame(map, TruthAt(2, 2), {9.0, 7, 7}, 1.0, {});
  EXPECT_FALSE(s.tracked);
  EXPECT_TRUE(s.false_alarm);
  EXPECT_TRUE(std::isfinite(s.tdsnr_db));
  EXPECT_DOUBLE_EQ(s.delta_dsnr_db, 0.0);
}

TEST(ScoreFrameTest, DeclarationOnALargeTargetIsNotAFalseAlarm) {
  ImageF map(40, 40, 0.0f);
  TruthSample t = TruthAt(20, 20);
  t.half_extent_px = 8;  // a 16 px aircraft: the estimate lands on its wing, 6 px out
  const FrameScore on_wing = ScoreFrame(map, t, {9.0, 20, 26}, 1.0, {});
  EXPECT_FALSE(on_wing.tracked);  // the paper's 2 px rule
  EXPECT_TRUE(on_wing.on_target);
  EXPECT_FALSE(on_wing.false_alarm);
  const FrameScore beside = ScoreFrame(map, t, {9.0, 20, 29}, 1.0, {});  // 9 px: off it
  EXPECT_FALSE(beside.on_target);
  EXPECT_TRUE(beside.false_alarm);
  t.half_extent_px = 0.5;  // a point target: the 2 px radius still applies
  EXPECT_TRUE(ScoreFrame(map, t, {9.0, 21, 21}, 1.0, {}).on_target);
  t.in_view = false;
  EXPECT_TRUE(ScoreFrame(map, t, {9.0, 20, 20}, 1.0, {}).false_alarm);
}

TEST(ScoreFrameTest, TargetFootprintGrowsWithProjectedExtent) {
  ImageF map(20, 20, 1.0f);
  map.at(10, 14) = 50;  // 4 px from the centre
  TruthSample t = TruthAt(10, 10);
  EvalConfig config;
  EXPECT_DOUBLE_EQ(ScoreFrame(map, t, {}, 0, config).p_f, 50);  // outside a 2 px disc
  t.half_extent_px = 5;
  EXPECT_DOUBLE_EQ(ScoreFrame(map, t, {}, 0, config).p_f, 1);  // inside a 5 px disc
}

TEST(RunScorerTest, ConsistentDetectionNeedsTheFullWindowWithoutFalseAlarms) {
  EvalConfig config;  // W = 10
  RunScorer scorer(config);
  for (int k = 0; k < 40; ++k) {
    FrameScore s;
    s.in_view = true;
    // Target peak below the false peak until frame 15, except a lucky frame 5.
    s.target_peak = (k >= 15 || k == 5) ? 9.0 : 3.0;
    s.p_f = s.non_target_peak = 4.0;
    s.delta_dsnr_db = 20 * std::log10(s.target_peak / s.p_f);
    s.tracked = k >= 15;
    s.on_target = s.tracked;
    s.declared = k >= 12;
    s.false_alarm = s.declared && !s.on_target;
    scorer.Add(TruthAt(0, 0, k), s);
  }
  const RunSummary& r = scorer.summary();
  ASSERT_TRUE(r.consistent_detection);
  EXPECT_EQ(r.detection_frame, 24);  // window 15..24
  EXPECT_DOUBLE_EQ(r.detection_range_m, 2000 - 240.0);
  EXPECT_NEAR(r.detection_delta_dsnr_db, 20 * std::log10(9.0 / 4.0), 1e-12);
  EXPECT_DOUBLE_EQ(r.detection_tti_s, (2000 - 240.0) / 50);
  EXPECT_TRUE(r.meets_12_5s_rule);
  EXPECT_EQ(r.operational_detection_frame, 24);
  EXPECT_EQ(r.false_alarms, 3);  // frames 12, 13, 14
  EXPECT_DOUBLE_EQ(r.tracking_fraction, 25.0 / 40.0);
}

TEST(RunScorerTest, NoDetectionWhenTargetNeverBeatsClutter) {
  RunScorer scorer;
  for (int k = 0; k < 30; ++k) {
    FrameScore s;
    s.in_view = true;
    s.target_peak = 1;
    s.p_f = s.non_target_peak = 2;
    scorer.Add(TruthAt(0, 0, k), s);
  }
  EXPECT_FALSE(scorer.summary().consistent_detection);
  EXPECT_EQ(scorer.summary().detection_frame, -1);
}

TEST(RuleOfThumbTest, PaperTablesAgreeWithTheRule) {
  // Table I (HMM): low 32.13 dB is the baseline.
  EXPECT_TRUE(RuleOfThumbPredictsSuccess(30.19, 32.13));    // moderate, success periods
  EXPECT_FALSE(RuleOfThumbPredictsSuccess(-96.71, 32.13));  // moderate, fail periods
  EXPECT_FALSE(RuleOfThumbPredictsSuccess(-93.21, 32.13));  // extreme
  // Table II (Viterbi): low 2.92 dB.
  EXPECT_TRUE(RuleOfThumbPredictsSuccess(3.03, 2.92));
  EXPECT_FALSE(RuleOfThumbPredictsSuccess(0.40, 2.92));
}

TEST(EvalConfigTest, RejectsBadValues) {
  EvalConfig c;
  c.consistent_frames = 0;
  EXPECT_THROW(c.Validate(), Error);
  c = {};
  c.track_radius_px = NAN;
  EXPECT_THROW(c.Validate(), Error);
}

}  // namespace
}  // namespace daasim::eval
