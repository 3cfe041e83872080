// DetectorSet: the one place detectors are made and stepped. Concurrent stepping gives
// the same outputs as stepping one after the other; the set holds what it was asked for.
#include "daasim/pipeline/detector_set.h"

#include <gtest/gtest.h>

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

}  // namespace
}  // namespace daasim::pipeline
