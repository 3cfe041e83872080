// The parametric tier must reach >= 10^4 encounters per CPU-minute including kinematics
// (issue 15 item 6): 6 ms per encounter in all, so the sensor part must be far below.

#include <benchmark/benchmark.h>

#include "bench_stats.h"
#include "daasim/surrogate/fit.h"
#include "surrogate/synthetic_runs.h"

namespace daasim::surrogate {
namespace {

// One encounter: 900 frames (60 s at 15 Hz) of an approach from 5 km, sampled whole
// (declaration chain, bearing errors, false declarations).
void BM_SampleEncounter900Frames(benchmark::State& state) {
  const SensorModel m = testing::TrueModel();
  std::vector<FrameFeatures> x(900);
  for (size_t k = 0; k < x.size(); ++k) {
    const double range = 5000 - 5.0 * static_cast<double>(k);
    x[k] = {range, 12.0 * 1200.0 / range, true, k % 2 == 0, 0.8, 20};
  }
  std::vector<SampledFrame> out(x.size());
  Rng rng(1);
  int64_t declared = 0;
  for (auto _ : state) {
    SampleRun(m, x, rng, out);
    declared += out.back().declared;
    benchmark::DoNotOptimize(out.data());
  }
  // A rate per second of CPU time times 60 (the console appends "/s" to every rate).
  state.counters["encounters_per_cpu_minute"] = benchmark::Counter(
      60.0 * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(x.size()));
  benchmark::DoNotOptimize(declared);
}
BENCHMARK(BM_SampleEncounter900Frames)
    ->Unit(benchmark::kMicrosecond)
    ->ComputeStatistics("min", bench::Min);

// The fit on 10^5 rows (334 runs x 300 frames) of the synthetic detector.
void BM_Fit100kRows(benchmark::State& state) {
  testing::SyntheticOptions opt;
  opt.runs = 334;
  const auto rows = testing::SyntheticRuns(testing::TrueModel(), opt, 5);
  int iterations = 0;
  for (auto _ : state) {
    const SensorModel m = FitSensorModel(rows, SensorModelConfig{});
    iterations = m.diagnostics.iterations;
    benchmark::DoNotOptimize(m.declaration.intercept);
  }
  state.counters["newton_iterations"] = iterations;
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(rows.size()));
}
BENCHMARK(BM_Fit100kRows)->Unit(benchmark::kMillisecond)->ComputeStatistics("min", bench::Min);

}  // namespace
}  // namespace daasim::surrogate
