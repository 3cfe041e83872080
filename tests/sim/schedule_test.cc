#include <gtest/gtest.h>

#include "daasim/core/error.h"
#include "daasim/core/units.h"
#include "daasim/sim/simulation.h"

namespace daasim::sim {
namespace {

ScheduledFlightConfig Plan(double east_m) {
  ScheduledFlightConfig s;
  s.initial.p_W = Eigen::Vector3d(east_m, 0, 500);
  s.initial.speed_mps = 30;
  s.initial.v_W = Eigen::Vector3d(0, 30, 0);
  s.max_accel_mps2 = 2;
  s.commands = {{0, {30, 0, 0}}, {2, {34, DegToRad(6.0), 1}}, {4, {34, 0, 0}}};
  return s;
}

TEST(ScheduleMode, FliesTheScheduleWithStepKinematics) {
  SimConfig c;
  c.trajectory = TrajectoryMode::kSchedule;
  c.ownship_schedule = Plan(0);
  c.intruder_schedule = Plan(200);
  c.duration_s = 6;
  Simulation sim(c, 1);
  const FrameTruth f = sim.Frame(static_cast<int>(5 * c.frame_rate_hz));
  AircraftState x = c.ownship_schedule.initial;
  for (int k = 0; k < 500; ++k) {
    StepKinematics(c.ownship_schedule.CommandAt(k * 0.01), 2, 0.01, &x);
  }
  EXPECT_NEAR((f.ownship.p_W - x.p_W).norm(), 0, 1e-9);
  EXPECT_NEAR(f.ownship.speed_mps, 34, 1e-9);                // accelerated 2 m/s^2 for 2 s
  EXPECT_NEAR(f.ownship.heading_rad, DegToRad(12.0), 1e-9);  // 6 deg/s for 2 s
  EXPECT_NEAR(f.ownship.p_W.z(), 502, 1e-9);                 // 1 m/s for 2 s
  EXPECT_NEAR((f.intruder.p_W - f.ownship.p_W - Eigen::Vector3d(200, 0, 0)).norm(), 0, 1e-9);
  EXPECT_EQ(c.ownship_schedule.CommandAt(1.999).speed_mps, 30);
  EXPECT_EQ(c.ownship_schedule.CommandAt(2.0).speed_mps, 34);
  EXPECT_EQ(c.ownship_schedule.CommandAt(99).turn_rate_radps, 0);
}

TEST(ScheduleMode, Validates) {
  SimConfig c;
  c.trajectory = TrajectoryMode::kSchedule;
  c.ownship_schedule = Plan(0);
  c.intruder_schedule = Plan(0);
  c.intruder_schedule.commands.clear();
  EXPECT_THROW(c.Validate(), Error);
  c.intruder_schedule = Plan(0);
  c.intruder_schedule.commands[0].t_s = 1;
  EXPECT_THROW(c.Validate(), Error);
  c.intruder_schedule = Plan(0);
  c.intruder_schedule.commands[2].t_s = 2;
  EXPECT_THROW(c.Validate(), Error);
  c.intruder_schedule = Plan(0);
  c.intruder_schedule.max_accel_mps2 = -1;
  EXPECT_THROW(c.Validate(), Error);
  c.intruder_schedule = Plan(0);
  EXPECT_NO_THROW(c.Validate());
}

}  // namespace
}  // namespace daasim::sim
