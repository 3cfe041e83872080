// Simulation::CommandOwnship: the closed-loop hook. Physics checked: frames before the
// command are untouched, afterwards the ownship turns at the commanded rate and climbs
// at the commanded rate, and the intruder's flight does not notice.
#include <gtest/gtest.h>

#include <cmath>

#include "daasim/core/error.h"
#include "daasim/core/units.h"
#include "daasim/sim/simulation.h"

namespace daasim::sim {
namespace {

TEST(OwnshipCommandTest, FramesBeforeTheCommandAreUnchangedAndAfterItTheOwnshipTurnsAndClimbs) {
  const SimConfig cfg = PresetEngagement("paper1_head_on");
  Simulation planned(cfg, 5), commanded(cfg, 5);
  constexpr int kCommandFrame = 30;
  FrameTruth a, b;
  for (int k = 0; k < kCommandFrame; ++k) {
    ASSERT_TRUE(planned.Step(&a));
    ASSERT_TRUE(commanded.Step(&b));
    EXPECT_EQ(a.ownship.p_W, b.ownship.p_W);
  }
  const double speed = b.ownship.speed_mps;
  const double turn_radps = DegToRad(6.0), climb_mps = 2.0;
  commanded.CommandOwnship({speed, turn_radps, climb_mps}, 1.0);
  const double heading0 = b.ownship.heading_rad, z0 = b.ownship.p_W.z();
  constexpr int kFrames = 60;  // 4 s at 15 Hz
  for (int k = 0; k < kFrames; ++k) {
    ASSERT_TRUE(planned.Step(&a));
    ASSERT_TRUE(commanded.Step(&b));
    EXPECT_EQ(a.intruder.p_W, b.intruder.p_W) << "the intruder must not feel the ownship's command";
  }
  const double dt = kFrames / cfg.frame_rate_hz;
  double turned = b.ownship.heading_rad - heading0;
  turned = std::remainder(turned, 2 * kPi);
  EXPECT_NEAR(turned, turn_radps * dt, 1e-3 * turn_radps * dt + 1e-6);
  EXPECT_NEAR(b.ownship.p_W.z() - z0, climb_mps * dt, 0.02 * climb_mps * dt);
  EXPECT_NEAR(b.ownship.speed_mps, speed, 1e-9);
  EXPECT_GT((a.ownship.p_W - b.ownship.p_W).norm(), 1.0) << "the command changed nothing";
}

TEST(OwnshipCommandTest, ACommandedFlightCannotBeReplayedAndBadCommandsAreRefused) {
  Simulation sim(PresetEngagement("paper1_head_on"), 1);
  FrameTruth t;
  for (int k = 0; k < 5; ++k) ASSERT_TRUE(sim.Step(&t));
  EXPECT_THROW(sim.CommandOwnship({0.0, 0.0, 0.0}, 1.0), Error);
  EXPECT_THROW(sim.CommandOwnship({20.0, std::nan(""), 0.0}, 1.0), Error);
  EXPECT_THROW(sim.CommandOwnship({20.0, 0.0, 0.0}, -1.0), Error);
  sim.CommandOwnship({t.ownship.speed_mps, 0.1, 0.0}, 1.0);
  ASSERT_TRUE(sim.Step(&t));
  EXPECT_THROW(sim.Frame(2), Error);
  EXPECT_NO_THROW(sim.Frame(t.frame)) << "the same frame again is no replay";
}

}  // namespace
}  // namespace daasim::sim
