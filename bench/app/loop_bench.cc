// The whole loop of `daasim run` (sim → render → stabilise → CMO → HMM bank + Viterbi →
// eval, no outputs) on the embedded default scenario at 1024×768 — the whole engagement,
// run's own start-up (GL context, cloud texture, likelihood table) included: frames per
// second of wall time. Baselines in the same run: every stage on the calling thread, and
// the pipelined loop without stabilisation.
#include <benchmark/benchmark.h>

#include "daasim/pipeline/run.h"
#include "daasim/scenarios/scenario.h"

namespace daasim::pipeline {
namespace {

void RunLoop(benchmark::State& state, bool pipelined,
             stabilize::Method method = stabilize::Method::kNone) {
  scenarios::ScenarioConfig config = scenarios::DefaultScenario();
  config.output.plots = false;
  config.stabilization.method = method;
  if (method != stabilize::Method::kNone) {
    // The paper's flight-test input: raw extreme jitter for the stage to take out.
    config.sim.jitter.level = sim::JitterLevel::kExtreme;
    config.sim.jitter.model = sim::JitterModel::kBandLimited;
  }
  RunOptions options;  // empty out_dir: nothing written
  options.quiet = true;
  options.pipelined = pipelined;
  StageTimes last;
  int64_t frames = 0;
  for (auto _ : state) {
    const RunResult r = RunScenario(config, options);
    frames += r.frames;
    last = r.times;
  }
  state.SetItemsProcessed(frames);  // items/s = frames per second
  const double n = last.frames > 0 ? last.frames : 1;
  state.counters["render_ms"] = 1e3 * last.render_s / n;
  state.counters["stabilize_ms"] = 1e3 * last.stabilize_s / n;
  state.counters["hmm_ms"] = 1e3 * last.hmm_s / n;
  state.counters["viterbi_ms"] = 1e3 * last.viterbi_s / n;
  state.counters["eval_ms"] = 1e3 * last.eval_s / n;
}

void BM_WholeLoopPipelined(benchmark::State& state) { RunLoop(state, true); }
BENCHMARK(BM_WholeLoopPipelined)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(1);

void BM_WholeLoopSerial(benchmark::State& state) { RunLoop(state, false); }
BENCHMARK(BM_WholeLoopSerial)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(1);

void BM_WholeLoopPipelinedImageStabilized(benchmark::State& state) {
  RunLoop(state, true, stabilize::Method::kImage);
}
BENCHMARK(BM_WholeLoopPipelinedImageStabilized)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(1);

void BM_WholeLoopPipelinedGyroStabilized(benchmark::State& state) {
  RunLoop(state, true, stabilize::Method::kGyro);
}
BENCHMARK(BM_WholeLoopPipelinedGyroStabilized)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(1);

}  // namespace
}  // namespace daasim::pipeline
