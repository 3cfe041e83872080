#include "daasim/app/run.h"

#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <thread>

#include "daasim/app/engagement_view.h"
#include "daasim/app/frame_maker.h"
#include "daasim/app/output_dir.h"
#include "daasim/app/plots.h"
#include "daasim/core/files.h"
#include "daasim/core/interrupt.h"
#include "daasim/core/progress.h"
#include "daasim/core/rng.h"
#include "daasim/core/version.h"
#include "daasim/detector/cmo.h"
#include "daasim/detector/cv_interop.h"
#include "daasim/detector/hmm_bank.h"
#include "daasim/detector/likelihood.h"
#include "daasim/detector/viterbi.h"
#include "daasim/render/renderer.h"

namespace daasim::app {
namespace {

using Clock = std::chrono::steady_clock;
double Since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// One frame on its way from stage 1 to stage 2. Buffers are reused: no allocation per
// frame once every slot has seen a frame.
struct FramePacket {
  sim::FrameTruth truth;
  Image8 image, cmo;
  double sim_s = 0, render_s = 0, cmo_s = 0;
  bool last = false;  // end of the run (or stage 1 failed): no frame in this packet
};

// Hands packets between the two stages: a free list and a ready queue over a fixed ring.
class PacketRing {
 public:
  explicit PacketRing(int slots) : packets_(slots) {
    for (auto& p : packets_) free_.push_back(&p);
  }
  FramePacket* AcquireFree() { return Pop(&free_); }
  void SubmitReady(FramePacket* p) { Push(&ready_, p); }
  FramePacket* AcquireReady() { return Pop(&ready_); }
  void Release(FramePacket* p) { Push(&free_, p); }
  void Cancel() {
    std::lock_guard<std::mutex> lock(mu_);
    cancelled_ = true;
    cv_.notify_all();
  }

