// Several objects per frame: a declaration on a bird is a false alarm, on another aircraft
// a detection of that aircraft; with the intruder alone every figure is what it was.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cmath>
#include <vector>

#include "daasim/eval/external_score.h"
#include "daasim/eval/metrics.h"

namespace daasim::eval {
namespace {

TruthSample Frame(int frame, bool with_others) {
  TruthSample t;
  t.frame = frame;
  t.t_s = frame / 15.0;
  t.centre = {100, 100};
  t.half_extent_px = 1;
  t.in_view = true;
  t.range_m = 2000 - 10.0 * frame;
  t.time_to_impact_s = t.range_m / 50;
  if (with_others) {
    t.others.push_back({7, false, {300, 120}, 3, true, 1500.0 - frame});  // aircraft 7
    t.others.push_back({1000, true, {200, 50}, 0.5, true, 300});          // a bird
  }
  return t;
}

FrameScore Declared(const TruthSample& t, double u, double v) {
  const ImageF map(400, 200, 0.0f);
  EvalConfig config;
  return ScoreFrame(map, t, {5.0, static_cast<int>(v), static_cast<int>(u)}, 1.0, config);
}

TEST(ObjectScoring, DeclarationOnABirdIsAFalseAlarmOnAnAircraftADetection) {
  const TruthSample t = Frame(0, true);
  const FrameScore bird = Declared(t, 201, 50);
  EXPECT_TRUE(bird.false_alarm);
  EXPECT_TRUE(bird.on_bird);
  EXPECT_EQ(bird.object_id, 1000);
  EXPECT_FALSE(bird.on_target);
  const FrameScore plane = Declared(t, 302, 121);
  EXPECT_FALSE(plane.false_alarm);
  EXPECT_FALSE(plane.on_bird);
  EXPECT_EQ(plane.object_id, 7);
  EXPECT_FALSE(plane.on_target);
  const FrameScore intruder = Declared(t, 101, 100);
  EXPECT_TRUE(intruder.on_target);
  EXPECT_EQ(intruder.object_id, -1);
  const FrameScore nothing = Declared(t, 250, 150);
  EXPECT_TRUE(nothing.false_alarm);
  EXPECT_FALSE(nothing.on_bird);
  // Without the further objects, the same declarations score as before: both false alarms.
  EXPECT_TRUE(Declared(Frame(0, false), 201, 50).false_alarm);
  EXPECT_TRUE(Declared(Frame(0, false), 302, 121).false_alarm);
}

TEST(ObjectScoring, RunScorerCountsPerAircraftAndBirdFalseAlarms) {
  RunScorer with, without;
  // Frames 0-4 on the bird, 5-9 on aircraft 7, 10-19 on the intruder.
  for (int k = 0; k < 20; ++k) {
    const double u = k < 5 ? 200 : k < 10 ? 300 : 100, v = k < 5 ? 50 : k < 10 ? 120 : 100;
    const TruthSample a = Frame(k, true), b = Frame(k, false);
    with.Add(a, Declared(a, u, v));
    without.Add(b, Declared(b, u, v));
  }
  const RunSummary& s = with.summary();
  EXPECT_EQ(s.false_alarms, 5);
  EXPECT_EQ(s.bird_false_alarms, 5);
  ASSERT_EQ(s.aircraft.size(), 2u);
  EXPECT_EQ(s.aircraft[0].id, 1);
  EXPECT_EQ(s.aircraft[0].declared_frames, 10);
  EXPECT_EQ(s.aircraft[0].first_detection_frame, 10);
  EXPECT_DOUBLE_EQ(s.aircraft[0].first_detection_range_m, 1900);
  EXPECT_EQ(s.aircraft[1].id, 7);
  EXPECT_EQ(s.aircraft[1].frames_in_view, 20);
  EXPECT_EQ(s.aircraft[1].declared_frames, 5);
  EXPECT_EQ(s.aircraft[1].first_detection_frame, 5);
  EXPECT_DOUBLE_EQ(s.aircraft[1].first_detection_range_m, 1495);
  // The intruder's own figures are those of the run without the others.
  EXPECT_EQ(without.summary().false_alarms, 10);
  EXPECT_TRUE(without.summary().aircraft.empty());
  EXPECT_EQ(s.operational_detection_frame, without.summary().operational_detection_frame);
  EXPECT_EQ(s.tracking_fraction, without.summary().tracking_fraction);
}

// A level camera looking along world y whose principal point is at row `row`: with the
// horizon at 0 elevation, the rows above `row` see sky.
HorizonGeometry HorizonAtRow(double row) {
  HorizonGeometry g;
  g.known = true;
  g.camera = {.fx = 500, .fy = 500, .cx = 200, .cy = row, .lens = {}};
  // Columns: the camera's x (right), y (down), z (forward) in the world (z up).
  g.R_WC << 1, 0, 0,  //
      0, 0, 1,        //
      0, -1, 0;
  return g;
}

TEST(AboveHorizon, TheRayThroughAPixelAgainstTheHorizonElevation) {
  HorizonGeometry g = HorizonAtRow(120);
  EXPECT_TRUE(AboveHorizon(g, 10, 119.9));
  EXPECT_FALSE(AboveHorizon(g, 10, 120));  // on the horizon: not above
  EXPECT_FALSE(AboveHorizon(g, 390, 120.1));
  // A horizon 0.02 rad below the level (the dip from altitude): 10 px lower at f = 500.
  g.elevation_rad = -std::atan(10.0 / 500);
  EXPECT_TRUE(AboveHorizon(g, 200, 129.9));
  EXPECT_FALSE(AboveHorizon(g, 200, 130.1));
  // A scored frame shifted 10 rows down from the rendered one: its row 140 is row 130.
  g.H_rendered_from_scored = Eigen::Matrix3d::Identity();
  (*g.H_rendered_from_scored)(1, 2) = -10;
  EXPECT_TRUE(AboveHorizon(g, 200, 139.9));
  EXPECT_FALSE(AboveHorizon(g, 200, 140.1));
  // The lens undone: a horizon 0.2 (normalised) below the axis is at row 120 + 500 * 0.2
  // for a pinhole, at 120 + 500 * 0.2 * (1 - 0.2 * 0.2^2) = 219.2 with k1 = -0.2.
  HorizonGeometry lens = HorizonAtRow(120);
  lens.elevation_rad = -std::atan(0.2);
  EXPECT_TRUE(AboveHorizon(lens, 200, 219.3));
  lens.camera.lens = {-0.2, 0};
  EXPECT_TRUE(AboveHorizon(lens, 200, 219.1));
  EXPECT_FALSE(AboveHorizon(lens, 200, 219.3));
}

// The horizon split: a horizon at row 120 of the scored frame (rows above it see sky).
TEST(ObjectScoring, FalseAlarmsSplitByHorizonAndBirdsAddUp) {
  RunScorer scorer(EvalConfig{}, 15.0);
  // Frames 0-2 on the bird (row 50, sky), 3-6 on nothing above (row 60), 7-11 on nothing
  // below (row 150), 12-14 on aircraft 7 (no false alarm), 15-19 on the intruder.
  for (int k = 0; k < 20; ++k) {
    TruthSample t = Frame(k, true);
    t.horizon = HorizonAtRow(120);
    const double u = k < 3 ? 200 : k < 7 ? 250 : k < 12 ? 250 : k < 15 ? 300 : 100;
    const double v = k < 3 ? 50 : k < 7 ? 60 : k < 12 ? 150 : k < 15 ? 120 : 100;
    const FrameScore f = Declared(t, u, v);
    EXPECT_EQ(f.horizon, v < 120 ? FrameScore::Horizon::kAbove : FrameScore::Horizon::kBelow);
    scorer.Add(t, f);
  }
  const RunSummary& s = scorer.summary();
  EXPECT_EQ(s.false_alarms, 12);
  EXPECT_EQ(s.bird_false_alarms, 3);
  EXPECT_EQ(s.false_alarms_above_horizon, 4);
  EXPECT_EQ(s.false_alarms_below_horizon, 5);
  EXPECT_EQ(s.false_alarms_above_horizon + s.false_alarms_below_horizon + s.bird_false_alarms,
            s.false_alarms);
  EXPECT_DOUBLE_EQ(s.observed_s, 20 / 15.0);
  EXPECT_DOUBLE_EQ(s.PerHour(s.false_alarms_below_horizon), 5 * 3600 / (20 / 15.0));
  // Without a horizon geometry the split is not counted, and without a frame rate no time.
  RunScorer blind;
  const TruthSample t = Frame(0, false);
  const FrameScore f = Declared(t, 250, 150);
  EXPECT_EQ(f.horizon, FrameScore::Horizon::kUnknown);
  blind.Add(t, f);
  EXPECT_EQ(blind.summary().false_alarms, 1);
  EXPECT_EQ(blind.summary().false_alarms_below_horizon, 0);
  EXPECT_EQ(blind.summary().observed_s, 0);
  EXPECT_EQ(blind.summary().PerHour(1), 0);
}

TEST(ObjectScoring, ExternalScoreMatchesTheNearestObject) {
  std::vector<TruthSample> truth;
  std::vector<std::vector<Detection>> dets;
  for (int k = 0; k < 30; ++k) {
    truth.push_back(Frame(k, true));
    dets.push_back({{100.5, 100, 9}, {300, 121, 8}, {200.2, 50, 5}});
  }
  // A detection between the intruder (1.4 px) and the bird (0.6 px): the bird's.
  truth[3].others[1].centre = {101.3, 101};
  dets[3].push_back({101.0, 101.5, 20});
  ExternalScoreConfig config;
  config.threshold = 4;
  const ExternalScore r = ScoreDetections(truth, dets, 15, config);
  EXPECT_EQ(r.bird_false_alarms, 30);  // frame 3: its bird moved, the (200, 50) one is plain
  EXPECT_EQ(r.false_alarms, 31);
  ASSERT_EQ(r.aircraft.size(), 2u);
  EXPECT_EQ(r.aircraft[0].declared_frames, 30);
  EXPECT_EQ(r.aircraft[1].id, 7);
  EXPECT_EQ(r.aircraft[1].declared_frames, 30);
  EXPECT_EQ(r.aircraft[1].first_detection_frame, 0);
  EXPECT_DOUBLE_EQ(r.aircraft[1].first_detection_range_m, 1500);
  EXPECT_EQ(r.operational_frame, 9);
  // The same detections against the intruder alone: the others' detections are false.
  std::vector<TruthSample> alone;
  for (const TruthSample& t : truth) {
    alone.push_back(t);
    alone.back().others.clear();
  }
  const ExternalScore a = ScoreDetections(alone, dets, 15, config);
  EXPECT_EQ(a.false_alarms, 60);  // aircraft 7 and the bird, every frame (frame 3's is on 1)
  EXPECT_TRUE(a.aircraft.empty());
  EXPECT_EQ(a.operational_frame, r.operational_frame);
}

}  // namespace
}  // namespace daasim::eval
