// Viterbi filter at 1024×768 on CMO-like frames, 1 and 2 threads, NMS on (radius 2,
// the default) and off. One iteration is one Step, so the reported (wall-clock) time is
// ms per frame. Rerun: detector_bench --benchmark_filter=Viterbi --benchmark_repetitions=5

#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "bench_stats.h"
#include "daasim/core/rng.h"
#include "daasim/detector/viterbi.h"

namespace daasim::detector {
namespace {

constexpr int kWidth = 1024, kHeight = 768, kFrames = 8;

// CMO output of a noisy sky: mostly small values, a few bright points, one of them
// moving one pixel per frame.
std::vector<Image8> CmoLikeFrames() {
  Rng rng(7);
  std::vector<Image8> frames;
  for (int k = 0; k < kFrames; ++k) {
    Image8 y(kWidth, kHeight);
    for (size_t i = 0; i < y.size(); ++i) {
      y.data()[i] = static_cast<uint8_t>(std::min(255.0, std::abs(rng.Normal(0, 6))));
    }
    for (int n = 0; n < 10; ++n) {
      y.at(rng.UniformInt(0, kHeight - 1), rng.UniformInt(0, kWidth - 1)) = 200;
    }
    y.at(300 + k, 400 + k) = 120;
    frames.push_back(std::move(y));
  }
  return frames;
}

void BM_Viterbi(benchmark::State& state) {
  const std::vector<Image8> frames = CmoLikeFrames();
  ViterbiFilter filter(
      ViterbiConfig{0.75, static_cast<int>(state.range(1)), static_cast<int>(state.range(0))});
  filter.Step(frames[0]);  // frame 1 sizes everything; time the steady state
  size_t k = 1;
  for (auto _ : state) {
    const ViterbiOutput& out = filter.Step(frames[k]);
    benchmark::DoNotOptimize(out.statistic);
    k = k + 1 == frames.size() ? 1 : k + 1;
  }
}
BENCHMARK(BM_Viterbi)
    ->ArgsProduct({{1, 2}, {2, 0}})
    ->ArgNames({"threads", "nms_radius"})
    ->Apply(bench::PerFrame);

}  // namespace
}  // namespace daasim::detector
