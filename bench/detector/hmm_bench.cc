// HMM filter bank at the paper's frame size (1024x768): the separable, vectorised bank on
// 1 and 2 threads for 3x3, 5x5 (default) and 7x7 patches, and the scalar reference.
// Target (issue 2 §5): 5x5 bank <= 2.5 ms per frame on one thread; two threads faster.
// Run: build/<dir>/bench/detector_bench --benchmark_filter=Hmm --benchmark_repetitions=5

#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "bench_frames.h"
#include "bench_stats.h"
#include "daasim/core/image.h"
#include "daasim/detector/hmm_bank.h"

namespace daasim::detector {
namespace {

constexpr int kFrames = 8;
using bench_frames::kHeight;
using bench_frames::kWidth;

std::vector<Image8> MakeFrames() { return bench_frames::CmoLikeFrames(kFrames); }

void BM_HmmBank(benchmark::State& state) {
  HmmConfig config;
  config.patch_radius = static_cast<int>(state.range(0));
  config.num_threads = static_cast<int>(state.range(1));
  const std::vector<Image8> frames = MakeFrames();
  HmmBank bank(config);
  bank.Step(frames[0]);  // first frame allocates
  int k = 0;
  for (auto _ : state) {
    const HmmOutput& out = bank.Step(frames[static_cast<size_t>(k++ % kFrames)]);
    benchmark::DoNotOptimize(out.eta);
  }
  state.counters["Mpx/s"] = benchmark::Counter(static_cast<double>(kWidth) * kHeight / 1e6,
                                               benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_HmmBank)
    ->ArgNames({"radius", "threads"})
    ->Args({2, 1})
    ->Args({2, 2})
    ->Args({1, 1})
    ->Args({1, 2})
    ->Args({3, 1})
    ->Args({3, 2})
    ->Apply(bench::PerFrame);

// Two threads against one, interleaved in blocks of 8 frames (bench_stats.h).
void BM_HmmBankTwoThreadsInterleaved(benchmark::State& state) {
  const std::vector<Image8> frames = MakeFrames();
  HmmConfig config;
  HmmBank one(config);
  config.num_threads = 2;
  HmmBank two(config);
  one.Step(frames[0]);
  two.Step(frames[0]);
  bench::Interleaved(
      state, kFrames, [&](int k) { benchmark::DoNotOptimize(one.Step(frames[k]).eta); },
      [&](int k) { benchmark::DoNotOptimize(two.Step(frames[k]).eta); });
}
BENCHMARK(BM_HmmBankTwoThreadsInterleaved)->Apply(bench::PerFrame);

// The masked step (a 12 px border masked) against the unmasked one, interleaved in
// blocks of 8 frames: speedup = time(unmasked) / time(masked), below 1 by the mask's cost.
void BM_HmmBankMaskedInterleaved(benchmark::State& state) {
  const std::vector<Image8> frames = MakeFrames();
  const Image8 valid = bench_frames::BorderMask();
  HmmBank plain{HmmConfig{}}, masked{HmmConfig{}};
  plain.Step(frames[0]);
  masked.Step(frames[0], &valid);
  bench::Interleaved(
      state, kFrames, [&](int k) { benchmark::DoNotOptimize(plain.Step(frames[k]).eta); },
      [&](int k) { benchmark::DoNotOptimize(masked.Step(frames[k], &valid).eta); });
}
BENCHMARK(BM_HmmBankMaskedInterleaved)->Apply(bench::PerFrame);

void BM_HmmBankReference(benchmark::State& state) {
  HmmConfig config;
  config.patch_radius = static_cast<int>(state.range(0));
  const std::vector<Image8> frames = MakeFrames();
  HmmBankReference bank(config);
  int k = 0;
  for (auto _ : state) {
    const HmmOutput& out = bank.Step(frames[static_cast<size_t>(k++ % kFrames)]);
    benchmark::DoNotOptimize(out.eta);
  }
}
BENCHMARK(BM_HmmBankReference)->ArgNames({"radius"})->Arg(2)->Apply(bench::PerFrame)->MinTime(1.0);

}  // namespace
}  // namespace daasim::detector
