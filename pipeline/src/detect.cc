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

// Stage 1 of detect: decode, stabilise, CMO; frames in order, from one thread at a time.
class FrameDecoder {
 public:
  FrameDecoder(FrameSource* source, const detector::CmoConfig& cmo,
               const stabilize::StabilizerConfig& stabilization)
      : source_(source), cmo_(cmo), stabilization_(stabilization) {}

  // The next frame into *d; false at the end.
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

 private:
  FrameSource* source_;
  detector::CmoConfig cmo_;
  stabilize::StabilizerConfig stabilization_;
  std::unique_ptr<stabilize::Stabilizer> stabilizer_;
};

// A frame in flight, and what each detector made of it.
struct FrameSlot {
  DecodedFrame decoded;
  long frame = -1;                        // the frame it holds; -1: free
  int stepped = 0;                        // detectors done with it
  std::vector<eval::Estimate> estimates;  // per detector, as it reported (frame it stepped)
  std::vector<double> step_s;             // per detector
  std::vector<ImageF> maps;               // per detector, with --maps only
};

// Frames stage 1 may run ahead of the detectors: enough to ride out one slow frame.
constexpr int kDetectPipelineDepth = 4;

// Which detectors share a thread: each its own when side by side, else all on one.
std::vector<std::vector<int>> DetectorLanes(const DetectOptions& options, int detectors) {
  std::vector<std::vector<int>> lanes;
  if (options.detectors.concurrent) {
    for (int i = 0; i < detectors; ++i) lanes.push_back({i});
  } else {
    lanes.emplace_back();
    for (int i = 0; i < detectors; ++i) lanes.back().push_back(i);
  }
  return lanes;
}

// Runs stage 1 and the detectors over frames 0, 1, ... and hands each frame to the
// caller once every detector has stepped it.
//
// Threaded (options.overlap_decode or options.detectors.concurrent): one thread decodes
// up to kDetectPipelineDepth frames ahead (one without overlap_decode), and each lane
// (DetectorLanes) steps its detectors over the frames on a thread of its own, at its own
// pace. Nothing waits for the slowest stage frame by frame, so on two cores the loop
// costs about its total work over two rather than the sum of its per-frame maxima. Each
// detector sees every frame in order from one thread, so the results are those of the
// serial loop. Not threaded: everything on the caller's thread, one frame at a time.
class DetectPipeline {
 public:
  DetectPipeline(FrameDecoder* decoder, DetectorSet* detectors, const DetectOptions& options)
      : decoder_(decoder),
        detectors_(detectors),
        write_maps_(options.write_maps),
        lanes_(DetectorLanes(options, detectors->size())),
        threaded_(options.overlap_decode || options.detectors.concurrent),
        slots_(static_cast<size_t>(options.overlap_decode ? kDetectPipelineDepth : 1)) {
    for (FrameSlot& s : slots_) {
      s.estimates.resize(static_cast<size_t>(detectors_->size()));
      s.step_s.resize(static_cast<size_t>(detectors_->size()));
      s.maps.resize(write_maps_ ? static_cast<size_t>(detectors_->size()) : 0);
    }
    if (!threaded_) return;
    threads_.emplace_back([this] { DecodeLoop(); });
    for (size_t i = 0; i < lanes_.size(); ++i) threads_.emplace_back([this, i] { LaneLoop(i); });
  }
  ~DetectPipeline() {
    {
      std::lock_guard<std::mutex> lock(mu_);
      stop_ = true;
    }
    cv_.notify_all();
    for (std::thread& t : threads_) t.join();
  }

  // Frame k (0, 1, ... in order; each released before the next is asked for), or null
  // after the last. A stage's error is thrown here, at the frame it failed on.
  const FrameSlot* Wait(long k) {
    if (!threaded_) return StepHere(k);
    FrameSlot& s = Slot(k);
    std::unique_lock<std::mutex> lock(mu_);
    cv_.wait(lock, [&] { return Over(k) || (s.frame == k && s.stepped == detectors_->size()); });
    if (error_ && error_frame_ <= k) std::rethrow_exception(error_);
    if (s.frame != k) return nullptr;
    return &s;
  }

  // Done with frame k: its slot may take frame k + depth.
  void Release(long k) {
    if (!threaded_) return;
    {
      std::lock_guard<std::mutex> lock(mu_);
      Slot(k).frame = -1;
    }
    cv_.notify_all();
  }

  // The detectors' time on this frame: its slowest lane's (a lane's detectors in turn).
  double SlowestLane(const FrameSlot& s) const {
    double slowest = 0;
    for (const std::vector<int>& lane : lanes_) {
      double t = 0;
      for (const int i : lane) t += s.step_s[static_cast<size_t>(i)];
      slowest = std::max(slowest, t);
    }
    return slowest;
  }

 private:
  FrameSlot& Slot(long k) {
    return slots_[static_cast<size_t>(k % static_cast<long>(slots_.size()))];
  }
  // No frame k will come: stopped, past the end, or at or past a failed frame.
  bool Over(long k) const {
    return stop_ || (end_ >= 0 && k >= end_) || (error_ && k >= error_frame_);
  }

