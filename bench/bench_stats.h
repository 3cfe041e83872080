#pragma once
// Statistics added to the benchmarks' aggregates. The development VM's vCPUs are shared
// with other guests, so one repetition's time can swing 2–3×: the minimum over
// repetitions estimates the uncontended cost, the median the typical one. Run with
// --benchmark_repetitions=N to get them.

#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <vector>

namespace daasim::bench {

inline double Min(const std::vector<double>& v) {
  return v.empty() ? 0.0 : *std::min_element(v.begin(), v.end());
}

// The detector benchmarks' convention: one iteration is one frame, timed on the wall
// clock (threads included), reported in ms, with the min aggregate. Use ->Apply(PerFrame).
inline void PerFrame(benchmark::internal::Benchmark* b) {
  b->UseRealTime()->ComputeStatistics("min", Min)->Unit(benchmark::kMillisecond);
}

// A against B, interleaved in blocks: each iteration times `block` calls of a(k), then
// `block` calls of b(k), so host drift (another guest taking the vCPU for a second)
// falls on both alike instead of on whichever ran in that second. Counters: speedup =
// time(a) / time(b), and ms per call of each.
template <class A, class B>
void Interleaved(benchmark::State& state, int block, A&& a, B&& b) {
  using Clock = std::chrono::steady_clock;
  double ta = 0, tb = 0;
  long calls = 0;
  for (auto _ : state) {
    const auto t0 = Clock::now();
    for (int k = 0; k < block; ++k) a(k);
    const auto t1 = Clock::now();
    for (int k = 0; k < block; ++k) b(k);
    ta += std::chrono::duration<double>(t1 - t0).count();
    tb += std::chrono::duration<double>(Clock::now() - t1).count();
    calls += block;
  }
  state.counters["speedup"] = tb > 0 ? ta / tb : 0;
  state.counters["ms_a"] = calls > 0 ? 1e3 * ta / calls : 0;
  state.counters["ms_b"] = calls > 0 ? 1e3 * tb / calls : 0;
}

}  // namespace daasim::bench
