#include "daasim/sim/gyro.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <vector>

#include "daasim/core/error.h"
#include "daasim/core/rng.h"
#include "daasim/core/units.h"
#include "daasim/sim/simulation.h"
#include "daasim/sim/truth.h"

namespace daasim::sim {
namespace {

constexpr double kFrameRate = 15;

// Camera orientations of a jittery flight: each frame a random rotation of up to ~6 px.
std::vector<Eigen::Matrix3d> RandomWalkPoses(int n, uint64_t seed, double step_rad = 0.005) {
  Rng rng(seed);
  std::vector<Eigen::Matrix3d> poses{Eigen::Matrix3d::Identity()};
  for (int i = 1; i < n; ++i) {
    const Eigen::Vector3d w(rng.Normal(0, step_rad), rng.Normal(0, step_rad),
                            rng.Normal(0, step_rad / 3));
    poses.push_back(poses.back() * RotationExp(w));
  }
  return poses;
}

double AngleBetween(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  return RotationLog(a.transpose() * b).norm();
}

TEST(RotationLogTest, InvertsExpFromTinyAnglesToNearlyAHalfTurn) {
  for (double angle : {0.0, 1e-10, 1e-7, 1e-4, 0.3, 2.0, 3.1, 3.14159}) {
    for (const Eigen::Vector3d& axis :
         {Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(0.3, -0.5, 0.8).normalized(),
          Eigen::Vector3d(-0.6, 0.0, -0.8)}) {
      const Eigen::Vector3d w = angle * axis;
      const Eigen::Matrix3d R = RotationExp(w);
      EXPECT_NEAR((R.transpose() * R - Eigen::Matrix3d::Identity()).norm(), 0, 1e-12);
      EXPECT_NEAR((RotationLog(R) - w).norm(), 0, 1e-9) << angle;
      const Eigen::AngleAxisd reference(angle, axis);
      EXPECT_NEAR((R - reference.toRotationMatrix()).norm(), 0, 1e-12) << angle;
    }
  }
}

TEST(GyroTest, PerfectGyroAtAMultipleOfTheFrameRateIsExact) {
  GyroConfig c = GyroConfig::Perfect();
  c.sample_rate_hz = 300;  // 20 samples a frame, aligned with the frames
  Gyro gyro(c, kFrameRate, 7);
  const auto poses = RandomWalkPoses(50, 3);
  EXPECT_FALSE(gyro.Measure(0, poses[0]).has_value());
  for (int k = 1; k < 50; ++k) {
    const auto m = gyro.Measure(k, poses[k]);
    ASSERT_TRUE(m.has_value());
    EXPECT_LT(AngleBetween(*m, poses[k - 1].transpose() * poses[k]), 1e-12) << k;
  }
}

TEST(GyroTest, PerfectGyroOffTheFrameGridIsExactForASteadyRate) {
  GyroConfig c = GyroConfig::Perfect();
  c.sample_rate_hz = 400;  // 26.67 samples a frame: the last stretch is extrapolated
  Gyro gyro(c, kFrameRate, 7);
  const Eigen::Matrix3d step = RotationExp(Eigen::Vector3d(0.003, -0.002, 0.001));
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  gyro.Measure(0, R);
  for (int k = 1; k < 40; ++k) {
    R = R * step;
    EXPECT_LT(AngleBetween(*gyro.Measure(k, R), step), 1e-12) << k;
  }
}

// Each error term alone: its effect on the integrated angle per frame.
TEST(GyroTest, WhiteNoiseIntegratesToAngleRandomWalk) {
  GyroConfig c = GyroConfig::Perfect();
  c.noise_density_dps_per_sqrt_hz = 0.014;
  Gyro gyro(c, kFrameRate, 11);
  gyro.Measure(0, Eigen::Matrix3d::Identity());
  double sum2 = 0;
  const int n = 3000;
  for (int k = 1; k <= n; ++k) {
    sum2 += RotationLog(*gyro.Measure(k, Eigen::Matrix3d::Identity())).squaredNorm();
  }
  // Per axis, sigma = N * sqrt(T).
  const double expected = DegToRad(0.014) * std::sqrt(1 / kFrameRate);
  EXPECT_NEAR(std::sqrt(sum2 / (3.0 * n)), expected, 0.05 * expected);
}

TEST(GyroTest, BiasAndScaleFactorAreFixedPerRunAndSeeded) {
  GyroConfig c = GyroConfig::Perfect();
  c.bias_sigma_dps = 0.1;
  c.scale_factor_sigma = 0.01;
  const Eigen::Matrix3d step = RotationExp(Eigen::Vector3d(0.004, 0.0, 0.0));
  auto angles = [&](uint64_t seed) {
    Gyro gyro(c, kFrameRate, seed);
    Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
    gyro.Measure(0, R);
    std::vector<Eigen::Vector3d> out;
    for (int k = 1; k < 10; ++k) {
      R = R * step;
      out.push_back(RotationLog(*gyro.Measure(k, R)));
    }
    return out;
  };
  const auto a = angles(5), b = angles(5), other = angles(6);
  EXPECT_EQ(a, b);
  EXPECT_NE(a, other);
  // Constant error: every frame the same, and off the truth by bias·T + s·angle.
  for (const auto& v : a) EXPECT_NEAR((v - a[0]).norm(), 0, 1e-12);
  const double err = (a[0] - RotationLog(step)).norm();
  EXPECT_GT(err, 1e-6);
  EXPECT_LT(err, 5 * (DegToRad(0.1) / kFrameRate + 0.01 * 0.004));
}

TEST(GyroTest, LatencyMixesInThePreviousIntervalsRate) {
  GyroConfig c = GyroConfig::Perfect();
  c.sample_rate_hz = 300;
  c.time_offset_s = 1.0 / 60;  // a quarter of a frame
  Gyro gyro(c, kFrameRate, 1);
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  gyro.Measure(0, R);
  gyro.Measure(1, R);  // at rest
  const Eigen::Vector3d w(0, 0.004, 0);
  R = R * RotationExp(w);  // then a step in rate
  const Eigen::Vector3d m = RotationLog(*gyro.Measure(2, R));
  EXPECT_NEAR(m.y(), 0.75 * w.y(), 1e-9);  // a quarter of the interval still saw rest
}

TEST(GyroTest, QuantisationRoundsEachSample) {
  GyroConfig c = GyroConfig::Perfect();
  c.sample_rate_hz = 300;
  c.quantum_dps = 1.0;
  Gyro gyro(c, kFrameRate, 1);
  gyro.Measure(0, Eigen::Matrix3d::Identity());
  // 0.4 deg/s rounds to 0 on every sample.
  const Eigen::Matrix3d R = RotationExp(Eigen::Vector3d(DegToRad(0.4) / kFrameRate, 0, 0));
  EXPECT_LT(RotationLog(*gyro.Measure(1, R)).norm(), 1e-15);
}

TEST(GyroTest, OutOfOrderFramesRestartTheIntegration) {
  Gyro gyro(GyroConfig(), kFrameRate, 1);
  EXPECT_FALSE(gyro.Measure(0, Eigen::Matrix3d::Identity()));
  EXPECT_TRUE(gyro.Measure(1, Eigen::Matrix3d::Identity()));
  EXPECT_FALSE(gyro.Measure(5, Eigen::Matrix3d::Identity()));
  EXPECT_TRUE(gyro.Measure(6, Eigen::Matrix3d::Identity()));
}

TEST(GyroTest, ValidateNamesTheField) {
  GyroConfig c;
  c.time_offset_s = 0.1;
  try {
    c.Validate(kFrameRate, "gyro");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("gyro.time_offset_s"), std::string::npos) << e.what();
  }
  c = GyroConfig();
  c.sample_rate_hz = 10;
  EXPECT_THROW(c.Validate(kFrameRate), Error);
  c = GyroConfig();
  c.noise_density_dps_per_sqrt_hz = -1;
  EXPECT_THROW(c.Validate(kFrameRate), Error);
}

TEST(BackgroundMotionTest, PanRightMovesTheBackgroundLeft) {
  const CameraIntrinsics k = CameraIntrinsics::FromFov(1024, 768, 51.4, 39.5);
  const double theta = 0.004;
  // About camera +y (down): the optical axis turns towards +x, to the right.
  const FrameMotion m = BackgroundMotion(k, RotationExp(Eigen::Vector3d(0, theta, 0)));
  EXPECT_NEAR(m.dx_px, -k.fx * std::tan(theta), 1e-9);
  EXPECT_NEAR(m.dy_px, 0, 1e-9);
  const FrameMotion roll = BackgroundMotion(k, RotationExp(Eigen::Vector3d(0, 0, 0.01)));
  EXPECT_NEAR(roll.dx_px, 0, 1e-9);
  EXPECT_NEAR(roll.droll_rad, 0.01, 1e-12);
}

// In straight, calm flight the camera turns only by the mount jitter: the truth's
// background motion is the jitter's own displacement, and the gyro sees the same turn.
TEST(BackgroundMotionTest, SimulationMotionMatchesTheJitterInCalmFlight) {
  SimConfig c = PresetEngagement("paper1_head_on");
  c.jitter.level = JitterLevel::kExtreme;
  c.gyro = GyroConfig::Perfect();
  c.gyro.sample_rate_hz = 300;
  c.duration_s = 3;
  Simulation sim(c, 4);
  FrameTruth t;
  int n = 0;
  while (sim.Step(&t)) {
    if (t.frame == 0) {
      EXPECT_FALSE(t.motion.valid);
      continue;
    }
    ASSERT_TRUE(t.motion.valid);
    EXPECT_NEAR(t.motion.dx_px, t.jitter.dx_px, 0.05) << t.frame;
    EXPECT_NEAR(t.motion.dy_px, t.jitter.dy_px, 0.05) << t.frame;
    EXPECT_LT(AngleBetween(t.motion.gyro_R_prev_cur, t.motion.R_prev_cur), 1e-12);
    ++n;
  }
  EXPECT_EQ(n, c.NumFrames() - 1);
}

}  // namespace
// A run that reads no gyro skips its samples: the "measurement" is then the true rotation,
// with the same validity, and nothing else in the truth moves.
TEST(GyroTest, AnUnsimulatedGyroReportsTheTrueRotationAndChangesNothingElse) {
  SimConfig with = PresetEngagement("paper1_head_on");
  with.jitter.level = JitterLevel::kModerate;
  SimConfig without = with;
  without.gyro.simulated = false;
  Simulation a(with, 7), b(without, 7);
  FrameTruth fa, fb;
  for (int k = 0; k < 30; ++k) {
    ASSERT_TRUE(a.Step(&fa));
    ASSERT_TRUE(b.Step(&fb));
    EXPECT_EQ(fa.camera.R_WC, fb.camera.R_WC);
    EXPECT_EQ(fa.intruder.p_W, fb.intruder.p_W);
    EXPECT_EQ(fa.motion.valid, fb.motion.valid) << k;
    EXPECT_EQ(fa.motion.dx_px, fb.motion.dx_px);
    if (fb.motion.valid) {
      EXPECT_EQ(fb.motion.gyro_R_prev_cur, fb.motion.R_prev_cur);
    }
    EXPECT_EQ(fb.motion.valid, k > 0);
  }
}

}  // namespace daasim::sim
