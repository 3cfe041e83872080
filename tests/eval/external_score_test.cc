#include "daasim/eval/external_score.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "daasim/core/error.h"
#include "daasim/eval/detection_window.h"

namespace daasim::eval {
namespace {

using ::testing::HasSubstr;

// 14 frames in view at (100, 50), ranges 1400, 1300, ... m, TTI 14, 13, ... s, 10 Hz,
// half-extent 1.41 px (a 2x2 box).
std::vector<TruthSample> Truth() {
  std::vector<TruthSample> t(14);
  for (int f = 0; f < 14; ++f) {
    t[f].frame = f;
    t[f].t_s = 0.1 * f;
    t[f].centre = {100, 50};
    t[f].half_extent_px = 0.5 * std::sqrt(8.0);
    t[f].in_view = true;
    t[f].range_m = 1400.0 - 100 * f;
    t[f].time_to_impact_s = 14.0 - f;
  }
  return t;
}

// The target (score 5) in every frame but 1; false alarms of 6 in frame 3 and 4 in frame
// 12; a detection 3 px off the centre in frame 2 (outside max(2, 1.41) px), score 1.
std::vector<std::vector<Detection>> Detections() {
  std::vector<std::vector<Detection>> d(14);
  for (int f = 0; f < 14; ++f) {
    if (f != 1) d[f].push_back({100.4, 50.6, 5});
  }
  d[3].push_back({10, 10, 6});
  d[12].push_back({300, 10, 4});
  d[2].push_back({103, 50, 1});
  return d;
}

TEST(ScoreDetectionsTest, HandComputedWindowThresholdAndEncounters) {
  const auto truth = Truth();
  const auto dets = Detections();
  ExternalScoreConfig c;
  c.window = 4;
  c.encounter_range_m = 1000;
  c.encounter_hits = 2;
  // W = 4: windows ending at 3, 4 hold frame 1 (no target), those ending at 5, 6 frame
  // 3's 6 > 5; the first clean window is 4..7 -> frame 7, thresholds in [-inf, 5).
  ExternalScore r = ScoreDetections(truth, dets, 10, c);
  EXPECT_EQ(r.frames, 14);
  EXPECT_EQ(r.detections, 16);
  EXPECT_TRUE(r.consistent);
  EXPECT_EQ(r.detection_frame, 7);
  EXPECT_EQ(r.detection_range_m, 700);
  EXPECT_EQ(r.detection_tti_s, 7);
  EXPECT_EQ(r.threshold_low, -INFINITY);
  EXPECT_EQ(r.threshold_high, 5);
  // The lowest threshold with no false alarm: 6, above every target score.
  EXPECT_EQ(r.threshold, 6);
  EXPECT_EQ(r.false_alarms, 0);
  EXPECT_EQ(r.operational_frame, -1);
  EXPECT_TRUE(std::isnan(r.operational_range_m));
  ASSERT_EQ(r.encounters.size(), 1u);
  EXPECT_EQ(r.encounters[0].first_frame, 4);
  EXPECT_EQ(r.encounters[0].last_frame, 13);
  EXPECT_FALSE(r.encounters[0].detected);
  EXPECT_EQ(r.encounter_detection_rate, 0);
  EXPECT_NEAR(r.tracking_fraction, 12.0 / 14.0, 1e-12);
  // At 4.5: one false alarm (frame 3), operational detection at frame 5 (2, 3, 4, 5
  // declared), the encounter detected at its second declared frame.
  c.threshold = 4.5;
  r = ScoreDetections(truth, dets, 10, c);
  EXPECT_EQ(r.false_alarms, 1);
  EXPECT_NEAR(r.false_alarms_per_hour, 1 / (1.4 / 3600), 1e-6);
  EXPECT_EQ(r.operational_frame, 5);
  EXPECT_EQ(r.operational_range_m, 900);
  EXPECT_TRUE(r.encounters[0].detected);
  EXPECT_EQ(r.encounters[0].detection_frame, 5);
  EXPECT_EQ(r.encounter_detection_rate, 1);
  // Centre matching with a radius below the 0.72 px offset: the target is never matched.
  c.match_extent = false;
  c.radius_px = 0.5;
  r = ScoreDetections(truth, dets, 10, c);
  EXPECT_FALSE(r.consistent);
  EXPECT_TRUE(std::isnan(r.detection_range_m));
  EXPECT_EQ(r.tracking_fraction, 0);
}

// Both scorers use one DetectionWindow: per-frame target peaks and clutter maxima given
// to RunScorer as frame scores and to ScoreDetections as two detections per frame give
// the same consistent and operational detection.
TEST(ScoreDetectionsTest, AgreesWithRunScorerOnTheSameFrames) {
  const std::vector<double> target = {5, 5, 0.5, 5, 5, 5, 5, 5, 5, 1, 5, 5, 5, 5};
  const std::vector<double> clutter = {1, 1, 1, 1, 6, 1, 1, 1, 1, 1, 1, 1, 1, 1};
  const auto truth = Truth();
  EvalConfig ec;
  ec.consistent_frames = 3;
  RunScorer scorer(ec);
  std::vector<std::vector<Detection>> dets(truth.size());
  for (size_t f = 0; f < truth.size(); ++f) {
    FrameScore s;
    s.in_view = true;
    s.target_peak = target[f];
    s.p_f = s.non_target_peak = clutter[f];
    s.declared = target[f] > 4.5;
    s.on_target = true;
    scorer.Add(truth[f], s);
    dets[f] = {{100, 50, target[f]}, {10, 10, clutter[f]}};
  }
  ExternalScoreConfig c;
  c.window = 3;
  c.threshold = 4.5;
  const ExternalScore r = ScoreDetections(truth, dets, 10, c);
  const RunSummary& s = scorer.summary();
  ASSERT_TRUE(s.consistent_detection);
  EXPECT_EQ(s.detection_frame, 7);  // 5, 6, 7: the first 3 frames with target > clutter
  EXPECT_EQ(r.detection_frame, s.detection_frame);
  EXPECT_EQ(r.detection_range_m, s.detection_range_m);
  EXPECT_EQ(r.detection_tti_s, s.detection_tti_s);
  EXPECT_EQ(r.threshold_low, 1);
  EXPECT_EQ(r.threshold_high, 5);
  EXPECT_EQ(s.operational_detection_frame, 5);  // 3, 4, 5 declared
  EXPECT_EQ(r.operational_frame, s.operational_detection_frame);
}

TEST(DetectionWindowTest, ReportsOnlyTheFirstOfEachDetection) {
  DetectionWindow w(2);
  EXPECT_FALSE(w.Add({5, 1, true, true, 10}).consistent);  // window not full
  auto e = w.Add({4, 2, true, true, 20});
  ASSERT_TRUE(e.consistent);
  EXPECT_EQ(e.consistent->min_target, 4);
  EXPECT_EQ(e.consistent->max_non_target, 2);
  EXPECT_EQ(e.consistent->mean_delta_dsnr_db, 15);
  EXPECT_TRUE(e.operational);
  e = w.Add({9, 1, true, true, 0});
  EXPECT_FALSE(e.consistent);
  EXPECT_FALSE(e.operational);
  // Out of view or nothing on the target: no consistent detection.
  DetectionWindow v(1);
  EXPECT_FALSE(v.Add({5, 1, false, false}).consistent);
  EXPECT_FALSE(v.Add({DetectionWindow::kNone, DetectionWindow::kNone, true, false}).consistent);
  EXPECT_TRUE(v.Add({5, 5 - 1e-9, true, false}).consistent);
  EXPECT_THROW(DetectionWindow(0), Error);
}

std::string CsvError(const std::string& text) {
  const auto truth = Truth();
  try {
    ParseDetectionsCsv(text, "d.csv", truth, 1);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(ParseDetectionsCsvTest, RowsGoToTheirTruthFrame) {
  const auto truth = Truth();
  const DetectionsTable t = ParseDetectionsCsv(
      "frame,x,y,score\r\n\n 3 , 1.5,\t2,-7\r\n13,0,0,1e3\n3,4,5,6", "d.csv", truth, 1);
  EXPECT_EQ(t.rows, 3);
  ASSERT_EQ(t.per_frame.size(), 14u);
  ASSERT_EQ(t.per_frame[3].size(), 2u);
  EXPECT_EQ(t.per_frame[3][0].x, 1.5);
  EXPECT_EQ(t.per_frame[3][0].y, 2);
  EXPECT_EQ(t.per_frame[3][0].score, -7);
  EXPECT_EQ(t.per_frame[3][1].score, 6);
  EXPECT_EQ(t.per_frame[13][0].score, 1000);
  EXPECT_EQ(ParseDetectionsCsv("frame,x,y,score\n", "d.csv", truth, 1).rows, 0);
}

TEST(ParseDetectionsCsvTest, BadRowsNameFileAndLine) {
  using namespace std::string_literals;
  EXPECT_EQ(CsvError(""), "d.csv: empty file: expected the header frame,x,y,score");
  EXPECT_EQ(CsvError("\n\n"), "d.csv: empty file: expected the header frame,x,y,score");
  EXPECT_EQ(CsvError("frame,x,y\n"), "d.csv:1: header must be frame,x,y,score (got frame,x,y)");
  EXPECT_EQ(CsvError("frame,x,y,score\n\n1,2,3\n"),
            "d.csv:3: expected 4 columns frame,x,y,score (got 1,2,3)");
  EXPECT_EQ(CsvError("frame,x,y,score\n1,2,3,4,\n"),
            "d.csv:2: expected 4 columns frame,x,y,score (got 1,2,3,4,)");
  EXPECT_EQ(CsvError("frame,x,y,score\n1x,2,3,4\n"), "d.csv:2: frame must be an integer (got 1x)");
  EXPECT_EQ(CsvError("frame,x,y,score\n1,2,inf,4\n"),
            "d.csv:2: y must be a finite number (got inf)");
  EXPECT_EQ(CsvError("frame,x,y,score\n1,2,3,\n"), "d.csv:2: score must be a finite number");
  EXPECT_EQ(CsvError("frame,x,y,score\n14,2,3,4\n"),
            "d.csv:2: frame not in the exported truth (frames 0..13 every 1) (got 14)");
  EXPECT_EQ(CsvError("frame,x,y,score\n99999999999999999999,2,3,4\n"),
            "d.csv:2: frame not in the exported truth (frames 0..13 every 1) (got "
            "99999999999999999999)");
  // strtod stopped at the NUL: "1<NUL>junk" read as 1 and the row was accepted.
  EXPECT_EQ(CsvError("frame,x,y,score\n0,1\0junk,2,3\n"s), "d.csv:2: NUL byte in the line");
  EXPECT_EQ(CsvError("frame,x,y,score\0\n"s), "d.csv:1: NUL byte in the line");
}

TEST(UnmetRequirementsTest, OneLinePerRequirementNotMet) {
  ExternalScore r;
  r.consistent = true;
  r.detection_range_m = 350.25;
  r.detection_tti_s = 7.5;
  r.false_alarms_per_hour = 10;
  r.encounter_detection_rate = kNoFigure;
  ScoreRequirements q;
  EXPECT_EQ(q.count(), 0);
  EXPECT_TRUE(UnmetRequirements(r, q).empty());
  q.min_detection_range_m = 400;
  q.min_time_to_impact_s = 7;
  q.max_false_alarms_per_hour = 5;
  q.min_encounter_detection_rate = 0.5;
  EXPECT_EQ(q.count(), 4);
  EXPECT_THAT(UnmetRequirements(r, q),
              ::testing::ElementsAre(
                  "detection range at zero false alarms 350.2 m < 400 m (--min-detection-range)",
                  "false alarms per hour 10 > 5 (--max-false-alarms-per-hour)",
                  "encounter detection rate none (no encounter) < 0.5 "
                  "(--min-encounter-detection-rate)"));
  r.consistent = false;
  EXPECT_EQ(UnmetRequirements(r, q)[1],
            "time to impact at detection none (no consistent detection) s < 7 s "
            "(--min-time-to-impact)");
}

}  // namespace
}  // namespace daasim::eval
