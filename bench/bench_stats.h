#pragma once
// Statistics added to the benchmarks' aggregates. The development VM's vCPUs are shared
// with other guests, so one repetition's time can swing 2–3×: the minimum over
// repetitions estimates the uncontended cost, the median the typical one. Run with
// --benchmark_repetitions=N to get them.

#include <benchmark/benchmark.h>

#include <algorithm>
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

}  // namespace daasim::bench
