#include "daasim/stabilize/rotation.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <cmath>

#include "daasim/stabilize/warp.h"
#include "frames.h"

namespace daasim::stabilize {
namespace {

using testing::kK;
using testing::Rot;

Eigen::Vector2d Project(const Eigen::Vector3d& d) {
  return {kK.fx * d.x() / d.z() + kK.cx, kK.fy * d.y() / d.z() + kK.cy};
}

// For a grid of current-frame pixels: the direction in the current camera, rotated into
// the previous camera and projected, must be where RotationHomography sends the pixel.
TEST(RotationHomography, MapsCurrentPixelsToThePreviousFramesPixels) {
  const Eigen::Matrix3d R = Rot(0.02, -0.004, 0.006);
  const Eigen::Matrix3d H = RotationHomography(kK, R);
  double worst = 0, worst_back = 0;
  for (int v = 0; v < 768; v += 64) {
    for (int u = 0; u < 1024; u += 64) {
      const Eigen::Vector3d d_cur((u - kK.cx) / kK.fx, (v - kK.cy) / kK.fy, 1);
      const Eigen::Vector2d expected = Project(R * d_cur);
      const Eigen::Vector3d p = H * Eigen::Vector3d(u, v, 1);
      worst = std::max(worst, (p.hnormalized() - expected).norm());
      const Eigen::Vector3d back = H.inverse() * p;
      worst_back = std::max(worst_back, (back.hnormalized() - Eigen::Vector2d(u, v)).norm());
    }
  }
  EXPECT_LE(worst, 1e-9);
  EXPECT_LE(worst_back, 1e-9);
}

TEST(CentreShift, PanRightMovesTheSceneLeft) {
  // The camera turns right (about +y, x towards z... i.e. yaw that moves +x into view):
  // a point straight ahead before now lies left of centre.
  const Eigen::Matrix3d R = Rot(0, 0, 0.004);
  const Eigen::Vector2d d = CentreShift(kK, R);
  // The previous axis e_z in the current camera: R^T e_z.
  const Eigen::Vector3d e = R.transpose() * Eigen::Vector3d::UnitZ();
  EXPECT_NEAR(d.x(), kK.fx * e.x() / e.z(), 1e-9);
  EXPECT_LT(d.x(), -4.0);
  EXPECT_NEAR(d.y(), 0, 1e-9);
  EXPECT_NEAR(RollOf(Rot(0.03, 0, 0)), 0.03, 1e-12);
  EXPECT_NEAR(RollOf(Rot(-0.01, 0.002, 0.003)), -0.01, 1e-4);
}

TEST(WithCentreShift, SetsTheShiftAndKeepsTheRoll) {
  const Eigen::Matrix3d R = Rot(0.015, 0.003, -0.002);
  const Eigen::Matrix3d R2 = WithCentreShift(kK, R, {2.5, -1.25});
  const Eigen::Vector2d d = CentreShift(kK, R2);
  EXPECT_NEAR(d.x(), 2.5, 1e-9);
  EXPECT_NEAR(d.y(), -1.25, 1e-9);
  EXPECT_NEAR(RollOf(R2), RollOf(R), 1e-4);
}

TEST(ScaleRotation, ScalesTheAngle) {
  const Eigen::Matrix3d R = Rot(0.02, 0.01, -0.03);
  const Eigen::AngleAxisd a(R), b(ScaleRotation(R, 0.5));
  EXPECT_NEAR(b.angle(), 0.5 * a.angle(), 1e-12);
  EXPECT_LE((ScaleRotation(R, 0.5) * ScaleRotation(R, 0.5) - R).norm(), 1e-12);
}

// A roll + pan warped one way and back: the interior must match the original frame (the
// only loss is two bilinear resamplings).
TEST(RotationHomography, WarpByRollAndPanAndBackRestoresTheInterior) {
  const Image8 src = testing::Shifted(testing::Texture(21), 0, 0, nullptr);
  const Eigen::Matrix3d R = Rot(0.02, 0.003, -0.004);   // roll 1.15 deg
  const Eigen::Matrix3d H = RotationHomography(kK, R);  // current -> previous pixel
  Image8 cur, valid, back, valid_back;
  WarpHomography(src, H, &cur, &valid);  // src as the previous frame: cur(p) = prev(H p)
  WarpHomography(cur, H.inverse(), &back, &valid_back);
  double sum = 0;
  int n = 0;
  for (int r = 100; r < 668; ++r) {
    for (int c = 100; c < 924; ++c) {
      ASSERT_EQ(valid_back.at(r, c), 255);
      const double d = back.at(r, c) - src.at(r, c);
      sum += d * d;
      ++n;
    }
  }
  // The same comparison against a frame shifted by one pixel: far worse.
  double sum_off = 0;
  for (int r = 100; r < 668; ++r)
    for (int c = 100; c < 924; ++c) sum_off += std::pow(back.at(r, c) - src.at(r, c + 1), 2);
  const double rms = std::sqrt(sum / n), rms_off = std::sqrt(sum_off / n);
  EXPECT_LE(rms, 1.5) << "off by one: " << rms_off;  // two bilinear resamplings' blur
  EXPECT_GT(rms_off, 3 * rms);
}

}  // namespace
}  // namespace daasim::stabilize
