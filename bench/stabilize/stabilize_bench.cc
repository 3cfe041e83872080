// Stabilisation at 1024x768 on ONE core (cv::setNumThreads(1)): each method's
// Stabilizer::Process (estimate + warp) per frame, the warps alone, and two OpenCV
// baselines in the same run (cv::warpAffine bilinear, and the CMO as morphologyEx close
// minus open with a 1x15 line). Frames: the rendered engagement-1 terrain (frame 300,
// tests/data/stabilize) below a featureless graded sky with 3.5 DN noise, as in the
// rendered frames, moved by random jitter of up to 4 px (sub-pixel, cubic).
// Rerun: stabilize_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true

#include <benchmark/benchmark.h>

#include <Eigen/Geometry>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "bench_stats.h"
#include "daasim/core/rng.h"
#include "daasim/stabilize/rotation.h"
#include "daasim/stabilize/stabilizer.h"
#include "daasim/stabilize/warp.h"

namespace daasim::stabilize {
namespace {

constexpr int kW = 1024, kH = 768, kFrames = 16;
const PinholeIntrinsics kK{1064, 1070, 511.5, 383.5};

cv::Mat Scene() {
  const cv::Mat terrain = cv::imread(
      std::string(DAASIM_SOURCE_DIR) + "/tests/data/stabilize/engagement1_f300_terrain.png",
      cv::IMREAD_GRAYSCALE);
  DAASIM_CHECK(!terrain.empty() && terrain.cols == kW);
  cv::Mat scene(kH, kW, CV_8UC1);
  for (int r = 0; r < kH - terrain.rows; ++r) scene.row(r).setTo(110 + 60 * r / kH);
  terrain.copyTo(scene(cv::Rect(0, kH - terrain.rows, kW, terrain.rows)));
  return scene;
}

struct Sequence {
  std::vector<Image8> frames;
  std::vector<Eigen::Matrix3d> R_prev_cur;  // the jitter as rotations (gyro input)
};

const Sequence& Frames() {
  static const Sequence* seq = [] {
    auto* s = new Sequence;
    const cv::Mat scene = Scene();
    Rng rng(2011);
    double px = 0, py = 0;
    for (int k = 0; k < kFrames; ++k) {
      const double ox = rng.Uniform(-4, 4), oy = rng.Uniform(-4, 4);
      cv::Mat moved;
      const cv::Mat m = (cv::Mat_<double>(2, 3) << 1, 0, ox, 0, 1, oy);
      cv::warpAffine(scene, moved, m, scene.size(), cv::INTER_CUBIC, cv::BORDER_REFLECT);
      Image8 im(kW, kH);
      for (int r = 0; r < kH; ++r)
        for (int c = 0; c < kW; ++c)
          im.at(r, c) = static_cast<uint8_t>(
              std::clamp(std::lround(moved.at<uint8_t>(r, c) + rng.Normal(0, 3.5)), 0L, 255L));
      s->frames.push_back(std::move(im));
      // A small-angle rotation whose centre shift is the frame-to-frame offset change,
      // with a roll of up to 0.2 deg.
      const Eigen::Matrix3d R =
          (Eigen::AngleAxisd(-(ox - px) / kK.fx, Eigen::Vector3d::UnitY()) *
           Eigen::AngleAxisd((oy - py) / kK.fy, Eigen::Vector3d::UnitX()) *
           Eigen::AngleAxisd(rng.Uniform(-0.0035, 0.0035), Eigen::Vector3d::UnitZ()))
              .toRotationMatrix();
      s->R_prev_cur.push_back(R);
      px = ox;
      py = oy;
    }
    return s;
  }();
  return *seq;
}

void BM_Process(benchmark::State& state, Method method) {
  cv::setNumThreads(1);
  const Sequence& seq = Frames();
  StabilizerConfig config;
  config.method = method;
  Stabilizer s(config, kK);
  Image8 out, valid;
  long k = 0, valid_estimates = 0, frames = 0;
  for (auto _ : state) {
    const int i = static_cast<int>(k++ % kFrames);
    if (i == 0) s.Reset();
    const StabilizedFrame f =
        s.Process(seq.frames[i], i > 0 ? &seq.R_prev_cur[i] : nullptr, &out, &valid);
    valid_estimates += f.estimate.valid ? 1 : 0;
    frames += i > 0 ? 1 : 0;
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
  }
  state.counters["valid_frac"] = frames > 0 ? static_cast<double>(valid_estimates) / frames : 0;
  cv::setNumThreads(-1);
}
BENCHMARK_CAPTURE(BM_Process, none, Method::kNone)->Apply(bench::PerFrame);
BENCHMARK_CAPTURE(BM_Process, image, Method::kImage)->Apply(bench::PerFrame);
BENCHMARK_CAPTURE(BM_Process, phase, Method::kPhase)->Apply(bench::PerFrame);
BENCHMARK_CAPTURE(BM_Process, gyro, Method::kGyro)->Apply(bench::PerFrame);
BENCHMARK_CAPTURE(BM_Process, hybrid, Method::kHybrid)->Apply(bench::PerFrame);

void BM_BaselineWarpAffine(benchmark::State& state) {
  cv::setNumThreads(1);
  const Image8& in = Frames().frames[0];
  const cv::Mat src(kH, kW, CV_8UC1, const_cast<uint8_t*>(in.data()));
  const cv::Mat m = (cv::Mat_<double>(2, 3) << 1, 0, 2.3, 0, 1, -1.7);
  cv::Mat dst;
  for (auto _ : state) {
    cv::warpAffine(src, dst, m, src.size(), cv::INTER_LINEAR, cv::BORDER_REPLICATE);
    benchmark::DoNotOptimize(dst.data);
  }
  cv::setNumThreads(-1);
}
BENCHMARK(BM_BaselineWarpAffine)->Apply(bench::PerFrame);

void BM_BaselineCmoOpenCv(benchmark::State& state) {
  cv::setNumThreads(1);
  const Image8& in = Frames().frames[0];
  const cv::Mat src(kH, kW, CV_8UC1, const_cast<uint8_t*>(in.data()));
  const cv::Mat k = cv::getStructuringElement(cv::MORPH_RECT, cv::Size(15, 1));
  cv::Mat closing, opening, cmo;
  for (auto _ : state) {
    cv::morphologyEx(src, closing, cv::MORPH_CLOSE, k, cv::Point(-1, -1), 1, cv::BORDER_REPLICATE);
    cv::morphologyEx(src, opening, cv::MORPH_OPEN, k, cv::Point(-1, -1), 1, cv::BORDER_REPLICATE);
    cv::subtract(closing, opening, cmo);
    benchmark::DoNotOptimize(cmo.data);
  }
  cv::setNumThreads(-1);
}
BENCHMARK(BM_BaselineCmoOpenCv)->Apply(bench::PerFrame);

void BM_WarpTranslate(benchmark::State& state) {
  const Image8& in = Frames().frames[0];
  Image8 out, valid;
  for (auto _ : state) {
    WarpTranslate(in, 2.3, -1.7, &out, &valid);
    benchmark::DoNotOptimize(out.data());
  }
}
BENCHMARK(BM_WarpTranslate)->Apply(bench::PerFrame);

void BM_WarpHomography(benchmark::State& state) {
  const Image8& in = Frames().frames[0];
  const Eigen::Matrix3d H = RotationHomography(kK, Frames().R_prev_cur[3]);
  Image8 out, valid;
  for (auto _ : state) {
    WarpHomography(in, H, &out, &valid);
    benchmark::DoNotOptimize(out.data());
  }
}
BENCHMARK(BM_WarpHomography)->Apply(bench::PerFrame);

}  // namespace
}  // namespace daasim::stabilize
