// `daasim detect --algo both` on a folder of rendered 1024×768 PNG frames, the whole loop
// (decode, CMO, HMM bank + Viterbi filter, detections.csv) against OpenCV's CMO alone
// (morphologyEx close − open, one thread) on the same frames, timed in the same
// iterations so that host drift falls on both. Counters: ms per frame of each and
// `ratio` = whole detect / OpenCV CMO (issue goal ≤ 1.5 with two cores). BM_DecodeFrames:
// the frame decode alone, cv::imread against core's PngGrayDecoder (FolderSource's path
// for 8-bit grey PNG), on the same files in the same iterations.
// Rerun: detect_bench --benchmark_repetitions=5
#include <benchmark/benchmark.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "bench_stats.h"
#include "daasim/core/png_gray.h"
#include "daasim/detector/cv_interop.h"
#include "daasim/pipeline/detect.h"
#include "daasim/pipeline/frame_maker.h"
#include "daasim/scenarios/scenario.h"

namespace daasim::pipeline {
namespace {

namespace fs = std::filesystem;
constexpr int kFrames = 60;

// Frames 200..259 of the default engagement (the intruder in view), as PNG once.
const std::string& FrameFolder() {
  static const std::string dir = [] {
    const fs::path d = fs::temp_directory_path() / "daasim-detect-bench-frames";
    fs::remove_all(d);
    fs::create_directories(d);
    scenarios::ScenarioConfig c = scenarios::DefaultScenario();
    FrameMaker maker(c);
    sim::FrameTruth t;
    Image8 image;
    for (int k = 0; k < 200 + kFrames; ++k) {
      const bool keep = k >= 200;
      maker.Make(k, &t, keep ? &image : nullptr, nullptr);
      if (!keep) continue;
      char name[32];
      std::snprintf(name, sizeof(name), "frame_%06d.png", k);
      cv::imwrite((d / name).string(), detector::AsMat(image));
    }
    maker.ReleaseRenderer();
    return d.string();
  }();
  return dir;
}

void OpenCvCmo(const cv::Mat& src, cv::Mat* y) {
  static const cv::Mat kernels[2] = {cv::getStructuringElement(cv::MORPH_RECT, cv::Size(1, 5)),
                                     cv::getStructuringElement(cv::MORPH_RECT, cv::Size(5, 1))};
  cv::Mat closing, opening, cmo[2];
  for (int d = 0; d < 2; ++d) {
    cv::morphologyEx(src, closing, cv::MORPH_CLOSE, kernels[d], cv::Point(-1, -1), 1,
                     cv::BORDER_REPLICATE);
    cv::morphologyEx(src, opening, cv::MORPH_OPEN, kernels[d], cv::Point(-1, -1), 1,
                     cv::BORDER_REPLICATE);
    cv::subtract(closing, opening, cmo[d]);
  }
  cv::min(cmo[0], cmo[1], *y);
}

// threads: 1 = everything on the calling thread; 2 = decoding ahead on a second thread,
// the filters one after the other; 3 = decoding ahead and the filters side by side.
void DetectAgainstOpenCvCmo(benchmark::State& state, int threads) {
  const std::string frames = FrameFolder();
  std::vector<cv::Mat> decoded;
  for (const auto& e : fs::directory_iterator(frames)) {
    decoded.push_back(cv::imread(e.path().string(), cv::IMREAD_GRAYSCALE));
  }
  const fs::path out = fs::temp_directory_path() / "daasim-detect-bench-out";
  DetectOptions options;
  options.out_dir = out.string();
  options.quiet = true;
  options.overlap_decode = threads >= 2;
  options.detectors.concurrent = threads >= 3;
  const detector::LikelihoodTable table = detector::LikelihoodTable::Default();
  using Clock = std::chrono::steady_clock;
  double whole_s = 0, cmo_s = 0;
  long n = 0;
  cv::setNumThreads(1);
  cv::Mat y;
  for (auto _ : state) {
    const auto t0 = Clock::now();
    for (const cv::Mat& m : decoded) OpenCvCmo(m, &y);
    const auto t1 = Clock::now();
    std::unique_ptr<FrameSource> source = OpenFrameSource(frames);
    const DetectResult r = DetectFootage(source.get(), nullptr, table, options);
    benchmark::DoNotOptimize(r.frames);
    const auto t2 = Clock::now();
    cmo_s += std::chrono::duration<double>(t1 - t0).count();
    whole_s += std::chrono::duration<double>(t2 - t1).count();
    n += static_cast<long>(decoded.size());
  }
  cv::setNumThreads(-1);
  state.counters["detect_ms"] = 1e3 * whole_s / n;
  state.counters["opencv_cmo_ms"] = 1e3 * cmo_s / n;
  state.counters["ratio"] = whole_s / cmo_s;
  fs::remove_all(out);
}

void BM_DetectBoth(benchmark::State& state) {
  DetectAgainstOpenCvCmo(state, static_cast<int>(state.range(0)));
}
BENCHMARK(BM_DetectBoth)
    ->Arg(1)
    ->Arg(2)
    ->Arg(3)
    ->ArgName("threads")
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(3);

void BM_DecodeFrames(benchmark::State& state) {
  std::vector<std::string> files;
  for (const auto& e : fs::directory_iterator(FrameFolder())) files.push_back(e.path().string());
  using Clock = std::chrono::steady_clock;
  double imread_s = 0, fast_s = 0;
  long n = 0;
  PngGrayDecoder decoder;
  Image8 image;
  for (auto _ : state) {
    const auto t0 = Clock::now();
    for (const std::string& f : files)
      benchmark::DoNotOptimize(cv::imread(f, cv::IMREAD_UNCHANGED));
    const auto t1 = Clock::now();
    for (const std::string& f : files) {
      if (!decoder.DecodeFile(f, &image)) state.SkipWithError("not an 8-bit grey PNG");
      benchmark::DoNotOptimize(image.data());
    }
    const auto t2 = Clock::now();
    imread_s += std::chrono::duration<double>(t1 - t0).count();
    fast_s += std::chrono::duration<double>(t2 - t1).count();
    n += static_cast<long>(files.size());
  }
  state.counters["imread_ms"] = 1e3 * imread_s / n;
  state.counters["png_gray_ms"] = 1e3 * fast_s / n;
}
BENCHMARK(BM_DecodeFrames)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(5);

}  // namespace
}  // namespace daasim::pipeline
