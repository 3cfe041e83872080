// EngagementRun, the step API of the per-frame loop: stepping by hand gives what
// RunScenario gives, the pipelined and serial loops agree bit for bit, and an ownship
// command between frames changes the flown (and seen) engagement from then on only.
#include <gtest/gtest.h>

#include <filesystem>

#include "daasim/core/error.h"
#include "daasim/core/units.h"
#include "daasim/pipeline/run.h"
#include "daasim/scenarios/scenario.h"

namespace daasim::pipeline {
namespace {

scenarios::ScenarioConfig ShortScenario() {
  scenarios::ScenarioConfig c = scenarios::DefaultScenario();
  c.max_frames = 24;
  c.output.plots = false;
  return c;
}

RunOptions Quiet(bool pipelined) {
  RunOptions o;
  o.quiet = true;
  o.pipelined = pipelined;
  return o;
}

void ExpectSameSummary(const eval::RunSummary& a, const eval::RunSummary& b) {
  EXPECT_EQ(a.frames, b.frames);
  EXPECT_EQ(a.frames_in_view, b.frames_in_view);
  EXPECT_EQ(a.false_alarms, b.false_alarms);
  EXPECT_EQ(a.tracking_fraction, b.tracking_fraction);
  EXPECT_EQ(a.mean_tdsnr_db, b.mean_tdsnr_db);
  EXPECT_EQ(a.mean_fdsnr_db, b.mean_fdsnr_db);
  EXPECT_EQ(a.mean_delta_dsnr_db, b.mean_delta_dsnr_db);
}

TEST(EngagementRunTest, SteppingByHandGivesRunScenariosFiguresAndEveryFrameOnce) {
  const scenarios::ScenarioConfig config = ShortScenario();
  const RunResult whole = RunScenario(config, Quiet(true));
  EngagementRun run(config, Quiet(false));
  EXPECT_EQ(run.frames(), 24);
  int expected_frame = 0;
  while (run.Step()) {
    const FrameRecord& r = run.last_frame();
    EXPECT_EQ(r.truth.frame, expected_frame++);
    ASSERT_EQ(r.detections.size(), 2u);
    EXPECT_EQ(r.detections[0].algorithm, "hmm");
    EXPECT_EQ(r.detections[1].algorithm, "viterbi");
  }
  EXPECT_EQ(run.frames_done(), 24);
  EXPECT_FALSE(run.Step()) << "stepping past the end does nothing";
  const RunResult stepped = run.Finish();
  EXPECT_EQ(stepped.frames, whole.frames);
  ExpectSameSummary(stepped.hmm.summary, whole.hmm.summary);
  ExpectSameSummary(stepped.viterbi.summary, whole.viterbi.summary);
  EXPECT_THROW(run.Finish(), Error);
}

TEST(EngagementRunTest, OnlyTheScenariosAlgorithmsRun) {
  scenarios::ScenarioConfig config = ShortScenario();
  config.detector.algorithms = scenarios::Algorithms::kViterbi;
  EngagementRun run(config, Quiet(false));
  ASSERT_TRUE(run.Step());
  ASSERT_EQ(run.last_frame().detections.size(), 1u);
  EXPECT_EQ(run.last_frame().detections[0].algorithm, "viterbi");
  const RunResult r = run.Finish();
  EXPECT_FALSE(r.hmm.enabled);
  EXPECT_TRUE(r.viterbi.enabled);
}

TEST(EngagementRunTest, AnOwnshipTurnChangesTheEngagementFromTheNextFrameOn) {
  const scenarios::ScenarioConfig config = ShortScenario();
  EngagementRun planned(config, Quiet(false)), turned(config, Quiet(false));
  for (int k = 0; k < 10; ++k) {
    ASSERT_TRUE(planned.Step());
    ASSERT_TRUE(turned.Step());
    EXPECT_EQ(planned.last_frame().truth.ownship.p_W, turned.last_frame().truth.ownship.p_W);
  }
  const sim::AircraftState own = turned.last_frame().truth.ownship;
  turned.CommandOwnship({own.speed_mps, DegToRad(10.0), 0.0}, 1.0);
  ASSERT_TRUE(planned.Step());
  ASSERT_TRUE(turned.Step());
  const auto& a = planned.last_frame().truth;
  const auto& b = turned.last_frame().truth;
  EXPECT_GT(b.ownship.heading_rad, a.ownship.heading_rad) << "a right turn raises the heading";
  // The intruder is where it was; the camera turned with the ownship, so it sees the
  // intruder elsewhere in the image.
  EXPECT_EQ(a.intruder.p_W, b.intruder.p_W);
  EXPECT_NE(a.centre_px.u, b.centre_px.u);
}

TEST(EngagementRunTest, APipelinedRunRefusesOwnshipCommands) {
  EngagementRun run(ShortScenario(), Quiet(true));
  ASSERT_TRUE(run.Step());
  EXPECT_THROW(run.CommandOwnship({20.0, 0.1, 0.0}, 1.0), Error);
}

TEST(EngagementRunTest, AnUnfinishedRunLeavesNoOutputFolder) {
  const std::string dir = testing::TempDir() + "/engagement_run_unfinished";
  {
    RunOptions o = Quiet(true);
    o.out_dir = dir;
    EngagementRun run(ShortScenario(), o);
    ASSERT_TRUE(run.Step());
  }
  EXPECT_FALSE(std::filesystem::exists(dir));
}

}  // namespace
}  // namespace daasim::pipeline
