// The horizon split of false alarms: a declaration's pixel is above or below the visible
// horizon by the ray through it and the frame's jittered camera pose, the same test sim
// applies to an object's line of sight.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <Eigen/LU>
#include <cmath>

#include "daasim/core/pinhole.h"
#include "daasim/eval/metrics.h"
#include "daasim/pipeline/engagement_view.h"
#include "daasim/sim/simulation.h"

namespace daasim::pipeline {
namespace {

// The engagement at 450 m with the camera pitched 6 deg down and moderate jitter, so
// the horizon crosses the image and the pose is not the nominal one.
sim::SimConfig PitchedDown() {
  sim::SimConfig c = sim::PresetEngagement("paper1_head_on");
  c.camera.mount.pitch_deg = -6;
  c.jitter.level = sim::JitterLevel::kModerate;
  return c;
}

// The image position of a world point at horizontal distance d straight along the
// camera's heading and height dz above the camera.
PixelPos PixelOf(const sim::CameraIntrinsics& k, const sim::CameraPose& cam, double d, double dz) {
  Eigen::Vector3d fwd = cam.R_WC.col(2);
  fwd.z() = 0;
  const Eigen::Vector3d p_W = cam.p_WC + d * fwd.normalized() + Eigen::Vector3d(0, 0, dz);
  return *sim::Project(k, cam.R_WC.transpose() * (p_W - cam.p_WC));
}

TEST(HorizonGeometryOf, ADeclarationAboveAndOneBelowAreSplit) {
  const sim::SimConfig c = PitchedDown();
  sim::Simulation s(c, 5);
  const sim::CameraIntrinsics k = c.camera.Intrinsics();
  const sim::FrameTruth t = s.Frame(40);
  const double altitude = t.camera.p_WC.z() - c.horizon.ground_altitude_m;
  ASSERT_GT(altitude, 100);
  const eval::HorizonGeometry g = HorizonGeometryOf(k, t.camera, c.horizon);
  const auto above = [&](double u, double v) { return eval::AboveHorizon(g, u, v); };
  // A point 20 km out at the camera's height looks above the horizon (the horizon dips
  // sqrt(2h/R) ~ 0.7 deg); the ground 3 km ahead looks below it, though both are near
  // the image centre's row.
  const PixelPos sky = PixelOf(k, t.camera, 20000, 0);
  const PixelPos ground = PixelOf(k, t.camera, 3000, -altitude);
  ASSERT_TRUE(sim::InImage(k, sky));
  ASSERT_TRUE(sim::InImage(k, ground));
  EXPECT_TRUE(above(sky.u, sky.v));
  EXPECT_FALSE(above(ground.u, ground.v));
  // Just above and just below the horizon's own row at that column.
  const double dip = -c.horizon.HorizonElevationRad(t.camera.p_WC.z());
  const double d = 30000;
  const PixelPos h = PixelOf(k, t.camera, d, -d * std::tan(dip));
  EXPECT_TRUE(above(h.u, h.v - 1.5));
  EXPECT_FALSE(above(h.u, h.v + 1.5));
  // The intruder's own flag, as sim computed it.
  ASSERT_TRUE(t.in_view);
  EXPECT_EQ(above(t.centre_px.u, t.centre_px.v), t.above_horizon);

  // Scored: one false alarm above, one below, and the split adds up.
  eval::TruthSample ts = ToTruthSample(t);
  ts.horizon = g;
  eval::RunScorer scorer(eval::EvalConfig{}, c.frame_rate_hz);
  const ImageF map(k.width, k.height, 0.0f);
  for (const PixelPos& p : {sky, ground}) {
    const eval::Estimate e{50, static_cast<int>(std::lround(p.v)),
                           static_cast<int>(std::lround(p.u))};
    scorer.Add(ts, eval::ScoreFrame(map, ts, e, 10, eval::EvalConfig{}));
  }
  const eval::RunSummary& r = scorer.summary();
  EXPECT_EQ(r.false_alarms, 2);
  EXPECT_EQ(r.false_alarms_above_horizon, 1);
  EXPECT_EQ(r.false_alarms_below_horizon, 1);
  EXPECT_DOUBLE_EQ(r.observed_s, 2 / c.frame_rate_hz);
}

// The split as pipeline composed it when it was a std::function (run.cc's
// DetectorFrameTruth): the scored pixel back through the inverse of the stabiliser's
// warp, sim's ray through it turned into the world, against the horizon's elevation.
bool ComposedSplit(const sim::CameraIntrinsics& k, const sim::CameraPose& camera,
                   const sim::HorizonConfig& horizon, const Eigen::Matrix3d& H_out_from_raw,
                   double u, double v) {
  const double elevation = horizon.HorizonElevationRad(camera.p_WC.z());
  const Eigen::Matrix3d H_raw_from_out = H_out_from_raw.inverse();
  const PixelPos q = ApplyHomography(H_raw_from_out, PixelPos{u, v});
  const Eigen::Vector3d ray_W = camera.R_WC * sim::BackProject(k, q);
  return std::atan2(ray_W.z(), ray_W.head<2>().norm()) > elevation;
}

// A stabilised frame's sample (a roll about the centre, a pan, a lens) gives the split
// the composed test gave, on a grid over the frame and finely across the horizon's rows.
TEST(HorizonGeometryOf, AStabilisedSampleSplitsAsTheComposedTestDid) {
  sim::SimConfig c = PitchedDown();
  c.camera.k1 = -0.1;
  sim::Simulation s(c, 5);
  const sim::CameraIntrinsics k = c.camera.Intrinsics();
  const sim::FrameTruth t = s.Frame(40);
  const double roll = 0.01;
  Eigen::Matrix3d H_out_from_raw = Eigen::Matrix3d::Identity();
  H_out_from_raw.topLeftCorner<2, 2>() = Eigen::Rotation2Dd(roll).toRotationMatrix();
  const Eigen::Vector2d centre(k.cx, k.cy);
  H_out_from_raw.topRightCorner<2, 1>() =
      centre - H_out_from_raw.topLeftCorner<2, 2>() * centre + Eigen::Vector2d(3.2, -4.7);

  // As DetectorFrameTruth fills it.
  eval::TruthSample ts = ToTruthSample(t);
  ts.horizon = HorizonGeometryOf(k, t.camera, c.horizon);
  ts.horizon.H_rendered_from_scored = H_out_from_raw.inverse();

  int above = 0, below = 0;
  const auto check = [&](double u, double v) {
    const bool want = ComposedSplit(k, t.camera, c.horizon, H_out_from_raw, u, v);
    ASSERT_EQ(eval::AboveHorizon(ts.horizon, u, v), want) << u << "," << v;
    (want ? above : below) += 1;
  };
  for (int v = -8; v < k.height + 8; v += 7) {
    for (int u = -8; u < k.width + 8; u += 7) check(u, v);
  }
  // Across the horizon: at each 16th column, the rows where the composed test flips,
  // in 1/64 px steps.
  const double dip = -c.horizon.HorizonElevationRad(t.camera.p_WC.z());
  const PixelPos h = PixelOf(k, t.camera, 30000, -30000 * std::tan(dip));
  for (int u = 0; u < k.width; u += 16) {
    for (double v = h.v - 40; v < h.v + 40; v += 1.0 / 64) check(u, v);
  }
  EXPECT_GT(above, 1000);
  EXPECT_GT(below, 1000);
  // Unstabilised: the rendered frame's test, the homography absent.
  const eval::HorizonGeometry raw = HorizonGeometryOf(k, t.camera, c.horizon);
  EXPECT_FALSE(raw.H_rendered_from_scored.has_value());
  for (int u = 0; u < k.width; u += 16) {
    for (double v = h.v - 4; v < h.v + 4; v += 1.0 / 64) {
      ASSERT_EQ(eval::AboveHorizon(raw, u, v),
                ComposedSplit(k, t.camera, c.horizon, Eigen::Matrix3d::Identity(), u, v));
    }
  }
}

}  // namespace
}  // namespace daasim::pipeline