 private:
  FramePacket* Pop(std::vector<FramePacket*>* q) {
    std::unique_lock<std::mutex> lock(mu_);
    cv_.wait(lock, [&] { return !q->empty() || cancelled_; });
    if (cancelled_ && q->empty()) return nullptr;
    FramePacket* p = q->front();
    q->erase(q->begin());
    return p;
  }
  void Push(std::vector<FramePacket*>* q, FramePacket* p) {
    std::lock_guard<std::mutex> lock(mu_);
    q->push_back(p);
    cv_.notify_all();
  }
  std::vector<FramePacket> packets_;
  std::vector<FramePacket*> free_, ready_;
  std::mutex mu_;
  std::condition_variable cv_;
  bool cancelled_ = false;
};

}  // namespace

detector::LikelihoodTable LoadLikelihoodTable(const scenarios::ScenarioConfig& config) {
  if (config.detector.likelihood_file.empty()) {
    return detector::LikelihoodTable::Load(scenarios::AssetDir() + "/likelihood/default.csv");
  }
  std::filesystem::path p(config.detector.likelihood_file);
  if (p.is_relative()) p = std::filesystem::path(config.source_dir) / p;
  return detector::LikelihoodTable::Load(p.string());
}

namespace {

nlohmann::ordered_json SummaryJson(const AlgorithmResult& a, std::optional<double> baseline,
                                   double frame_rate_hz) {
  const eval::RunSummary& s = a.summary;
  nlohmann::ordered_json j;
  j["threshold"] = a.threshold;
  j["frames"] = s.frames;
  j["frames_in_view"] = s.frames_in_view;
  j["consistent_detection"] = s.consistent_detection;
  j["detection_frame"] = s.detection_frame;
  j["detection_time_s"] = s.detection_time_s;
  j["detection_range_m"] = s.detection_range_m;
  j["detection_time_to_impact_s"] = s.detection_tti_s;
  j["detection_delta_dsnr_db"] = s.detection_delta_dsnr_db;
  j["meets_12_5s_rule"] = s.meets_12_5s_rule;
  j["operational_detection_frame"] = s.operational_detection_frame;
  j["operational_detection_range_m"] = s.operational_range_m;
  j["operational_time_to_impact_s"] = s.operational_tti_s;
  j["false_alarms"] = s.false_alarms;
  const double hours = s.frames / frame_rate_hz / 3600.0;
  j["false_alarms_per_hour"] = hours > 0 ? s.false_alarms / hours : 0.0;
  j["tracking_fraction"] = s.tracking_fraction;
  j["mean_tdsnr_db"] = s.mean_tdsnr_db;
  j["mean_fdsnr_db"] = s.mean_fdsnr_db;
  j["mean_delta_dsnr_db"] = s.mean_delta_dsnr_db;
  if (baseline) {
    nlohmann::ordered_json r;
    r["baseline_delta_dsnr_db"] = *baseline;
    r["delta_dsnr_db"] = s.mean_delta_dsnr_db;
    r["predicts_success"] = eval::RuleOfThumbPredictsSuccess(s.mean_delta_dsnr_db, *baseline);
    r["tracking_succeeded"] = s.tracking_fraction >= 0.5;
    j["rule_of_thumb"] = r;
  }
  return j;
}

void DrawOverlay(const FramePacket& p, const std::optional<eval::Estimate>& hmm,
                 const std::optional<eval::Estimate>& viterbi, cv::Mat* bgr) {
  cv::cvtColor(detector::AsMat(p.image), *bgr, cv::COLOR_GRAY2BGR);
  const sim::FrameTruth& t = p.truth;
  if (t.in_view) {
    cv::circle(*bgr, cv::Point2d(t.centre_px.u, t.centre_px.v), 9, cv::Scalar(0, 200, 0), 1,
               cv::LINE_AA);
  }
  if (hmm) {
    cv::drawMarker(*bgr, cv::Point(hmm->col, hmm->row), cv::Scalar(255, 120, 0), cv::MARKER_CROSS,
                   14, 1);
  }
  if (viterbi) {
    cv::drawMarker(*bgr, cv::Point(viterbi->col, viterbi->row), cv::Scalar(0, 140, 255),
                   cv::MARKER_SQUARE, 12, 1);
  }
  char text[200];
  std::snprintf(text, sizeof(text), "frame %d  t %.2f s  range %.0f m  TTI %.1f s", t.frame, t.t_s,
                t.range_m, t.tti_s);
  cv::putText(*bgr, text, {8, 20}, cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0), 3,
              cv::LINE_AA);
  cv::putText(*bgr, text, {8, 20}, cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(255, 255, 255), 1,
              cv::LINE_AA);
  int y = 40;
  auto stat = [&](const char* name, const std::optional<eval::Estimate>& e, cv::Scalar colour) {
    if (!e) return;
    std::snprintf(text, sizeof(text), "%s %.4g", name, e->statistic);
    cv::putText(*bgr, text, {8, y}, cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0), 3,
                cv::LINE_AA);
    cv::putText(*bgr, text, {8, y}, cv::FONT_HERSHEY_SIMPLEX, 0.5, colour, 1, cv::LINE_AA);
    y += 20;
  };
  stat("HMM eta", hmm, cv::Scalar(255, 120, 0));
  stat("Viterbi lambda", viterbi, cv::Scalar(0, 140, 255));
}

}  // namespace

