#include "daasim/track/geometry.h"

#include <gtest/gtest.h>

#include <cmath>

#include "daasim/core/rng.h"
#include "daasim/core/rotation.h"
#include "daasim/core/units.h"

namespace daasim::track {
namespace {

TEST(LosToAzEl, CompassDirectionsAndElevation) {
  EXPECT_NEAR(LosToAzEl({0, 1, 0}).az_rad, 0, 1e-15);          // north
  EXPECT_NEAR(LosToAzEl({1, 0, 0}).az_rad, kPi / 2, 1e-15);    // east: clockwise
  EXPECT_NEAR(LosToAzEl({-1, 0, 0}).az_rad, -kPi / 2, 1e-15);  // west
  EXPECT_NEAR(LosToAzEl({0, -1, 0}).az_rad, kPi, 1e-15);       // south: +pi, not −pi
  EXPECT_NEAR(LosToAzEl({0, 2, 2}).el_rad, kPi / 4, 1e-15);    // any length
  EXPECT_NEAR(LosToAzEl({0, 1, -1}).el_rad, -kPi / 4, 1e-15);
}

TEST(AzElToLos, InvertsLosToAzEl) {
  Rng rng(7);
  for (int i = 0; i < 1000; ++i) {
    const AzEl a{rng.Uniform(-kPi, kPi), rng.Uniform(-1.5, 1.5)};
    const AzEl b = LosToAzEl(AzElToLos_W(a));
    EXPECT_NEAR(WrapPi(b.az_rad - a.az_rad), 0, 1e-12);
    EXPECT_NEAR(b.el_rad, a.el_rad, 1e-12);
    EXPECT_NEAR(AzElToLos_W(a).norm(), 1, 1e-15);
  }
}

TEST(WrapPi, WrapsIntoHalfOpenInterval) {
  EXPECT_DOUBLE_EQ(WrapPi(0.5), 0.5);
  EXPECT_DOUBLE_EQ(WrapPi(kPi), kPi);
  EXPECT_NEAR(WrapPi(-kPi), kPi, 1e-15);
  EXPECT_NEAR(WrapPi(3 * kPi + 0.25), -kPi + 0.25, 1e-12);
  EXPECT_NEAR(WrapPi(-2 * kPi - 0.25), -0.25, 1e-12);
}

TEST(PixelToLos, RoundTripsThroughAProjection) {
  const double fx = 1064, fy = 1070, cx = 511.5, cy = 383.5;
  Rng rng(11);
  double worst = 0;
  for (int i = 0; i < 200; ++i) {
    const Eigen::Matrix3d R_WC =
        RotationExp(Eigen::Vector3d(rng.Uniform(-2, 2), rng.Uniform(-2, 2), rng.Uniform(-2, 2)));
    const double u = rng.Uniform(0, 1024), v = rng.Uniform(0, 768);
    const Eigen::Vector3d los = PixelToLos_W(u, v, fx, fy, cx, cy, R_WC);
    EXPECT_NEAR(los.norm(), 1, 1e-12);
    const Eigen::Vector3d d_C = R_WC.transpose() * los;
    ASSERT_GT(d_C.z(), 0);  // in front of the camera
    worst = std::max(worst,
                     std::hypot(fx * d_C.x() / d_C.z() + cx - u, fy * d_C.y() / d_C.z() + cy - v));
  }
  EXPECT_LE(worst, 1e-9);
}

TEST(PixelToLos, CameraAxesMapToTheWorld) {
  // A camera looking north, level: C's z (forward) = north, x (right) = east, y (down) = −up.
  Eigen::Matrix3d R_WC;
  R_WC.col(0) = Eigen::Vector3d(1, 0, 0);
  R_WC.col(1) = Eigen::Vector3d(0, 0, -1);
  R_WC.col(2) = Eigen::Vector3d(0, 1, 0);
  const double f = 1000, cx = 511.5, cy = 383.5;
  const AzEl centre = LosToAzEl(PixelToLos_W(cx, cy, f, f, cx, cy, R_WC));
  EXPECT_NEAR(centre.az_rad, 0, 1e-15);
  EXPECT_NEAR(centre.el_rad, 0, 1e-15);
  // 100 px right of centre: east of north by atan(0.1); 100 px up: above the horizon.
  EXPECT_NEAR(LosToAzEl(PixelToLos_W(cx + 100, cy, f, f, cx, cy, R_WC)).az_rad, std::atan(0.1),
              1e-12);
  EXPECT_NEAR(LosToAzEl(PixelToLos_W(cx, cy - 100, f, f, cx, cy, R_WC)).el_rad, std::atan(0.1),
              1e-12);
}

}  // namespace
}  // namespace daasim::track
