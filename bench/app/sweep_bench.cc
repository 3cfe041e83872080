// Sweep throughput from 1 to 2 workers (issue 6's target: ≥ 1.8×), measured against
// this host's own ceiling in the same run.
//
// BM_SweepScaling: each iteration runs one small sweep (8 cases × 100 frames of the
// default engagement, 1024×768, both detectors, results.csv only) with --workers 1 and
// then --workers 2; `speedup` = wall(1 worker) / wall(2 workers), `fps_1`, `fps_2` the
// frames per second of each.
// BM_HostScaling: the same ratio for a loop that touches no memory (xorshift in
// registers) on 1 and then 2 threads. On a machine with two free cores it reads 2.0;
// where the cores are shared (a VM's vCPUs) it shows how much of the sweep's shortfall
// is the host's.
//
// Rerun: sweep_bench --benchmark_repetitions=5 (about 20 s per repetition). The
// aggregates' median and min of `speedup` are the figures to quote.
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include "bench_stats.h"
#include "daasim/app/commands.h"

namespace daasim::app {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

constexpr int kCases = 8, kFrames = 100;

double Seconds(Clock::time_point since) {
  return std::chrono::duration<double>(Clock::now() - since).count();
}

class SweepFixture {
 public:
  SweepFixture()
      : dir_(fs::temp_directory_path() / ("daasim_sweep_bench_" + std::to_string(getpid()))) {
    fs::create_directories(dir_);
    std::ofstream(dir_ / "sweep.yaml")
        << "name: sweep_bench\nseed: 7\nset:\n  max_frames: " << kFrames
        << "\nrepetitions: " << kCases << "\n";
  }
  ~SweepFixture() {
    std::error_code ignored;
    fs::remove_all(dir_, ignored);
  }
  // Wall seconds of one whole sweep, or a negative value if it failed.
  double Run(int workers) const {
    const fs::path out = dir_ / ("out" + std::to_string(workers));
    fs::remove_all(out);
    const auto t0 = Clock::now();
    const int rc = SweepCommand({(dir_ / "sweep.yaml").string(), "--out", out.string(), "--workers",
                                 std::to_string(workers), "--quiet"});
    return rc == 0 ? Seconds(t0) : -1;
  }

 private:
  fs::path dir_;
};

void BM_SweepScaling(benchmark::State& state) {
  const SweepFixture sweep;
  double one = 0, two = 0;
  for (auto _ : state) {
    one = sweep.Run(1);
    two = sweep.Run(2);
    if (one < 0 || two < 0) {
      state.SkipWithError("the sweep failed");
      return;
    }
  }
  state.counters["speedup"] = one / two;
  state.counters["fps_1"] = kCases * kFrames / one;
  state.counters["fps_2"] = kCases * kFrames / two;
}
BENCHMARK(BM_SweepScaling)
    ->Iterations(1)
    ->UseRealTime()
    ->Unit(benchmark::kSecond)
    ->ComputeStatistics("min", bench::Min);

uint64_t Xorshift(int64_t n) {
  uint64_t x = 88172645463325252ull, sum = 0;
  for (int64_t i = 0; i < n; ++i) {
    x ^= x << 13;
    x ^= x >> 7;
    x ^= x << 17;
    sum += x;
  }
  return sum;
}

double RunOnThreads(int threads, int64_t n) {
  std::vector<std::thread> pool;
  std::vector<uint64_t> sums(threads);
  const auto t0 = Clock::now();
  for (int t = 0; t < threads; ++t) pool.emplace_back([&sums, t, n] { sums[t] = Xorshift(n); });
  for (std::thread& t : pool) t.join();
  const double s = Seconds(t0);
  benchmark::DoNotOptimize(sums.data());
  return s;
}

void BM_HostScaling(benchmark::State& state) {
  constexpr int64_t kSteps = 400'000'000;  // ≈ 0.8 s on one core
  double one = 0, two = 0;
  for (auto _ : state) {
    one = RunOnThreads(1, kSteps);
    two = RunOnThreads(2, kSteps);
  }
  state.counters["speedup"] = 2 * one / two;  // two threads did twice the work
}
BENCHMARK(BM_HostScaling)
    ->Iterations(1)
    ->UseRealTime()
    ->Unit(benchmark::kSecond)
    ->ComputeStatistics("min", bench::Min);

}  // namespace
}  // namespace daasim::app
