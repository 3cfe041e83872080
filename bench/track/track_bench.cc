// Tracker::Update per frame with 1, 4 and 16 measurements and 1 or 10 existing
// (confirmed) tracks, and MeasureExtentPx per declaration, on one core. Tracks are
// well-separated constant-rate targets; the measurements beyond one per track are clutter
// spread over the paper's field of view, so each frame also spawns and deletes
// tentative tracks as in a cluttered scene.
// Rerun: track_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true

#include <benchmark/benchmark.h>

#include <cmath>
#include <vector>

#include "bench_stats.h"
#include "daasim/core/rng.h"
#include "daasim/core/units.h"
#include "daasim/track/extent.h"
#include "daasim/track/geometry.h"
#include "daasim/track/tracker.h"

namespace daasim::track {
namespace {

constexpr double kT = 1.0 / 15;

void BM_TrackerUpdate(benchmark::State& state) {
  const int n_meas = static_cast<int>(state.range(0));
  const int n_tracks = static_cast<int>(state.range(1));
  Tracker tracker;
  Rng rng(1);
  const double half_az = DegToRad(51.4) / 2, half_el = DegToRad(39.5) / 2;
  std::vector<BearingMeasurement> m;
  auto frame = [&](int k, bool clutter) {
    m.clear();
    for (int i = 0; i < n_tracks && i < n_meas; ++i) {
      BearingMeasurement b;
      b.los_W = AzElToLos_W({-0.4 + 0.08 * i + 1e-3 * k * kT, 0.05});
      m.push_back(b);
    }
    for (int i = static_cast<int>(m.size()); clutter && i < n_meas; ++i) {
      BearingMeasurement b;
      b.los_W = AzElToLos_W({rng.Uniform(-half_az, half_az), rng.Uniform(-half_el, half_el)});
      m.push_back(b);
    }
  };
  int k = 0;
  for (; k < 10; ++k) {  // confirm the targets' tracks first
    frame(k, false);
    tracker.Update(k * kT, m);
  }
  for (auto _ : state) {
    frame(k, true);
    tracker.Update(k * kT, m);
    ++k;
    benchmark::DoNotOptimize(tracker.tracks().data());
  }
  state.counters["tracks"] = static_cast<double>(tracker.tracks().size());
}
BENCHMARK(BM_TrackerUpdate)
    ->ArgNames({"meas", "tracks"})
    ->ArgsProduct({{1, 4, 16}, {1, 10}})
    ->ComputeStatistics("min", bench::Min)
    ->Unit(benchmark::kMicrosecond);

void BM_MeasureExtentPx(benchmark::State& state) {
  const double d = static_cast<double>(state.range(0));
  Image8 img(64, 64, 0);
  for (int r = 0; r < 64; ++r)
    for (int c = 0; c < 64; ++c)
      if (std::hypot(r - 32, c - 32) <= d / 2) img.at(r, c) = 200;
  const ExtentConfig cfg;
  for (auto _ : state) benchmark::DoNotOptimize(MeasureExtentPx(img, 32, 32, cfg));
}
BENCHMARK(BM_MeasureExtentPx)
    ->ArgName("diameter_px")
    ->Arg(1)
    ->Arg(4)
    ->Arg(12)
    ->ComputeStatistics("min", bench::Min)
    ->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace daasim::track
