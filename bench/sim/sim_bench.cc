#include <benchmark/benchmark.h>

#include <sstream>

#include "daasim/sim/simulation.h"

namespace daasim::sim {
namespace {

// One frame of state + truth (two aircraft, camera, jitter), streamed forwards; the
// simulation restarts when it reaches its end so every iteration is one frame.
void RunFrames(benchmark::State& state, SimConfig cfg) {
  Simulation sim(cfg, 1);
  FrameTruth f;
  for (auto _ : state) {
    if (!sim.Step(&f)) {
      sim.Reset();
      sim.Step(&f);
    }
    benchmark::DoNotOptimize(f);
  }
  state.SetItemsProcessed(state.iterations());
}

void BM_FrameHeadOnModerateJitter(benchmark::State& state) {
  RunFrames(state, PresetEngagement("paper1_head_on"));
}
BENCHMARK(BM_FrameHeadOnModerateJitter);

void BM_FrameWaypointsTurbulenceBandLimitedJitter(benchmark::State& state) {
  SimConfig c;
  c.trajectory = TrajectoryMode::kWaypoints;
  c.ownship_path.points = {{{0, 0, 450}, 25}, {{0, 1500, 450}, 25}, {{1500, 1500, 480}, 28}};
  c.intruder_path.points = {{{800, 2500, 460}, 22}, {{800, -500, 460}, 22}};
  c.ownship_turbulence.enabled = true;
  c.intruder_turbulence.enabled = true;
  c.jitter.level = JitterLevel::kExtreme;
  c.jitter.model = JitterModel::kBandLimited;
  c.jitter.roll_max_deg = 0.3;
  c.duration_s = 120;
  RunFrames(state, c);
}
BENCHMARK(BM_FrameWaypointsTurbulenceBandLimitedJitter);

// Frame plus its CSV row, as the app would write it.
void BM_FrameAndCsvRow(benchmark::State& state) {
  Simulation sim(PresetEngagement("paper1_head_on"), 1);
  std::ostringstream out;
  TruthCsvWriter w(out);
  FrameTruth f;
  for (auto _ : state) {
    if (!sim.Step(&f)) {
      sim.Reset();
      sim.Step(&f);
      out.str({});
    }
    w.WriteRow(f);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_FrameAndCsvRow);

}  // namespace
}  // namespace daasim::sim
