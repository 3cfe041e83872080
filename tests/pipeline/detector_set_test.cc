// DetectorSet: the one place detectors are made and stepped. Concurrent stepping gives
// the same outputs as stepping one after the other; the set holds what it was asked for.
#include "daasim/pipeline/detector_set.h"

#include <gtest/gtest.h>

#include "daasim/core/rng.h"
#include "daasim/detector/cmo.h"
#include "daasim/pipeline/synthetic_sequence.h"

namespace daasim::pipeline {
namespace {

TEST(DetectorSetTest, ConcurrentSteppingMatchesSerialBitForBit) {
  DetectorSetConfig serial_config, concurrent_config;
  concurrent_config.concurrent = true;
  const detector::LikelihoodTable table = detector::LikelihoodTable::Default();
  DetectorSet serial(serial_config, table), concurrent(concurrent_config, table);
  ASSERT_EQ(serial.size(), 2);
  SyntheticSequenceConfig sc;
  sc.frames = 30;
  SyntheticSequence seq(sc);
  Image8 frame, cmo;
  int tracked = 0;
  for (int k = 0; seq.Next(&frame); ++k) {
    detector::Cmo(frame, &cmo, detector::CmoConfig{});
    serial.Step(cmo);
    concurrent.Step(cmo);
    for (int i = 0; i < 2; ++i) {
      const eval::Estimate a = serial.at(i).estimate(), b = concurrent.at(i).estimate();
      EXPECT_EQ(a.statistic, b.statistic) << serial.at(i).name() << " frame " << k;
      EXPECT_EQ(a.row, b.row);
      EXPECT_EQ(a.col, b.col);
      EXPECT_GE(concurrent.last_step_s(i), 0.0);
    }
    const PixelPos t = seq.TargetAt(k);
    const eval::Estimate v = serial.Find("viterbi")->estimate();
    tracked += std::abs(v.col - t.u) <= 2 && std::abs(v.row - t.v) <= 2;
  }
  // Not a constant: the filters really ran on the moving target.
  EXPECT_GT(tracked, 15);
}

// eval.viterbi_map nms scores D_max after non-maximum suppression: the target's peak
// survives it (it is a local maximum), the non-target mean can only fall, and the
// highest non-target value cannot rise.
TEST(DetectorSetTest, ViterbiNmsMapKeepsTheTargetPeakAndLowersTheBackground) {
  DetectorSetConfig config;
  config.hmm = false;
  DetectorSet set(config, detector::LikelihoodTable::Default());
  SyntheticSequenceConfig sc;
  sc.frames = 30;
  SyntheticSequence seq(sc);
  Image8 frame, cmo;
  eval::EvalConfig dmax, nms;
  nms.viterbi_map = eval::EvalConfig::ViterbiMap::kNms;
  int compared = 0;
  for (int k = 0; seq.Next(&frame); ++k) {
    detector::Cmo(frame, &cmo, detector::CmoConfig{});
    set.Step(cmo);
    if (k < 10) continue;
    eval::TruthSample truth;
    truth.frame = k;
    truth.centre = seq.TargetAt(k);
    truth.in_view = true;
    const eval::FrameScore a = set.at(0).Score(truth, dmax), b = set.at(0).Score(truth, nms);
    EXPECT_LT(b.p_n, a.p_n) << k;
    EXPECT_LE(b.p_f, a.p_f) << k;
    if (a.tracked) {
      EXPECT_EQ(b.target_peak, a.target_peak) << k;
      ++compared;
    }
  }
  EXPECT_GT(compared, 10);
}

TEST(DetectorSetTest, HoldsOnlyTheDetectorsAskedForWithTheirThresholds) {
  DetectorSetConfig c;
  c.hmm = false;
  c.viterbi_threshold = 7.5;
  DetectorSet set(c, detector::LikelihoodTable::Default());
  ASSERT_EQ(set.size(), 1);
  EXPECT_EQ(set.at(0).name(), "viterbi");
  EXPECT_EQ(set.at(0).threshold(), 7.5);
  EXPECT_EQ(set.Find("hmm"), nullptr);
}

// A bright blob of CMO content in the border a stabilising warp masks: with the mask it
// never yields a declaration, a false alarm or the highest non-target value; without it
// both detectors declare it (so the test can fail). An all-valid mask changes nothing.
TEST(DetectorSetTest, MaskedBorderNeverBecomesClutterAndAllValidEqualsNoMask) {
  const int w = 96, h = 72, border = 8;
  Image8 valid(w, h, 0);
  for (int r = border; r < h - border; ++r) {
    for (int c = border; c < w - border; ++c) valid.at(r, c) = 255;
  }
  const Image8 all(w, h, 255);
  const detector::LikelihoodTable table = detector::LikelihoodTable::Default();
  DetectorSetConfig config;
  DetectorSet masked(config, table), unmasked(config, table), plain(config, table),
      all_valid(config, table);
  eval::TruthSample truth;  // no target where the blob is: the blob is clutter
  truth.in_view = true;
  truth.centre = {48.0, 36.0};
  truth.half_extent_px = 1;
  const eval::EvalConfig ec;
  Rng rng(7);
  int unmasked_false_alarms = 0;
  for (int k = 0; k < 40; ++k) {
    Image8 cmo(w, h);
    for (size_t i = 0; i < cmo.size(); ++i)
      cmo.data()[i] = static_cast<uint8_t>(rng.UniformInt(0, 3));
    for (int r = 2; r <= 5; ++r) {
      for (int c = w - 6; c <= w - 3; ++c) cmo.at(r, c) = 120;  // inside the masked border
    }
    masked.Step(cmo, &valid);
    unmasked.Step(cmo);
    plain.Step(cmo);
    all_valid.Step(cmo, &all);
    for (int i = 0; i < masked.size(); ++i) {
      const eval::Estimate e = masked.at(i).estimate();
      ASSERT_NE(valid.at(e.row, e.col), 0) << masked.at(i).name() << " frame " << k;
      const eval::FrameScore s = masked.at(i).Score(truth, ec);
      ASSERT_FALSE(s.declared) << masked.at(i).name() << " frame " << k;
      ASSERT_FALSE(s.false_alarm);
      // The blob is not the highest non-target value: that is a valid pixel's.
      const eval::FrameScore u = unmasked.at(i).Score(truth, ec);
      if (k > 5) {
        ASSERT_LT(s.p_f, u.p_f) << masked.at(i).name() << " frame " << k;
      }
      unmasked_false_alarms += u.false_alarm;
      const eval::Estimate a = plain.at(i).estimate(), b = all_valid.at(i).estimate();
      ASSERT_EQ(a.statistic, b.statistic);
      ASSERT_EQ(a.row, b.row);
      ASSERT_EQ(a.col, b.col);
      const eval::FrameScore sa = plain.at(i).Score(truth, ec),
                             sb = all_valid.at(i).Score(truth, ec);
      ASSERT_EQ(sa.p_f, sb.p_f);
      ASSERT_EQ(sa.p_n, sb.p_n);
    }
  }
  EXPECT_GT(unmasked_false_alarms, 20);
}

}  // namespace
}  // namespace daasim::pipeline
