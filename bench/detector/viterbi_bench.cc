// Viterbi filter at 1024×768 on CMO-like frames, 1 and 2 threads, NMS radius 2 (the
// default) and 0 (Step's time does not depend on it: NMS runs on demand), and a step with
// its NMS. One iteration is one Step, so the reported (wall-clock) time is
// ms per frame. Rerun: detector_bench --benchmark_filter=Viterbi --benchmark_repetitions=5

#include <benchmark/benchmark.h>

#include <vector>

#include "bench_frames.h"
#include "bench_stats.h"
#include "daasim/detector/viterbi.h"

namespace daasim::detector {
namespace {

using bench_frames::CmoLikeFrames;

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

// Two threads against one, interleaved in blocks of 8 frames (bench_stats.h).
void BM_ViterbiTwoThreadsInterleaved(benchmark::State& state) {
  const std::vector<Image8> frames = CmoLikeFrames();
  ViterbiFilter one(ViterbiConfig{0.75, 2, 1}), two(ViterbiConfig{0.75, 2, 2});
  one.Step(frames[0]);
  two.Step(frames[0]);
  const int n = static_cast<int>(frames.size());
  bench::Interleaved(
      state, n, [&](int k) { benchmark::DoNotOptimize(one.Step(frames[k]).statistic); },
      [&](int k) { benchmark::DoNotOptimize(two.Step(frames[k]).statistic); });
}
BENCHMARK(BM_ViterbiTwoThreadsInterleaved)->Apply(bench::PerFrame);

// The masked step (a 12 px border masked) against the unmasked one, interleaved:
// speedup = time(unmasked) / time(masked).
void BM_ViterbiMaskedInterleaved(benchmark::State& state) {
  const std::vector<Image8> frames = CmoLikeFrames();
  const Image8 valid = bench_frames::BorderMask();
  ViterbiFilter plain, masked;
  plain.Step(frames[0]);
  masked.Step(frames[0], &valid);
  const int n = static_cast<int>(frames.size());
  bench::Interleaved(
      state, n, [&](int k) { benchmark::DoNotOptimize(plain.Step(frames[k]).statistic); },
      [&](int k) { benchmark::DoNotOptimize(masked.Step(frames[k], &valid).statistic); });
}
BENCHMARK(BM_ViterbiMaskedInterleaved)->Apply(bench::PerFrame);

// A step followed by its NMS (what a caller of suppressed(), nms_keep() or Peaks() pays;
// Step alone no longer computes it), radius 2, one thread.
void BM_ViterbiStepAndNms(benchmark::State& state) {
  const std::vector<Image8> frames = CmoLikeFrames();
  ViterbiFilter filter;
  filter.Step(frames[0]);
  size_t k = 1;
  for (auto _ : state) {
    filter.Step(frames[k]);
    benchmark::DoNotOptimize(filter.nms_keep().data()[0]);
    k = k + 1 == frames.size() ? 1 : k + 1;
  }
}
BENCHMARK(BM_ViterbiStepAndNms)->Apply(bench::PerFrame);

}  // namespace
}  // namespace daasim::detector
