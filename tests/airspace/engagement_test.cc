#include "daasim/airspace/engagement.h"

#include <gtest/gtest.h>

#include <cmath>

#include "daasim/core/error.h"
#include "daasim/core/units.h"

namespace daasim::airspace {
namespace {

sim::FrameTruth CpaFrame(const sim::SimConfig& c, const EngagementOptions& o) {
  sim::Simulation s(c, 1);
  return s.Frame(static_cast<int>(std::lround(o.look_ahead_s * o.frame_rate_hz)));
}

TEST(ToSimConfig, FlownTrajectoriesMeetTheSampledGeometryAtTheCpa) {
  const CorrelatedSampler sampler(ReadShippedCorrelatedModel());
  Rng rng(5);
  EngagementOptions o;
  o.look_ahead_s = 30;
  o.look_past_s = 5;
  for (int i = 0; i < 40; ++i) {
    const CorrelatedEncounter e = sampler.Sample(rng);
    o.ownship_aircraft = 1 + i % 2;
    o.aircraft2_above = i % 3 == 0;
    const sim::FrameTruth f = CpaFrame(ToSimConfig(e, o), o);
    const sim::AircraftState& a1 = o.ownship_aircraft == 1 ? f.ownship : f.intruder;
    const sim::AircraftState& a2 = o.ownship_aircraft == 1 ? f.intruder : f.ownship;
    const Eigen::Vector3d r = a2.p_W - a1.p_W;
    // Tolerance: rounding only (the placement flies the same integrator the sim does).
    EXPECT_NEAR(r.head<2>().norm(), e.hmd_m, 1e-6) << i;
    EXPECT_NEAR(r.z(), o.aircraft2_above ? e.vmd_m : -e.vmd_m, 1e-6) << i;
    EXPECT_NEAR(a1.p_W.z(), e.altitude_m, 1e-6);
    // A horizontal closest approach: the miss is perpendicular to the relative velocity.
    const Eigen::Vector2d vr = (a2.v_W - a1.v_W).head<2>();
    if (e.hmd_m > 1 && vr.norm() > 1e-3) {
      EXPECT_NEAR(r.head<2>().normalized().dot(vr.normalized()), 0, 1e-6) << i;
    }
    // chi: in front of (or behind) aircraft 1; beta: the heading difference.
    const Eigen::Vector2d fwd(std::sin(a1.heading_rad), std::cos(a1.heading_rad));
    if (e.hmd_m > 1 && std::abs(r.head<2>().normalized().dot(fwd)) > 1e-6) {
      EXPECT_EQ(r.head<2>().dot(fwd) > 0, e.chi == CpaSide::kFront) << i;
    }
    EXPECT_NEAR(std::remainder(a2.heading_rad - a1.heading_rad - e.beta_rad, 2 * kPi), 0, 1e-9);
    EXPECT_NEAR(std::remainder(a1.heading_rad, 2 * kPi), 0, 1e-9);
  }
}

CorrelatedEncounter Straight(double speed1_kt, double speed2_kt) {
  CorrelatedEncounter e;
  e.altitude_m = 1500 * kFoot_m;
  e.beta_rad = kPi / 2;  // crossing
  e.hmd_m = 100;
  e.vmd_m = 30;
  const double kt = 1852.0 / 3600;
  for (int i = 0; i < 2; ++i) {
    AircraftTrack& a = e.aircraft[i];
    a.speed_mps.assign(50, (i == 0 ? speed1_kt : speed2_kt) * kt);
    a.accel_mps2.assign(50, 0);
    a.vertical_rate_mps.assign(50, 0);
    a.turn_rate_radps.assign(50, 0);
  }
  return e;
}

TEST(ToSimConfig, UnitsAndStraightFlight) {
  const CorrelatedEncounter e = Straight(100, 80);
  EngagementOptions o;
  const sim::SimConfig c = ToSimConfig(e, o);
  EXPECT_EQ(c.trajectory, sim::TrajectoryMode::kSchedule);
  EXPECT_DOUBLE_EQ(c.duration_s, 40);
  sim::Simulation s(c, 1);
  const sim::FrameTruth f0 = s.Frame(0);
  EXPECT_NEAR(f0.ownship.speed_mps, 51.444, 1e-3);  // 100 kt
  EXPECT_NEAR(f0.intruder.speed_mps, 41.156, 1e-3);
  // beta 90 deg: the intruder flies east while the ownship flies north; chi = front puts
  // the miss (perpendicular to the relative velocity (41.156, -51.444)) ahead and to the
  // east, and at t = 0 the intruder is 30 s of its flight west of its CPA position.
  const double east_at_cpa = 100 * 51.444 / std::hypot(41.156, 51.444);
  EXPECT_NEAR(f0.intruder.p_W.x() - f0.ownship.p_W.x(), east_at_cpa - 30 * 41.156, 0.05);
}

TEST(ToSimConfig, ClosedLoopStillCommandsTheOwnship) {
  const CorrelatedEncounter e = Straight(100, 80);
  EngagementOptions o;
  sim::Simulation s(ToSimConfig(e, o), 1);
  sim::FrameTruth f;
  ASSERT_TRUE(s.Step(&f));
  s.CommandOwnship({51.444, DegToRad(3.0), 2.0}, 1.0);
  for (int k = 0; k < 30; ++k) ASSERT_TRUE(s.Step(&f));
  EXPECT_GT(f.ownship.p_W.z(), e.altitude_m - 1500 + 1);  // climbing
  EXPECT_GT(std::abs(f.ownship.heading_rad), 0.05);       // turning
}

TEST(ToSimConfig, RejectsOptionsThatDoNotFit) {
  const CorrelatedEncounter e = Straight(100, 80);
  EngagementOptions o;
  o.look_ahead_s = 41;  // before the series starts (CPA at 40 s)
  EXPECT_THROW(ToSimConfig(e, o), Error);
  o.look_ahead_s = 10.5;
  EXPECT_THROW(ToSimConfig(e, o), Error);
  o = {};
  o.ownship_aircraft = 3;
  EXPECT_THROW(ToSimConfig(e, o), Error);
  o = {};
  o.base.integration_step_s = 0.3;
  EXPECT_THROW(ToSimConfig(e, o), Error);
  CorrelatedEncounter accel = e;
  accel.aircraft[0].speed_mps[10] += 2;
  o = {};
  o.ownship_max_accel_mps2 = 0.5;
  EXPECT_THROW(ToSimConfig(accel, o), Error);
}

}  // namespace
}  // namespace daasim::airspace
