#include "daasim/sim/camera.h"

#include <gtest/gtest.h>

#include <cmath>

#include "daasim/core/units.h"
#include "daasim/sim/simulation.h"

namespace daasim::sim {
namespace {

// Hand-computed for 1024x768, 51.4 x 39.5 deg: fx = 512/tan(25.7 deg),
// fy = 384/tan(19.75 deg), principal point ((W-1)/2, (H-1)/2).
constexpr double kFx = 1063.857420064669;
constexpr double kFy = 1069.5285867889143;

TEST(CameraTest, IntrinsicsFromFov) {
  const CameraIntrinsics k = CameraConfig{}.Intrinsics();
  EXPECT_EQ(k.width, 1024);
  EXPECT_EQ(k.height, 768);
  EXPECT_NEAR(k.fx, kFx, 1e-9);
  EXPECT_NEAR(k.fy, kFy, 1e-9);
  EXPECT_DOUBLE_EQ(k.cx, 511.5);
  EXPECT_DOUBLE_EQ(k.cy, 383.5);
}

TEST(CameraTest, ProjectsCentreCornersAndAnOffAxisPoint) {
  const CameraIntrinsics k = CameraConfig{}.Intrinsics();
  auto c = Project(k, {0, 0, 25});
  ASSERT_TRUE(c);
  EXPECT_DOUBLE_EQ(c->u, 511.5);
  EXPECT_DOUBLE_EQ(c->v, 383.5);
  // A ray at the half field of view lands on the outer edge of the corner pixel.
  const double tx = std::tan(DegToRad(25.7)), ty = std::tan(DegToRad(19.75));
  c = Project(k, {tx * 10, ty * 10, 10});
  EXPECT_NEAR(c->u, 1023.5, 1e-9);
  EXPECT_NEAR(c->v, 767.5, 1e-9);
  c = Project(k, {-tx * 3, -ty * 3, 3});
  EXPECT_NEAR(c->u, -0.5, 1e-9);
  EXPECT_NEAR(c->v, -0.5, 1e-9);
  // 20 deg right, 5 deg up: u = cx + fx tan 20, v = cy - fy tan 5 / cos 20.
  const double az = DegToRad(20), el = DegToRad(5);
  c = Project(
      k, Eigen::Vector3d(std::cos(el) * std::sin(az), -std::sin(el), std::cos(el) * std::cos(az)) *
             700);
  EXPECT_NEAR(c->u, 898.7124344067752, 1e-9);
  EXPECT_NEAR(c->v, 283.92315477302134, 1e-9);
  EXPECT_FALSE(Project(k, {0, 0, -1}));
  EXPECT_FALSE(Project(k, {1, 0, 0}));
}

TEST(CameraTest, BackProjectionInvertsProjection) {
  for (const auto& [k1, k2] : {std::pair{0.0, 0.0}, {-0.12, 0.02}, {0.08, -0.01}}) {
    CameraConfig cfg;
    cfg.k1 = k1;
    cfg.k2 = k2;
    ASSERT_NO_THROW(cfg.Validate());
    const CameraIntrinsics k = cfg.Intrinsics();
    for (double u = -0.5; u <= 1023.5; u += 102.3) {
      for (double v = -0.5; v <= 767.5; v += 76.7) {
        const Eigen::Vector3d ray = BackProject(k, {u, v});
        EXPECT_NEAR(ray.norm(), 1, 1e-12);
        const auto px = Project(k, ray * 123.0);
        ASSERT_TRUE(px);
        EXPECT_NEAR(px->u, u, 1e-9) << k1 << " " << k2;
        EXPECT_NEAR(px->v, v, 1e-9) << k1 << " " << k2;
      }
    }
  }
}

TEST(CameraTest, DistortionMovesOffAxisPointsOnly) {
  CameraConfig cfg;
  cfg.k1 = -0.1;
  const CameraIntrinsics k = cfg.Intrinsics();
  EXPECT_DOUBLE_EQ(Project(k, {0, 0, 5})->u, 511.5);
  const double xn = 0.4;  // r^2 = 0.16: d = 1 - 0.016
  EXPECT_NEAR(Project(k, {xn, 0, 1})->u, 511.5 + kFx * xn * (1 - 0.016), 1e-9);
}

TEST(CameraTest, WorldPointAt20DegBearing5DegElevationThroughTheFullPoseChain) {
  // Ownship flying north, level, no jitter; intruder 20 deg right, 5 deg up: the
  // camera chain W <- B <- C must put it where the pinhole formula says.
  SimConfig cfg;
  cfg.encounter.ownship_heading_deg = 0;
  cfg.encounter.intruder_speed_mps = 25;
  cfg.encounter.time_to_cpa_s = 100;
  Simulation sim(cfg, 1);
  FrameTruth f = sim.Frame(0);
  const Eigen::Matrix3d R_CW = f.camera.R_WC.transpose();
  const double az = DegToRad(20), el = DegToRad(5);
  const Eigen::Vector3d dir_W(std::cos(el) * std::sin(az), std::cos(el) * std::cos(az),
                              std::sin(el));
  const auto px = Project(sim.intrinsics(), R_CW * (dir_W * 900.0));
  ASSERT_TRUE(px);
  EXPECT_NEAR(px->u, 898.7124344067752, 1e-6);
  EXPECT_NEAR(px->v, 283.92315477302134, 1e-6);
}

TEST(CameraTest, MountYawAndPitchTurnTheOpticalAxis) {
  MountConfig m;
  m.yaw_deg = 90;  // looks along body y (right wing)
  EXPECT_TRUE((m.R_BC().col(2) - Eigen::Vector3d::UnitY()).norm() < 1e-12);
  m = {};
  m.pitch_deg = 30;  // looks up: body z is down
  const Eigen::Vector3d axis = m.R_BC().col(2);
  EXPECT_NEAR(axis.x(), std::cos(DegToRad(30)), 1e-12);
  EXPECT_NEAR(axis.z(), -std::sin(DegToRad(30)), 1e-12);
}

}  // namespace
}  // namespace daasim::sim