RunResult RunScenario(const scenarios::ScenarioConfig& config, const RunOptions& options) {
  config.Validate();
  const bool run_hmm = config.detector.algorithms != scenarios::Algorithms::kViterbi;
  const bool run_viterbi = config.detector.algorithms != scenarios::Algorithms::kHmm;
  // No out_dir: nothing is written (sweeps keep only the RunResult).
  const bool files = !options.out_dir.empty();
  scenarios::OutputSettings out_cfg = config.output;
  if (!files) out_cfg = {false, false, false, false};

  // Inputs that can fail are opened before the output folder exists.
  std::optional<detector::HmmBank> hmm;
  std::optional<detector::ViterbiFilter> viterbi;
  detector::HmmConfig hmm_config = config.detector.hmm;
  hmm_config.num_threads = options.detector_threads;
  detector::ViterbiConfig viterbi_config = config.detector.viterbi;
  viterbi_config.num_threads = options.detector_threads;
  if (run_hmm) hmm.emplace(hmm_config, LoadLikelihoodTable(config));
  if (run_viterbi) viterbi.emplace(viterbi_config);
  render::LoadModel(scenarios::IntruderModelPath(config));
  FrameMaker maker(config);
  const int frames = maker.frames();
  const sim::CameraIntrinsics& k = maker.intrinsics();

  InstallInterruptHandler();
  std::optional<StagedOutputDir> staged;
  if (files) staged.emplace(options.out_dir, options.force);
  StagedOutputDir* out = files ? &*staged : nullptr;
  std::ofstream truth_file, det_file;
  sim::TruthCsvWriter truth_writer(truth_file);
  if (files) {
    truth_file.open(out->Path("truth.csv"), std::ios::binary);
    truth_writer.WriteHeader();
    det_file.open(out->Path("detections.csv"), std::ios::binary);
    det_file << "frame,t_s,range_m,algorithm,statistic,row,col,error_px,tracked,declared,"
                "false_alarm,tdsnr_db,fdsnr_db,delta_dsnr_db\n";
  }
  cv::VideoWriter video;
  if (out_cfg.video) {
    const std::string path = out->Path("video.mp4");
    video.open(path, cv::CAP_FFMPEG, cv::VideoWriter::fourcc('m', 'p', '4', 'v'),
               config.sim.frame_rate_hz, cv::Size(k.width, k.height), true);
    if (!video.isOpened()) throw Error("cannot open the video writer (FFmpeg mp4v)", "", path);
  }

  RunResult result;
  result.hmm.enabled = run_hmm;
  result.hmm.threshold = config.detector.hmm_threshold;
  result.viterbi.enabled = run_viterbi;
  result.viterbi.threshold = config.detector.viterbi_threshold;
  eval::RunScorer hmm_scorer(config.eval), viterbi_scorer(config.eval);
  StageTimes& times = result.times;
  const auto wall0 = Clock::now();

  ProgressBar progress("run " + config.name, frames, ProgressBar::ShouldShow(options.quiet));
  PacketRing ring(options.pipelined ? 4 : 1);
  std::exception_ptr stage1_error;
  auto stage1 = [&]() {
    try {
      for (int i = 0; i < frames && !Interrupted(); ++i) {
        FramePacket* p = ring.AcquireFree();
        if (!p) return;
        maker.Make(i, &p->truth, &p->image, &p->cmo, &p->sim_s, &p->render_s, &p->cmo_s);
        p->last = false;
        ring.SubmitReady(p);
      }
    } catch (...) {
      stage1_error = std::current_exception();
    }
    maker.ReleaseRenderer();
    if (FramePacket* p = ring.AcquireFree()) {
      p->last = true;
      ring.SubmitReady(p);
    }
  };
  std::thread worker;
  if (options.pipelined) worker = std::thread(stage1);

  char line[320];
  cv::Mat overlay;
  auto score_row = [&](const FramePacket& p, const char* name, const eval::TruthSample& ts,
                       const eval::Estimate& e, const eval::FrameScore& s,
                       eval::RunScorer* scorer) {
    scorer->Add(ts, s);
    if (!files) return;
    std::snprintf(line, sizeof(line), "%d,%.6f,%.4f,%s,%.17g,%d,%d,%.4f,%d,%d,%d,%.6f,%.6f,%.6f\n",
                  p.truth.frame, p.truth.t_s, p.truth.range_m, name, e.statistic, e.row, e.col,
                  s.error_px, s.tracked, s.declared, s.false_alarm, s.tdsnr_db, s.fdsnr_db,
                  s.delta_dsnr_db);
    det_file << line;
  };

  int done = 0;
  try {
    for (;;) {
      if (!options.pipelined) {
        if (done == frames || Interrupted()) break;
        FramePacket* p = ring.AcquireFree();
        maker.Make(done, &p->truth, &p->image, &p->cmo, &p->sim_s, &p->render_s, &p->cmo_s);
        p->last = false;
        ring.SubmitReady(p);
      }
      FramePacket* p = ring.AcquireReady();
      if (!p || p->last) break;
      times.sim_s += p->sim_s;
      times.render_s += p->render_s;
      times.cmo_s += p->cmo_s;
      std::optional<eval::Estimate> hmm_est, viterbi_est;
      auto t0 = Clock::now();
      const detector::HmmOutput* h = hmm ? &hmm->Step(p->cmo) : nullptr;
      auto t1 = Clock::now();
      const detector::ViterbiOutput* v = viterbi ? &viterbi->Step(p->cmo) : nullptr;
      auto t2 = Clock::now();
      times.hmm_s += std::chrono::duration<double>(t1 - t0).count();
      times.viterbi_s += std::chrono::duration<double>(t2 - t1).count();
      const eval::TruthSample ts = ToTruthSample(p->truth);
      if (h) {
        hmm_est = eval::Estimate{h->eta, h->row, h->col};
        score_row(*p, "hmm", ts, *hmm_est,
                  eval::ScoreFrame(eval::ScoredMap<float>{hmm->posterior_unnormalised(h->dominant),
                                                          1.0 / hmm->posterior_mass(h->dominant),
                                                          hmm->posterior_row_sums(h->dominant),
                                                          hmm->posterior_row_maxima(h->dominant)},
                                   ts, *hmm_est, config.detector.hmm_threshold, config.eval),
                  &hmm_scorer);
      }
      if (v) {
        viterbi_est = eval::Estimate{v->statistic, v->row, v->col};
        score_row(
            *p, "viterbi", ts, *viterbi_est,
            eval::ScoreFrame(
                eval::ScoredMap<uint16_t>{viterbi->dmax_state(), detector::kViterbiStateScale,
                                          viterbi->dmax_row_sums(), viterbi->dmax_row_maxima()},
                ts, *viterbi_est, config.detector.viterbi_threshold, config.eval),
            &viterbi_scorer);
      }
      auto t3 = Clock::now();
      times.eval_s += std::chrono::duration<double>(t3 - t2).count();
      if (files) truth_writer.WriteRow(p->truth);
      if (out_cfg.video || out_cfg.frames_png) {
        if (out_cfg.video) {
          DrawOverlay(*p, hmm_est, viterbi_est, &overlay);
          video.write(overlay);
        }
        if (out_cfg.frames_png) {
          char file[64];
          std::snprintf(file, sizeof(file), "frames/frame_%06d.png", p->truth.frame);
          if (!cv::imwrite(out->Path(file), detector::AsMat(p->image))) {
            throw Error("cannot write PNG frame", "", out->Path(file));
          }
        }
      }
      if (out_cfg.maps) {
        WriteFloatMap(*out, "cmo", p->truth.frame, detector::AsMat(p->cmo));
        if (h)
          WriteFloatMap(*out, "hmm", p->truth.frame, detector::AsMat(hmm->posterior(h->dominant)));
        if (v) {
          const ImageF dmax = viterbi->dmax();
          WriteFloatMap(*out, "viterbi", p->truth.frame, detector::AsMat(dmax));
        }
      }
      times.write_s += Since(t3);
      ring.Release(p);
      progress.Update(++done);
    }
  } catch (...) {
    ring.Cancel();
    if (worker.joinable()) worker.join();
    throw;
  }
  if (worker.joinable()) worker.join();
  progress.Finish();
  if (stage1_error) std::rethrow_exception(stage1_error);
  if (Interrupted()) throw Error("interrupted; no output written", "", options.out_dir);
  times.frames = done;
  times.wall_s = Since(wall0);
  result.frames = done;
  result.hmm.summary = hmm_scorer.summary();
  result.viterbi.summary = viterbi_scorer.summary();

  if (!files) return result;
  truth_file.close();
  det_file.close();
  if (!truth_file || !det_file) throw Error("write failed (disk full?)", "", out->Path(""));
  if (video.isOpened()) video.release();
  WriteFileAtomically(out->Path("summary.json"),
                      RunSummaryJson(config, result, options).dump(2) + "\n");
  if (out_cfg.plots) MakeRunPlots(out->Path(""));
  out->Commit();
  result.out_dir = out->final_dir();
  return result;
}

