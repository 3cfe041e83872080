#include "daasim/sim/jitter.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "daasim/core/units.h"
#include "daasim/sim/simulation.h"

namespace daasim::sim {
namespace {

// Apparent background motion between two frames, measured only from the two camera
// poses: far-away points (directions) seen on a 5x5 grid over the central quarter of
// frame k-1 are projected into frame k; the median displacement, px.
double MeasuredBackgroundShift(const CameraIntrinsics& k, const CameraPose& prev,
                               const CameraPose& cur) {
  std::vector<double> shifts;
  for (int i = -2; i <= 2; ++i) {
    for (int j = -2; j <= 2; ++j) {
      const PixelPos p0{k.cx + i * k.width / 16.0, k.cy + j * k.height / 16.0};
      const Eigen::Vector3d dir_W = prev.R_WC * BackProject(k, p0);
      const auto p1 = Project(k, cur.R_WC.transpose() * dir_W);
      shifts.push_back(std::hypot(p1->u - p0.u, p1->v - p0.v));
    }
  }
  std::nth_element(shifts.begin(), shifts.begin() + shifts.size() / 2, shifts.end());
  return shifts[shifts.size() / 2];
}

struct Case {
  JitterLevel level;
  JitterModel model;
  double lo, hi;
};

class JitterBandTest : public ::testing::TestWithParam<Case> {};

// Straight, level, turbulence-free flight: all background motion is jitter. The stated
// fraction: at least 99% of 1500 frames inside [lo, hi] (no tolerance), all within
// 2% of it, and the truth's (dx, dy) agrees with the measurement to 0.1 px.
TEST_P(JitterBandTest, MeasuredBackgroundMotionLiesInTheLevelsBand) {
  const Case c = GetParam();
  SimConfig cfg;
  cfg.encounter.time_to_cpa_s = 200;
  cfg.duration_s = 100;
  cfg.jitter.level = c.level;
  cfg.jitter.model = c.model;
  if (c.level == JitterLevel::kCustom) {
    cfg.jitter.min_px = c.lo;
    cfg.jitter.max_px = c.hi;
  }
  Simulation sim(cfg, 2024);
  FrameTruth prev, cur;
  ASSERT_TRUE(sim.Step(&prev));
  int in_band = 0, near_band = 0, n = 0;
  double max_truth_err = 0, sum = 0;
  while (sim.Step(&cur)) {
    const double m = MeasuredBackgroundShift(sim.intrinsics(), prev.camera, cur.camera);
    in_band += m >= c.lo && m <= c.hi;
    const double tol = 0.02 * (c.hi - c.lo);
    near_band += m >= c.lo - tol && m <= c.hi + tol;
    max_truth_err =
        std::max(max_truth_err, std::abs(std::hypot(cur.jitter.dx_px, cur.jitter.dy_px) - m));
    sum += m;
    ++n;
    prev = cur;
  }
  ASSERT_EQ(n, 1500);
  EXPECT_GE(in_band, 0.99 * n) << "mean " << sum / n;
  EXPECT_EQ(near_band, n);
  EXPECT_LT(max_truth_err, 0.1);
  // The band is used, not just hit: the mean sits inside the band's middle half.
  const double mean = sum / n;
  EXPECT_GT(mean, c.lo + 0.25 * (c.hi - c.lo));
  EXPECT_LT(mean, c.hi - 0.25 * (c.hi - c.lo));
}

std::string CaseName(const ::testing::TestParamInfo<Case>& info) {
  static const char* const kLevels[] = {"None", "Low", "Moderate", "Extreme", "Custom"};
  return std::string(kLevels[static_cast<int>(info.param.level)]) +
         (info.param.model == JitterModel::kIndependent ? "Independent" : "BandLimited");
}

INSTANTIATE_TEST_SUITE_P(
    Levels, JitterBandTest,
    ::testing::Values(Case{JitterLevel::kLow, JitterModel::kIndependent, 0, 1},
                      Case{JitterLevel::kModerate, JitterModel::kIndependent, 1, 3},
                      Case{JitterLevel::kExtreme, JitterModel::kIndependent, 4, 8},
                      Case{JitterLevel::kCustom, JitterModel::kIndependent, 2, 2.5},
                      Case{JitterLevel::kLow, JitterModel::kBandLimited, 0, 1},
                      Case{JitterLevel::kModerate, JitterModel::kBandLimited, 1, 3},
                      Case{JitterLevel::kExtreme, JitterModel::kBandLimited, 4, 8},
                      Case{JitterLevel::kCustom, JitterModel::kBandLimited, 5, 12}),
    CaseName);

TEST(JitterTest, ExtremeUpperBoundIsSettable) {
  JitterConfig j;
  j.level = JitterLevel::kExtreme;
  EXPECT_DOUBLE_EQ(j.Band().max_px, 8);
  j.extreme_max_px = 12;
  EXPECT_DOUBLE_EQ(j.Band().min_px, 4);
  EXPECT_DOUBLE_EQ(j.Band().max_px, 12);
}

TEST(JitterTest, IndependentModelDirectionsAreSpreadAndPointingStaysLeashed) {
  JitterConfig j;
  j.level = JitterLevel::kExtreme;
  JitterProcess p(j, CameraConfig{}.Intrinsics(), 15, 77);
  int quadrant[4] = {0, 0, 0, 0};
  double max_offset = 0;
  p.Next();
  for (int i = 0; i < 4000; ++i) {
    const JitterSample s = p.Next();
    quadrant[(s.dx_px >= 0) + 2 * (s.dy_px >= 0)]++;
    max_offset = std::max(max_offset, std::hypot(s.offset_u_px, s.offset_v_px));
  }
  for (int q : quadrant) EXPECT_GT(q, 800);
  EXPECT_LE(max_offset, 24 + 1e-9);  // auto leash: 3 x 8 px
}

// Vector autocorrelation of consecutive displacements after undoing the vibration's
// rotation per frame (either sense): ~1 for the band-limited model, ~0 for independent.
double RotatedLag1Correlation(JitterModel model) {
  JitterConfig j;
  j.level = JitterLevel::kModerate;
  j.model = model;
  JitterProcess p(j, CameraConfig{}.Intrinsics(), 15, 5);
  p.Next();
  const double step = 2 * kPi * j.vibration_hz / 15;
  double best = -1;
  for (double sense : {1.0, -1.0}) {
    const Eigen::Rotation2Dd rot(sense * step);
    JitterProcess q = p;
    Eigen::Vector2d prev(0, 0);
    double c0 = 0, c1 = 0;
    for (int i = 0; i < 3000; ++i) {
      const JitterSample s = q.Next();
      const Eigen::Vector2d d(s.dx_px, s.dy_px);
      c0 += d.squaredNorm();
      c1 += d.dot(rot * prev);
      prev = d;
    }
    best = std::max(best, c1 / c0);
  }
  return best;
}

TEST(JitterTest, BandLimitedModelIsTemporallyCorrelated) {
  EXPECT_GT(RotatedLag1Correlation(JitterModel::kBandLimited), 0.6);
  EXPECT_LT(RotatedLag1Correlation(JitterModel::kIndependent), 0.1);
}

TEST(JitterTest, RotationPutsTheBoresightAtTheOffset) {
  const CameraIntrinsics k = CameraConfig{}.Intrinsics();
  const Eigen::Matrix3d R_CJ = JitterRotation(k, 6.5, -3.25, DegToRad(0.4));
  const auto px = Project(k, R_CJ.transpose() * Eigen::Vector3d::UnitZ());
  EXPECT_NEAR(px->u, k.cx + 6.5, 1e-9);
  EXPECT_NEAR(px->v, k.cy - 3.25, 1e-9);
  EXPECT_NEAR((R_CJ * R_CJ.transpose() - Eigen::Matrix3d::Identity()).norm(), 0, 1e-12);
}

TEST(JitterTest, RollJitterRotatesAboutTheAxisWithinItsBound) {
  JitterConfig j;
  j.level = JitterLevel::kLow;
  j.roll_max_deg = 0.5;
  JitterProcess p(j, CameraConfig{}.Intrinsics(), 15, 3);
  double max_roll = 0;
  bool nonzero = false;
  for (int i = 0; i < 500; ++i) {
    const JitterSample s = p.Next();
    max_roll = std::max(max_roll, std::abs(s.roll_rad));
    nonzero |= s.droll_rad != 0;
  }
  EXPECT_TRUE(nonzero);
  EXPECT_LE(max_roll, DegToRad(0.5));
}

TEST(JitterTest, SameSeedSameJitterDifferentSeedDifferent) {
  JitterConfig j;
  j.level = JitterLevel::kModerate;
  const CameraIntrinsics k = CameraConfig{}.Intrinsics();
  for (JitterModel m : {JitterModel::kIndependent, JitterModel::kBandLimited}) {
    j.model = m;
    JitterProcess a(j, k, 15, 1), b(j, k, 15, 1), c(j, k, 15, 2);
    bool differs = false;
    for (int i = 0; i < 100; ++i) {
      const JitterSample sa = a.Next(), sb = b.Next(), sc = c.Next();
      EXPECT_EQ(sa.dx_px, sb.dx_px);
      EXPECT_EQ(sa.dy_px, sb.dy_px);
      differs |= sa.dx_px != sc.dx_px;
    }
    EXPECT_TRUE(differs);
  }
}

}  // namespace
}  // namespace daasim::sim
