#include "daasim/pipeline/detect.h"

#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <exception>
#include <fstream>
#include <mutex>
#include <optional>
#include <thread>

#include "daasim/core/error.h"
#include "daasim/core/interrupt.h"
#include "daasim/core/output_dir.h"
#include "daasim/core/progress.h"
#include "daasim/detector/cv_interop.h"
#include "daasim/pipeline/float_map.h"
#include "daasim/pipeline/frame_maker.h"
#include "daasim/pipeline/stabilization_stats.h"

namespace daasim::pipeline {
namespace {

using Clock = std::chrono::steady_clock;
double Seconds(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

bool Within2px(int row, int col, const PixelPos& truth) {
  const double du = col - truth.u, dv = row - truth.v;
  return du * du + dv * dv <= 4.0;
}

// A decoded frame, its stabilised version and its CMO output.
struct DecodedFrame {
  Image8 frame, cmo;
  StabilizedStage stage;
  double decode_s = 0, cmo_s = 0;
};

// Stage 1 of detect: decode + CMO, one frame ahead on its own thread when asked. Two
// slots: the one the filters read and the one being filled.
class FrameReader {
 public:
  FrameReader(FrameSource* source, const detector::CmoConfig& cmo,
              const stabilize::StabilizerConfig& stabilization, bool overlap)
      : source_(source), cmo_(cmo), stabilization_(stabilization) {
    if (overlap) thread_ = std::thread([this] { Loop(); });
  }
  ~FrameReader() {
    {
      std::lock_guard<std::mutex> lock(mu_);
      stop_ = true;
      cv_.notify_all();
    }
    if (thread_.joinable()) thread_.join();
  }

  // The next frame, or null at the end. The frame stays valid until the next call.
  const DecodedFrame* Next() {
    if (!thread_.joinable()) return Read(&slots_[0]) ? &slots_[0] : nullptr;
    std::unique_lock<std::mutex> lock(mu_);
    reading_ = -1;  // done with the previous slot
    cv_.notify_all();
    cv_.wait(lock, [&] { return ready_ >= 0 || end_; });
    if (ready_ < 0) {
      if (error_) std::rethrow_exception(error_);
      return nullptr;
    }
    reading_ = ready_;
    ready_ = -1;
    cv_.notify_all();
    return &slots_[reading_];
  }

 private:
  bool Read(DecodedFrame* d) {
    const auto t0 = Clock::now();
    if (!source_->Next(&d->frame)) return false;
    const auto t1 = Clock::now();
    d->stage.applied = false;
    d->stage.seconds = 0;
    if (stabilization_.method != stabilize::Method::kNone) {
      if (!stabilizer_) {
        // Translation methods need only the image centre; footage has no focal length.
        stabilize::PinholeIntrinsics k;
        k.fx = k.fy = std::max(d->frame.width(), d->frame.height());
        k.cx = 0.5 * (d->frame.width() - 1);
        k.cy = 0.5 * (d->frame.height() - 1);
        stabilizer_ = std::make_unique<stabilize::Stabilizer>(stabilization_, k);
      }
      Stabilize(*stabilizer_, d->frame, nullptr, cmo_, &d->stage);
    }
    const auto t2 = Clock::now();
    CmoOfStage(d->frame, d->stage, cmo_, &d->cmo);
    d->decode_s = Seconds(t0, t1);
    d->cmo_s = Seconds(t2, Clock::now());
    return true;
  }

  void Loop() {
    int slot = 0;
    try {
      for (;;) {
        if (!Read(&slots_[slot])) break;
        std::unique_lock<std::mutex> lock(mu_);
        ready_ = slot;
        cv_.notify_all();
        // The other slot is free once the consumer has moved past it.
        cv_.wait(lock, [&] { return stop_ || (ready_ < 0 && reading_ != 1 - slot); });
        if (stop_) return;
        slot = 1 - slot;
      }
    } catch (...) {
      std::lock_guard<std::mutex> lock(mu_);
      error_ = std::current_exception();
    }
    std::lock_guard<std::mutex> lock(mu_);
    end_ = true;
    cv_.notify_all();
  }

  FrameSource* source_;
  detector::CmoConfig cmo_;
  stabilize::StabilizerConfig stabilization_;
  std::unique_ptr<stabilize::Stabilizer> stabilizer_;
  DecodedFrame slots_[2];
  std::thread thread_;
  std::mutex mu_;
  std::condition_variable cv_;
  int ready_ = -1;    // slot filled and not yet taken
  int reading_ = -1;  // slot the consumer holds
  bool end_ = false, stop_ = false;
  std::exception_ptr error_;
};

}  // namespace

DetectResult DetectFootage(FrameSource* source, const SyntheticSequence* synthetic,
                           const detector::LikelihoodTable& table, const DetectOptions& options) {
  const stabilize::Method method = options.stabilization.method;
  DAASIM_REQUIRE(method != stabilize::Method::kGyro && method != stabilize::Method::kHybrid,
                 "--stabilize", stabilize::MethodName(method),
                 "footage comes without a gyro log: use image, phase or none");
  options.stabilization.Validate("--stabilize");
  DetectorSet detectors(options.detectors, table);
  DetectResult result;
  for (int i = 0; i < detectors.size(); ++i) {
    DetectAlgorithmStats s;
    s.name = detectors.at(i).name();
    s.threshold = detectors.at(i).threshold();
    result.algorithms.push_back(s);
  }

  InstallInterruptHandler();
  StagedOutputDir out(options.out_dir, options.force);
  std::ofstream csv(out.Path("detections.csv"), std::ios::binary);
  csv << "frame,algorithm,statistic,row,col,declared\n";
  const bool stabilized = method != stabilize::Method::kNone;
  std::ofstream motion_csv;
  if (stabilized) {
    motion_csv.open(out.Path("motion.csv"), std::ios::binary);
    motion_csv << "frame,valid,dx_px,dy_px,confidence,support,correction_u_px,correction_v_px,"
                  "reason\n";
  }
  std::ofstream truth_csv;
  if (synthetic) {
    truth_csv.open(out.Path("truth.csv"), std::ios::binary);
    truth_csv << "frame,u_px,v_px\n";
  }

  ProgressBar progress("detect", source->FrameCount(), ProgressBar::ShouldShow(options.quiet));
  FrameReader reader(source, options.cmo, options.stabilization, options.overlap_decode);
  DetectProfile& prof = result.profile;
  const auto wall0 = Clock::now();
  char line[160];
  int k = 0;
  while (const DecodedFrame* d = reader.Next()) {
    if (Interrupted()) {
      result.interrupted = true;
      return result;
    }
    prof.decode_s += d->decode_s;
    prof.stabilize_s += d->stage.seconds;
    prof.cmo_s += d->cmo_s;
    const auto t0 = Clock::now();
    DetectorInput in{d->cmo, d->stage.applied ? &d->stage.detect_mask : nullptr};
    in.frame = d->stage.applied ? &d->stage.frame : &d->frame;
    in.index = k;  // footage has no clock: t_s stays 0
    detectors.Step(in);
    const auto t1 = Clock::now();
    prof.filters_s += Seconds(t0, t1);
    for (int i = 0; i < detectors.size(); ++i) {
      const Detector& det = detectors.at(i);
      DetectAlgorithmStats& s = result.algorithms[static_cast<size_t>(i)];
      eval::Estimate e = det.estimate();
      // Reported in the input frame's pixels, what a user overlays on the footage.
      if (d->stage.applied) ToRawFrame(d->stage.result.H_out_from_raw, &e.row, &e.col);
      const bool declared = e.statistic > det.threshold();
      std::snprintf(line, sizeof(line), "%d,%s,%.9g,%d,%d,%d\n", k, det.name().c_str(), e.statistic,
                    e.row, e.col, declared ? 1 : 0);
      csv << line;
      if (declared) {
        ++s.declared_frames;
        if (s.first_declared < 0) s.first_declared = k;
      }
      s.max_statistic = std::max(s.max_statistic, e.statistic);
      s.filter_s += detectors.last_step_s(i);
      if (synthetic && Within2px(e.row, e.col, synthetic->TargetAt(k))) ++s.tracked_frames;
    }
    if (stabilized) {
      const stabilize::MotionEstimate& m = d->stage.result.estimate;
      // Where the stabilised frame's centre came from: the correction applied there.
      const Eigen::Matrix3d& H = d->stage.result.H_out_from_raw;
      const PixelPos c{0.5 * (d->frame.width() - 1), 0.5 * (d->frame.height() - 1)};
      const PixelPos moved = ApplyHomography(H, c);
      std::snprintf(line, sizeof(line), "%d,%d,%.5f,%.5f,%.4f,%d,%.5f,%.5f,", k, m.valid ? 1 : 0,
                    m.dx_px, m.dy_px, m.confidence, m.support, moved.u - c.u, moved.v - c.v);
      std::string reason = m.valid ? "" : m.reason;
      for (char& ch : reason) {
        if (ch == ',' || ch == '\n' || ch == '"') ch = ';';  // one CSV cell, unquoted
      }
      motion_csv << line << reason << '\n';
      if (k > 0 && !m.valid) ++result.frames_without_motion_estimate;
    }
    if (synthetic) {
      const PixelPos t = synthetic->TargetAt(k);
      std::snprintf(line, sizeof(line), "%d,%.4f,%.4f\n", k, t.u, t.v);
      truth_csv << line;
    }
    if (options.write_maps) {
      WriteFloatMap(out, "cmo", k, detector::AsMat(d->cmo));
      for (int i = 0; i < detectors.size(); ++i) {
        const ImageF map = detectors.at(i).OutputMap();
        WriteFloatMap(out, detectors.at(i).name(), k, detector::AsMat(map));
      }
    }
    prof.write_s += Seconds(t1, Clock::now());
    result.width = d->frame.width();
    result.height = d->frame.height();
    ++k;
    progress.Update(k);
  }
  prof.wall_s = Seconds(wall0, Clock::now());
  progress.Finish();
  result.frames = k;
  csv.close();
  if (!csv) throw Error("write failed (disk full?)", "", out.Path("detections.csv"));
  if (motion_csv.is_open()) {
    motion_csv.close();
    if (!motion_csv) throw Error("write failed (disk full?)", "", out.Path("motion.csv"));
  }
  if (truth_csv.is_open()) {
    truth_csv.close();
    if (!truth_csv) throw Error("write failed (disk full?)", "", out.Path("truth.csv"));
  }
  out.Commit();
  result.out_dir = out.final_dir();
  return result;
}

}  // namespace daasim::pipeline
