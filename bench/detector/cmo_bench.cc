// CMO at 1024×768: ours (1 and 2 threads) against the OpenCV morphologyEx close − open
// pipeline with the same kernels and border, run side by side in one program. One
// iteration is one frame, so the reported (wall-clock) time is ms per frame.
// Rerun: detector_bench --benchmark_filter=Cmo --benchmark_repetitions=5

#include <benchmark/benchmark.h>

#include <algorithm>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "bench_stats.h"
#include "daasim/core/rng.h"
#include "daasim/detector/cmo.h"
#include "daasim/detector/cv_interop.h"

namespace daasim::detector {
namespace {

constexpr int kWidth = 1024, kHeight = 768;

// Sky-like input: a smooth gradient, sensor noise, and a few bright and dark points.
Image8 RealisticFrame() {
  Rng rng(2011);
  Image8 im(kWidth, kHeight);
  for (int r = 0; r < kHeight; ++r) {
    for (int c = 0; c < kWidth; ++c) {
      const double v = 120 + 40.0 * r / kHeight + rng.Normal(0, 4);
      im.at(r, c) = static_cast<uint8_t>(std::clamp(v, 0.0, 255.0));
    }
  }
  for (int n = 0; n < 20; ++n) {
    im.at(rng.UniformInt(2, kHeight - 3), rng.UniformInt(2, kWidth - 3)) = n % 2 ? 250 : 20;
  }
  return im;
}

void BM_CmoOpenCv(benchmark::State& state) {
  cv::setNumThreads(static_cast<int>(state.range(0)));
  const Image8 in = RealisticFrame();
  const cv::Mat src = AsMat(in);
  const cv::Mat kernels[2] = {cv::getStructuringElement(cv::MORPH_RECT, cv::Size(1, 5)),
                              cv::getStructuringElement(cv::MORPH_RECT, cv::Size(5, 1))};
  cv::Mat closing[2], opening[2], cmo[2], y;
  for (auto _ : state) {
    for (int d = 0; d < 2; ++d) {
      cv::morphologyEx(src, closing[d], cv::MORPH_CLOSE, kernels[d], cv::Point(-1, -1), 1,
                       cv::BORDER_REPLICATE);
      cv::morphologyEx(src, opening[d], cv::MORPH_OPEN, kernels[d], cv::Point(-1, -1), 1,
                       cv::BORDER_REPLICATE);
      cv::subtract(closing[d], opening[d], cmo[d]);
    }
    cv::min(cmo[0], cmo[1], y);
    benchmark::DoNotOptimize(y.data);
    benchmark::ClobberMemory();
  }
  cv::setNumThreads(-1);
}
BENCHMARK(BM_CmoOpenCv)->Arg(1)->Arg(2)->ArgName("threads")->Apply(bench::PerFrame);

void BM_Cmo(benchmark::State& state) {
  const Image8 in = RealisticFrame();
  CmoFilter filter(CmoConfig{5, static_cast<int>(state.range(0))});
  Image8 out;
  for (auto _ : state) {
    filter.Apply(in, &out);
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_Cmo)->Arg(1)->Arg(2)->ArgName("threads")->Apply(bench::PerFrame);

}  // namespace
}  // namespace daasim::detector