  void Step(int i, FrameSlot* s) {
    const DecodedFrame& d = s->decoded;
    DetectorInput in{d.cmo, d.stage.applied ? &d.stage.detect_mask : nullptr};
    in.frame = d.stage.applied ? &d.stage.frame : &d.frame;
    in.index = static_cast<int>(s->frame);  // footage has no clock: t_s stays 0
    detectors_->StepOne(i, in);
    const size_t j = static_cast<size_t>(i);
    s->estimates[j] = detectors_->at(i).estimate();
    s->step_s[j] = detectors_->last_step_s(i);
    if (write_maps_) s->maps[j] = detectors_->at(i).OutputMap();
  }

  const FrameSlot* StepHere(long k) {
    FrameSlot& s = slots_[0];
    if (!decoder_->Read(&s.decoded)) return nullptr;
    s.frame = k;
    for (int i = 0; i < detectors_->size(); ++i) Step(i, &s);
    s.stepped = detectors_->size();
    return &s;
  }

  void Fail(long k) {
    {
      std::lock_guard<std::mutex> lock(mu_);
      if (!error_ || k < error_frame_) {
        error_ = std::current_exception();
        error_frame_ = k;
      }
    }
    cv_.notify_all();
  }

  void DecodeLoop() {
    for (long k = 0;; ++k) {
      FrameSlot& s = Slot(k);
      {
        std::unique_lock<std::mutex> lock(mu_);
        cv_.wait(lock, [&] { return Over(k) || s.frame == -1; });
        if (Over(k)) return;
      }
      bool got = false;
      try {
        got = decoder_->Read(&s.decoded);
      } catch (...) {
        Fail(k);
        return;
      }
      {
        std::lock_guard<std::mutex> lock(mu_);
        if (got) {
          s.frame = k;
          s.stepped = 0;
        } else {
          end_ = k;
        }
      }
      cv_.notify_all();
      if (!got) return;
    }
  }

  void LaneLoop(size_t lane) {
    for (long k = 0;; ++k) {
      FrameSlot& s = Slot(k);
      {
        std::unique_lock<std::mutex> lock(mu_);
        cv_.wait(lock, [&] { return Over(k) || s.frame == k; });
        if (Over(k)) return;
      }
      try {
        for (const int i : lanes_[lane]) Step(i, &s);
      } catch (...) {
        Fail(k);
        return;
      }
      {
        std::lock_guard<std::mutex> lock(mu_);
        s.stepped += static_cast<int>(lanes_[lane].size());
      }
      cv_.notify_all();
    }
  }

  FrameDecoder* decoder_;
  DetectorSet* detectors_;
  bool write_maps_;
  std::vector<std::vector<int>> lanes_;
  bool threaded_;
  std::vector<FrameSlot> slots_;
  std::vector<std::thread> threads_;
  std::mutex mu_;
  std::condition_variable cv_;
  long end_ = -1;  // frames in the source, once the decoder has found its end
  bool stop_ = false;
  std::exception_ptr error_;  // the first failure by frame, and that frame
  long error_frame_ = -1;
};

}  // namespace

DetectResult DetectFootage(FrameSource* source, const SyntheticSequence* synthetic,
                           const detector::LikelihoodTable& table, const DetectOptions& options) {
  const stabilize::Method method = options.stabilization.method;
  DAASIM_REQUIRE(method != stabilize::Method::kGyro && method != stabilize::Method::kHybrid,
                 "--stabilize", stabilize::MethodName(method),
                 "footage comes without a gyro log: use image, phase or none");
  options.stabilization.Validate("--stabilize");
  // Side by side is the pipeline's lanes' business, not a pool inside the set.
  DetectorSetConfig set_config = options.detectors;
  set_config.concurrent = false;
  DetectorSet detectors(set_config, table);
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
  FrameDecoder decoder(source, options.cmo, options.stabilization);
  DetectPipeline pipeline(&decoder, &detectors, options);
  DetectProfile& prof = result.profile;
  const auto wall0 = Clock::now();
  char line[160];
  int k = 0;
  while (const FrameSlot* slot = pipeline.Wait(k)) {
    if (Interrupted()) {
      result.interrupted = true;
      return result;
    }
    const DecodedFrame* d = &slot->decoded;
    prof.decode_s += d->decode_s;
    prof.stabilize_s += d->stage.seconds;
    prof.cmo_s += d->cmo_s;
    prof.filters_s += pipeline.SlowestLane(*slot);
    const auto t1 = Clock::now();
    for (int i = 0; i < detectors.size(); ++i) {
      const Detector& det = detectors.at(i);
      DetectAlgorithmStats& s = result.algorithms[static_cast<size_t>(i)];
      eval::Estimate e = slot->estimates[static_cast<size_t>(i)];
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
      s.filter_s += slot->step_s[static_cast<size_t>(i)];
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
        WriteFloatMap(out, detectors.at(i).name(), k,
                      detector::AsMat(slot->maps[static_cast<size_t>(i)]));
      }
    }
    prof.write_s += Seconds(t1, Clock::now());
    result.width = d->frame.width();
    result.height = d->frame.height();
    pipeline.Release(k);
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