nlohmann::ordered_json RunSummaryJson(const scenarios::ScenarioConfig& config,
                                      const RunResult& result, const RunOptions& options) {
  const sim::CameraIntrinsics k = config.sim.camera.Intrinsics();
  nlohmann::ordered_json j;
  j["software"] = {{"name", "daasim"}, {"version", Version()}};
  j["scenario"] = {
      {"name", config.name}, {"description", config.description}, {"seed", config.seed}};
  j["image"] = {{"width", k.width}, {"height", k.height}, {"fx_px", k.fx}, {"fy_px", k.fy}};
  j["frames"] = result.frames;
  j["frame_rate_hz"] = config.sim.frame_rate_hz;
  // What the ΔDSNR figures mean (docs/validation.md, "Which value is P_T").
  j["eval"] = {{"target_value", eval::TargetValueName(config.eval.target_value)}};
  j["algorithms"] = nlohmann::ordered_json::object();
  if (result.hmm.enabled) {
    j["algorithms"]["hmm"] =
        SummaryJson(result.hmm, options.baseline_delta_dsnr_hmm_db, config.sim.frame_rate_hz);
  }
  if (result.viterbi.enabled) {
    j["algorithms"]["viterbi"] = SummaryJson(result.viterbi, options.baseline_delta_dsnr_viterbi_db,
                                             config.sim.frame_rate_hz);
  }
  const StageTimes& times = result.times;
  j["timing"] = {{"wall_s", times.wall_s},
                 {"frames_per_second", result.frames / std::max(times.wall_s, 1e-9)}};
  j["inputs_yaml"] = scenarios::EmitScenario(config);
  return j;
}

