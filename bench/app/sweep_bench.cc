// Sweep throughput from 1 to 2 workers (issue 6's target: ≥ 1.8×), measured against
// this host's own ceiling in the same run.
//
// BM_SweepScaling: each iteration runs one small sweep (8 cases × 100 frames of the
// default engagement, 1024×768, both detectors, results.csv only) with --workers 1 and
// then --workers 2; `speedup` = wall(1 worker) / wall(2 workers), `fps_1`, `fps_2` the
// frames per second of each. `busy_speedup` is the same ratio for the time the workers
// spend inside cases (timing.csv): 2 · Σ case time(1 worker) / Σ case time(2 workers),
// the throughput of a sweep long enough that its start and its last case's tail (one
// worker idle) do not count. speedup < busy_speedup is the tail's and the start's share;
// busy_speedup < 2 is each case running slower beside another.
// BM_HostScaling and BM_HostMemoryScaling: the same ratio for work that is not daasim's,
// on 1 and then 2 threads: a loop in registers (xorshift), and a pass that streams a
// 24 MB buffer (an HMM bank's state at 1024×768) in and out. On a machine with two free
// cores both read 2.0; where the cores are shared (a VM's vCPUs) they show how much of
// the sweep's shortfall is the host's.
//
// Rerun: sweep_bench --benchmark_repetitions=5 (about 20 s per repetition). The
// aggregates' median and min of `speedup` are the figures to quote.
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <chrono>
#include <cstdint>
#include <exception>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "bench_stats.h"
#include "daasim/scenarios/sweep.h"
#include "daasim/study/sweep_runner.h"

namespace daasim::study {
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
  struct Timing {
    double wall_s = -1;  // negative: the sweep failed
    double case_s = 0;   // Σ over cases of the case's own wall time (timing.csv)
  };
  Timing Run(int workers) const {
    const fs::path out = dir_ / ("out" + std::to_string(workers));
    fs::remove_all(out);
    const auto t0 = Clock::now();
    SweepOptions options;
    options.dir = out.string();
    options.workers = workers;
    Timing t;
    try {
      const SweepOutcome o =
          RunSweep(scenarios::LoadSweepFile((dir_ / "sweep.yaml").string()), options);
      if (o.failed != 0 || o.interrupted) return t;
    } catch (const std::exception&) {
      return t;
    }
    t.wall_s = Seconds(t0);
    std::ifstream csv(out / "timing.csv");  // case,rank,worker,frames,wall_s
    std::string line;
    std::getline(csv, line);
    try {
      while (std::getline(csv, line)) t.case_s += std::stod(line.substr(line.rfind(',') + 1));
    } catch (const std::exception&) {
      t.wall_s = -1;  // a timing.csv line that is not a number: report the sweep as failed
    }
    return t;
  }

 private:
  fs::path dir_;
};

void BM_SweepScaling(benchmark::State& state) {
  const SweepFixture sweep;
  SweepFixture::Timing one, two;
  for (auto _ : state) {
    one = sweep.Run(1);
    two = sweep.Run(2);
    if (one.wall_s < 0 || two.wall_s < 0) {
      state.SkipWithError("the sweep failed");
      return;
    }
  }
  state.counters["speedup"] = one.wall_s / two.wall_s;
  state.counters["busy_speedup"] = 2 * one.case_s / two.case_s;
  state.counters["fps_1"] = kCases * kFrames / one.wall_s;
  state.counters["fps_2"] = kCases * kFrames / two.wall_s;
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

// Wall seconds for `threads` threads each running work(thread index) once.
template <class Work>
double RunOnThreads(int threads, const Work& work) {
  std::vector<std::thread> pool;
  const auto t0 = Clock::now();
  for (int t = 0; t < threads; ++t) pool.emplace_back([&work, t] { work(t); });
  for (std::thread& t : pool) t.join();
  return Seconds(t0);
}

void BM_HostScaling(benchmark::State& state) {
  constexpr int64_t kSteps = 400'000'000;  // ≈ 0.8 s on one core
  uint64_t sums[2] = {};
  const auto work = [&sums](int t) { sums[t] = Xorshift(kSteps); };
  double one = 0, two = 0;
  for (auto _ : state) {
    one = RunOnThreads(1, work);
    two = RunOnThreads(2, work);
  }
  benchmark::DoNotOptimize(sums);
  state.counters["speedup"] = 2 * one / two;  // two threads did twice the work
}
BENCHMARK(BM_HostScaling)
    ->Iterations(1)
    ->UseRealTime()
    ->Unit(benchmark::kSecond)
    ->ComputeStatistics("min", bench::Min);

void StreamPasses(std::vector<float>* buffer, int passes) {
  float* v = buffer->data();
  const size_t n = buffer->size();
  for (int p = 0; p < passes; ++p) {
#pragma omp simd
    for (size_t i = 0; i < n; ++i) v[i] = v[i] * 0.999f + 1e-6f;
    benchmark::ClobberMemory();
  }
}

void BM_HostMemoryScaling(benchmark::State& state) {
  constexpr size_t kFloats = 6 << 20;  // 24 MB per thread, allocated and touched untimed
  constexpr int kPasses = 150;         // ≈ 0.3 s on one core at 25 GB/s
  std::vector<float> buffers[2] = {std::vector<float>(kFloats, 1.0f),
                                   std::vector<float>(kFloats, 1.0f)};
  const auto work = [&buffers](int t) { StreamPasses(&buffers[t], kPasses); };
  double one = 0, two = 0;
  for (auto _ : state) {
    one = RunOnThreads(1, work);
    two = RunOnThreads(2, work);
  }
  state.counters["speedup"] = 2 * one / two;
  state.counters["GB_per_s_1"] = 2.0 * sizeof(float) * kFloats * kPasses / one / 1e9;
}
BENCHMARK(BM_HostMemoryScaling)
    ->Iterations(1)
    ->UseRealTime()
    ->Unit(benchmark::kSecond)
    ->ComputeStatistics("min", bench::Min);

}  // namespace
}  // namespace daasim::study
