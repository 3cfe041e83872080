#include "daasim/stabilize/stabilizer.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <cmath>

#include "daasim/stabilize/motion.h"
#include "daasim/stabilize/rotation.h"
#include "frames.h"

namespace daasim::stabilize {
namespace {

using testing::kH;
using testing::kW;
using testing::Shifted;
using testing::Texture;

using testing::kK;
using testing::Rot;

// The frame a camera rotated by R_prev_cur from the reference camera sees (scene at
// infinity, the reference frame being texture(u, v)).
Image8 Rotated(const Texture& t, const Eigen::Matrix3d& R_prev_cur, Rng* noise) {
  const Eigen::Matrix3d H = RotationHomography(kK, R_prev_cur);
  Image8 im(kW, kH);
  for (int r = 0; r < kH; ++r) {
    for (int c = 0; c < kW; ++c) {
      const Eigen::Vector2d p = (H * Eigen::Vector3d(c, r, 1)).hnormalized();
      im.at(r, c) =
          testing::ToDn(t.At(p.x(), p.y()) + (noise ? noise->Normal(0, testing::kNoiseDn) : 0));
    }
  }
  return im;
}

StabilizerConfig Config(Method m, double decay = 0.9) {
  StabilizerConfig c;
  c.method = m;
  c.correction_decay = decay;
  return c;
}

TEST(Stabilizer, MethodNoneIsAnExactPassThrough) {
  Stabilizer s(Config(Method::kNone), kK);
  Rng noise(1);
  Image8 out, valid;
  for (int k = 0; k < 2; ++k) {
    const Image8 raw = Shifted(Texture(1), k * 3, 0, &noise);
    const StabilizedFrame f = s.Process(raw, nullptr, &out, &valid);
    EXPECT_EQ(out, raw);
    EXPECT_EQ(valid, Image8(kW, kH, 255));
    EXPECT_TRUE(f.H_out_from_raw.isIdentity());
    EXPECT_FALSE(f.estimate.valid);
    EXPECT_EQ(f.invalid_pixels, 0);
  }
}

TEST(Stabilizer, EmptyFrameAndSizeChangeThrow) {
  for (Method m : {Method::kNone, Method::kImage, Method::kPhase, Method::kGyro, Method::kHybrid}) {
    Stabilizer s(Config(m), kK);
    Image8 out, valid;
    try {
      s.Process(Image8(), nullptr, &out, &valid);
      ADD_FAILURE() << "empty frame accepted";
    } catch (const Error& e) {
      EXPECT_STREQ(e.what(), "stabilization: frame must not be empty (got 0x0)");
    }
    s.Process(Image8(64, 48, 100), nullptr, &out, &valid);
    try {
      s.Process(Image8(80, 48, 100), nullptr, &out, &valid);
      ADD_FAILURE() << "size change accepted";
    } catch (const Error& e) {
      EXPECT_STREQ(e.what(),
                   "stabilization: frame size must stay 64x48 (the first frame's) (got 80x48)");
    }
    s.Reset();  // a new sequence may have another size
    EXPECT_NO_THROW(s.Process(Image8(80, 48, 100), nullptr, &out, &valid));
  }
}

TEST(Stabilizer, MethodNamesRoundTripAndUnknownNamesAreRejected) {
  for (Method m : {Method::kNone, Method::kImage, Method::kPhase, Method::kGyro, Method::kHybrid})
    EXPECT_EQ(ParseMethod(MethodName(m), "x"), m);
  try {
    ParseMethod("optical_flow", "stabilization.method");
    ADD_FAILURE();
  } catch (const Error& e) {
    EXPECT_EQ(e.value(), "optical_flow");
    EXPECT_EQ(e.where(), "stabilization.method");
    EXPECT_NE(e.problem().find("none, image, phase, gyro, hybrid"), std::string::npos) << e.what();
  }
}

TEST(Stabilizer, ValidateNamesTheScenarioKey) {
  StabilizerConfig c;
  c.image.max_tiles = 0;
  try {
    c.Validate();
    ADD_FAILURE();
  } catch (const Error& e) {
    EXPECT_EQ(e.where(), "stabilization.image.max_tiles");
  }
  c = StabilizerConfig{};
  c.phase.patch_px = 100;
  EXPECT_THROW(c.Validate(), Error);
  c = StabilizerConfig{};
  c.correction_decay = 1.5;
  try {
    c.Validate("scenario.stabilization");
    ADD_FAILURE();
  } catch (const Error& e) {
    EXPECT_EQ(e.where(), "scenario.stabilization.correction_decay");
  }
  c = StabilizerConfig{};
  c.method = Method::kGyro;
  EXPECT_THROW(Stabilizer(c, PinholeIntrinsics{}), Error);
}

// A perfect gyro undoes a roll + pan: the output frame's geometry equals the previous
// frame's to <= 0.05 px, measured (a) by mapping grid points and (b) on the images.
TEST(Stabilizer, GyroWithAPerfectGyroUndoesRollAndPan) {
  const Texture tex(31);
  const Eigen::Matrix3d R = Rot(0.015, 0.002, -0.003);  // roll 0.86 deg, pan ~3 px
  Stabilizer s(Config(Method::kGyro, 1.0), kK);
  Image8 out0, valid0, out1, valid1;
  const Image8 prev = Shifted(tex, 0, 0, nullptr);
  s.Process(prev, nullptr, &out0, &valid0);
  EXPECT_EQ(out0, prev);
  const StabilizedFrame f = s.Process(Rotated(tex, R, nullptr), &R, &out1, &valid1);
  ASSERT_TRUE(f.estimate.valid);
  EXPECT_NEAR(f.estimate.droll_rad, RollOf(R), 1e-12);
  const Eigen::Vector2d d = CentreShift(kK, R);
  EXPECT_NEAR(f.estimate.dx_px, d.x(), 1e-9);
  // (a) A scene direction seen at raw pixel p of the current frame must land, through
  // H_out_from_raw, where the previous frame saw it.
  double worst = 0;
  for (int v = 0; v < kH; v += 48) {
    for (int u = 0; u < kW; u += 64) {
      const Eigen::Vector3d dir_cur((u - kK.cx) / kK.fx, (v - kK.cy) / kK.fy, 1);
      const Eigen::Vector3d dir_prev = R * dir_cur;
      const Eigen::Vector2d seen_prev(kK.fx * dir_prev.x() / dir_prev.z() + kK.cx,
                                      kK.fy * dir_prev.y() / dir_prev.z() + kK.cy);
      const Eigen::Vector2d mapped = (f.H_out_from_raw * Eigen::Vector3d(u, v, 1)).hnormalized();
      worst = std::max(worst, (mapped - seen_prev).norm());
    }
  }
  EXPECT_LE(worst, 0.05);
  // (b) The image: the residual shift between the previous frame and the output, measured
  // by the image method, and the interior's difference.
  ImageMotion meter{ImageMethodConfig{}};
  meter.Estimate(prev);
  const MotionEstimate res = meter.Estimate(out1);
  ASSERT_TRUE(res.valid) << res.reason;
  EXPECT_LE(std::hypot(res.dx_px, res.dy_px), 0.05) << res.dx_px << ", " << res.dy_px;
  double sum = 0;
  int n = 0;
  for (int r = 60; r < kH - 60; ++r) {
    for (int c = 60; c < kW - 60; ++c) {
      ASSERT_EQ(valid1.at(r, c), 255);
      sum += std::pow(out1.at(r, c) - prev.at(r, c), 2);
      ++n;
    }
  }
  EXPECT_LE(std::sqrt(sum / n), 1.5);  // one bilinear resampling's blur
  EXPECT_GT(f.invalid_pixels, 0);      // the roll exposes corners
}

TEST(Stabilizer, GyroWithoutAMeasurementDecaysTheCorrection) {
  const Eigen::Matrix3d R = Rot(0, 0, 0.005);
  Stabilizer s(Config(Method::kGyro, 0.5), kK);
  Image8 out, valid;
  const Image8 raw(kW, kH, 100);
  s.Process(raw, nullptr, &out, &valid);
  const StabilizedFrame a = s.Process(raw, &R, &out, &valid);
  const StabilizedFrame b = s.Process(raw, nullptr, &out, &valid);
  EXPECT_FALSE(b.estimate.valid);
  EXPECT_EQ(b.estimate.reason, "no gyro measurement");
  const Eigen::Matrix3d K = IntrinsicMatrix(kK);
  const Eigen::Matrix3d Qa = K.inverse() * a.H_out_from_raw * K,
                        Qb = K.inverse() * b.H_out_from_raw * K;
  EXPECT_NEAR(Eigen::AngleAxisd(Qa).angle(), 0.0025, 1e-9);
  EXPECT_NEAR(Eigen::AngleAxisd(Qb).angle(), 0.00125, 1e-9);
}

// Hybrid: a gyro whose pan is 1.5 px off is corrected by the image; the roll stays the gyro's.
TEST(Stabilizer, HybridTakesTranslationFromTheImageAndRollFromTheGyro) {
  const Texture tex(41);
  Rng noise(3);
  const Eigen::Matrix3d R = Rot(0.004, -0.003, 0.002);
  const Eigen::Vector2d truth = CentreShift(kK, R);
  const Eigen::Matrix3d gyro = WithCentreShift(kK, R, truth + Eigen::Vector2d(1.5, -1.0));
  Stabilizer s(Config(Method::kHybrid), kK);
  Image8 out, valid;
  s.Process(Shifted(tex, 0, 0, &noise), nullptr, &out, &valid);
  const StabilizedFrame f = s.Process(Rotated(tex, R, &noise), &gyro, &out, &valid);
  ASSERT_TRUE(f.estimate.valid) << f.estimate.reason;
  EXPECT_GT(f.estimate.support, 6);
  // The image sees the roll's translation field too; at the centre it is small.
  EXPECT_NEAR(f.estimate.dx_px, truth.x(), 0.15);
  EXPECT_NEAR(f.estimate.dy_px, truth.y(), 0.15);
  EXPECT_NEAR(f.estimate.droll_rad, RollOf(gyro), 1e-4);
  // Gyro alone would be 1.5 px off.
  Stabilizer g(Config(Method::kGyro), kK);
  g.Process(Shifted(tex, 0, 0, &noise), nullptr, &out, &valid);
  EXPECT_NEAR(g.Process(Rotated(tex, R, &noise), &gyro, &out, &valid).estimate.dx_px,
              truth.x() + 1.5, 1e-6);
}

// Image and phase methods on a jittered sequence: with decay 1 every output frame lines
// up with the first (the correction is minus the accumulated pointing offset); with the
// default decay the residual inter-frame motion is at most 10% of the raw one plus error.
TEST(Stabilizer, ImageAndPhaseRemoveJitter) {
  for (Method m : {Method::kImage, Method::kPhase}) {
    for (double decay : {1.0, 0.9}) {
      const Texture tex(51);
      Rng noise(5), jitter(6);
      Stabilizer s(Config(m, decay), kK);
      Image8 out, valid;
      double ox = 0, oy = 0, prev_ox = 0, prev_oy = 0, prev_tx = 0, prev_ty = 0, worst = 0;
      for (int k = 0; k < 12; ++k) {
        if (k > 0) {
          ox = jitter.Uniform(-4, 4);
          oy = jitter.Uniform(-4, 4);
        }
        const StabilizedFrame f = s.Process(Shifted(tex, ox, oy, &noise), nullptr, &out, &valid);
        const double tx = f.H_out_from_raw(0, 2), ty = f.H_out_from_raw(1, 2);
        if (k > 0) {
          ASSERT_TRUE(f.estimate.valid)
              << MethodName(m) << " frame " << k << ": " << f.estimate.reason;
          EXPECT_NEAR(f.estimate.dx_px, ox - prev_ox, 0.25);
          EXPECT_NEAR(f.estimate.dy_px, oy - prev_oy, 0.25);
          // Output motion of the scene between consecutive output frames.
          const double rx = (ox - prev_ox) + tx - prev_tx, ry = (oy - prev_oy) + ty - prev_ty;
          if (decay == 1.0) {
            EXPECT_NEAR(tx, -ox, 0.3) << MethodName(m) << " frame " << k;
            EXPECT_NEAR(ty, -oy, 0.3);
          } else {
            const double bound =
                0.1 * (std::hypot(ox - prev_ox, oy - prev_oy) + std::hypot(prev_tx, prev_ty)) +
                0.25;
            EXPECT_LE(std::hypot(rx, ry), bound) << MethodName(m) << " frame " << k;
          }
          worst = std::max(worst, std::hypot(rx, ry));
        }
        prev_ox = ox;
        prev_oy = oy;
        prev_tx = tx;
        prev_ty = ty;
      }
      std::printf("%s, decay %.1f: worst residual inter-frame motion %.3f px\n", MethodName(m),
                  decay, worst);
    }
  }
}

TEST(Stabilizer, FeaturelessSkyPassesFramesOnUncorrected) {
  for (Method m : {Method::kImage, Method::kPhase}) {
    Stabilizer s(Config(m), kK);
    Rng noise(8);
    Image8 out, valid;
    for (int k = 0; k < 4; ++k) {
      const Image8 raw = testing::Sky(k % 2 == 1, &noise);
      const StabilizedFrame f = s.Process(raw, nullptr, &out, &valid);
      EXPECT_FALSE(f.estimate.valid);
      EXPECT_FALSE(f.estimate.reason.empty());
      EXPECT_EQ(out, raw);
      EXPECT_EQ(f.invalid_pixels, 0);
    }
  }
}

TEST(Stabilizer, LargeAccumulatedCorrectionResets) {
  StabilizerConfig c = Config(Method::kPhase, 1.0);
  c.max_correction_px = 10;
  Stabilizer s(c, kK);
  const Texture tex(61);
  Rng noise(9);
  Image8 out, valid;
  double last_tx = 0;
  for (int k = 0; k < 4; ++k) {  // a pan of 4 px/frame: -4, -8, then -12 > 10 resets
    const StabilizedFrame f = s.Process(Shifted(tex, 4.0 * k, 0, &noise), nullptr, &out, &valid);
    last_tx = f.H_out_from_raw(0, 2);
    if (k == 2) {
      EXPECT_NEAR(last_tx, -8, 0.2);
    }
    if (k == 3) {
      EXPECT_EQ(last_tx, 0);
    }
  }
}

}  // namespace
}  // namespace daasim::stabilize