std::string FormatRunTable(const scenarios::ScenarioConfig& config, const RunResult& r) {
  std::string s;
  char buf[400];
  std::snprintf(buf, sizeof(buf), "daasim run %s: %d frames (%.1f s at %.0f Hz)\n",
                config.name.c_str(), r.frames, r.frames / config.sim.frame_rate_hz,
                config.sim.frame_rate_hz);
  s += buf;
  std::snprintf(buf, sizeof(buf), "  %-8s %10s %12s %10s %10s %10s %8s %9s\n", "algo", "detected",
                "range [m]", "TTI [s]", "dDSNR[dB]", "12.5 s", "tracked", "false al.");
  s += buf;
  auto row = [&](const char* name, const AlgorithmResult& a) {
    if (!a.enabled) return;
    const eval::RunSummary& m = a.summary;
    if (m.consistent_detection) {
      std::snprintf(buf, sizeof(buf), "  %-8s %10s %12.0f %10.1f %10.2f %10s %7.0f%% %9d\n", name,
                    "yes", m.detection_range_m, m.detection_tti_s, m.detection_delta_dsnr_db,
                    m.meets_12_5s_rule ? "met" : "NOT met", 100 * m.tracking_fraction,
                    m.false_alarms);
    } else {
      std::snprintf(buf, sizeof(buf), "  %-8s %10s %12s %10s %10s %10s %7.0f%% %9d\n", name, "no",
                    "-", "-", "-", "-", 100 * m.tracking_fraction, m.false_alarms);
    }
    s += buf;
  };
  row("hmm", r.hmm);
  row("viterbi", r.viterbi);
  s += "  outputs: " + r.out_dir + "/\n";
  return s;
}

std::string FormatProfile(const StageTimes& t) {
  const int n = std::max(t.frames, 1);
  char buf[800];
  std::snprintf(buf, sizeof(buf),
                "profile (%d frames, ms/frame): sim %.3f | render %.3f | cmo %.3f || hmm %.3f | "
                "viterbi %.3f | eval %.3f | write %.3f\n"
                "  stage 1 (sim+render+cmo) %.3f ms, stage 2 (detect+eval+write) %.3f ms; "
                "wall %.3f ms/frame = %.1f frames/s\n",
                t.frames, 1e3 * t.sim_s / n, 1e3 * t.render_s / n, 1e3 * t.cmo_s / n,
                1e3 * t.hmm_s / n, 1e3 * t.viterbi_s / n, 1e3 * t.eval_s / n, 1e3 * t.write_s / n,
                1e3 * (t.sim_s + t.render_s + t.cmo_s) / n,
                1e3 * (t.hmm_s + t.viterbi_s + t.eval_s + t.write_s) / n, 1e3 * t.wall_s / n,
                n / std::max(t.wall_s, 1e-9));
  return buf;
}

}  // namespace daasim::app
