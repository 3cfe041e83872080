#include "run_outputs.h"

#include <cmath>
#include <cstdio>
#include <opencv2/imgproc.hpp>

#include "daasim/core/error.h"
#include "daasim/core/files.h"
#include "daasim/detector/cv_interop.h"
#include "daasim/pipeline/float_map.h"
#include "daasim/pipeline/plots.h"

namespace daasim::pipeline {
namespace {

const eval::Estimate* EstimateOf(const FrameRecord& r, const char* algorithm) {
  for (const auto& d : r.detections) {
    if (d.algorithm == algorithm) return &d.estimate;
  }
  return nullptr;
}

// The camera frame with the truth (green circle), the HMM (blue cross) and Viterbi
// (orange square) estimates, time, range and time to impact.
void DrawOverlay(const Image8& image, const FrameRecord& r, cv::Mat* bgr) {
  cv::cvtColor(detector::AsMat(image), *bgr, cv::COLOR_GRAY2BGR);
  const sim::FrameTruth& t = r.truth;
  const eval::Estimate* hmm = EstimateOf(r, "hmm");
  const eval::Estimate* viterbi = EstimateOf(r, "viterbi");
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
  auto stat = [&](const char* name, const eval::Estimate* e, cv::Scalar colour) {
    if (!e) return;
    std::snprintf(text, sizeof(text), "%s %.4g", name, e->statistic);
    cv::putText(*bgr, text, {8, y}, cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0), 3,
                cv::LINE_AA);
    cv::putText(*bgr, text, {8, y}, cv::FONT_HERSHEY_SIMPLEX, 0.5, colour, 1, cv::LINE_AA);
    y += 20;
  };
  stat("HMM eta", hmm, cv::Scalar(255, 120, 0));
  stat("Viterbi lambda", viterbi, cv::Scalar(0, 140, 255));
  // The closed loop: each track where it points, confirmed ones bold, and the alert.
  for (const FrameRecord::TrackMark& m : r.tracks) {
    const cv::Scalar magenta(255, 0, 255);
    const cv::Point c(static_cast<int>(std::lround(m.px.u)), static_cast<int>(std::lround(m.px.v)));
    cv::rectangle(*bgr, c - cv::Point(12, 12), c + cv::Point(12, 12), magenta, m.confirmed ? 2 : 1);
    std::snprintf(text, sizeof(text), "T%d", m.id);
    cv::putText(*bgr, text, c + cv::Point(14, -14), cv::FONT_HERSHEY_SIMPLEX, 0.4, magenta, 1,
                cv::LINE_AA);
  }
  if (r.alert.level != track::AlertLevel::kNone) {
    std::snprintf(text, sizeof(text), "ALERT %s (track %d)",
                  std::string(track::ToString(r.alert.level)).c_str(), r.alert.track_id);
    cv::putText(*bgr, text, {8, y + 10}, cv::FONT_HERSHEY_SIMPLEX, 0.7, cv::Scalar(0, 0, 255), 2,
                cv::LINE_AA);
  }
}

}  // namespace

RunOutputs::RunOutputs(const scenarios::ScenarioConfig& config, const std::string& out_dir,
                       bool force, const sim::CameraIntrinsics& intrinsics)
    : config_(config), settings_(config.output), dir_(out_dir, force), truth_writer_(truth_file_) {
  truth_file_.open(dir_.Path("truth.csv"), std::ios::binary);
  truth_writer_.WriteHeader(
      ",stab_applied,stab_valid,stab_dx_px,stab_dy_px,stab_confidence,stab_error_dx_px,"
      "stab_error_dy_px,residual_dx_px,residual_dy_px");
  detections_file_.open(dir_.Path("detections.csv"), std::ios::binary);
  detections_file_ << "frame,t_s,range_m,algorithm,statistic,row,col,error_px,tracked,declared,"
                      "false_alarm,tdsnr_db,fdsnr_db,delta_dsnr_db\n";
  if (!config.sim.traffic.empty() || config.sim.birds.count > 0) {
    objects_file_.open(dir_.Path("objects.csv"), std::ios::binary);
    objects_file_ << sim::ObjectsCsvHeader() << '\n';
  }
  if (config.daa.enabled) {
    tracks_file_.open(dir_.Path("tracks.csv"), std::ios::binary);
    tracks_file_ << AlertingChain::TracksCsvHeader();
  }
  if (settings_.video) {
    const std::string path = dir_.Path("video.mp4");
    video_ = media::CreateVideo(path, "mp4v", config.sim.frame_rate_hz, intrinsics.width,
                                intrinsics.height);
    if (video_ == nullptr) throw Error("cannot open the video writer (FFmpeg mp4v)", "", path);
  }
}

void RunOutputs::WriteFrame(const FrameRecord& r, const Image8& image, const Image8& cmo,
                            const DetectorSet& detectors) {
  const sim::FrameTruth& t = r.truth;
  char line[320];
  for (const auto& d : r.detections) {
    const eval::Estimate& e = d.estimate;
    const eval::FrameScore& s = d.score;
    std::snprintf(line, sizeof(line), "%d,%.6f,%.4f,%s,%.17g,%d,%d,%.4f,%d,%d,%d,%.6f,%.6f,%.6f\n",
                  t.frame, t.t_s, t.range_m, d.algorithm.c_str(), e.statistic, e.row, e.col,
                  s.error_px, s.tracked, s.declared, s.false_alarm, s.tdsnr_db, s.fdsnr_db,
                  s.delta_dsnr_db);
    detections_file_ << line;
  }
  const StabilizationRecord& st = r.stabilization;
  // One spelling for a missing value, as in the truth's columns ("-nan" never).
  auto num = [](double v) { return std::isfinite(v) ? v : std::nan(""); };
  std::snprintf(line, sizeof(line), ",%d,%d,%.5f,%.5f,%.4f,%.5f,%.5f,%.5f,%.5f", st.applied,
                st.estimate.valid, st.estimate.dx_px, st.estimate.dy_px, st.estimate.confidence,
                num(st.error_dx_px), num(st.error_dy_px), num(st.residual_dx_px),
                num(st.residual_dy_px));
  truth_writer_.WriteRow(t, line);
  if (objects_file_.is_open()) {
    objects_rows_.clear();
    sim::AppendObjectsCsvRows(t, &objects_rows_);
    objects_file_ << objects_rows_;
  }
  if (settings_.video) {
    DrawOverlay(image, r, &overlay_);
    video_->Write(overlay_);
  }
  if (settings_.frames_png) {
    char file[64];
    std::snprintf(file, sizeof(file), "frames/frame_%06d.png", t.frame);
    if (!media::WriteImage(dir_.Path(file), detector::AsMat(image))) {
      throw Error("cannot write PNG frame", "", dir_.Path(file));
    }
  }
  if (settings_.maps) {
    WriteFloatMap(dir_, "cmo", t.frame, detector::AsMat(cmo));
    for (int i = 0; i < detectors.size(); ++i) {
      const ImageF map = detectors.at(i).OutputMap();
      WriteFloatMap(dir_, detectors.at(i).name(), t.frame, detector::AsMat(map));
    }
  }
}

void RunOutputs::WriteDaaTrajectories(const DaaResult& daa) {
  std::string csv =
      "run,t_s,ownship_e_m,ownship_n_m,ownship_u_m,intruder_e_m,intruder_n_m,intruder_u_m\n";
  char line[256];
  for (const auto& [run, samples] : {std::pair{"equipped", &daa.equipped_samples},
                                     std::pair{"unequipped", &daa.unequipped_samples}}) {
    for (const daa::TrajectorySample& x : *samples) {
      std::snprintf(line, sizeof(line), "%s,%.4f,%.3f,%.3f,%.3f,%.3f,%.3f,%.3f\n", run, x.t_s,
                    x.ownship_p_W.x(), x.ownship_p_W.y(), x.ownship_p_W.z(), x.intruder_p_W.x(),
                    x.intruder_p_W.y(), x.intruder_p_W.z());
      csv += line;
    }
  }
  WriteFileAtomically(dir_.Path("daa_trajectories.csv"), csv);
}

std::string RunOutputs::Commit(const nlohmann::ordered_json& summary) {
  truth_file_.close();
  detections_file_.close();
  if (tracks_file_.is_open()) tracks_file_.close();
  const bool objects_ok = !objects_file_.is_open() || (objects_file_.close(), bool(objects_file_));
  if (!truth_file_ || !detections_file_ || (config_.daa.enabled && !tracks_file_) || !objects_ok) {
    throw Error("write failed (disk full?)", "", dir_.Path(""));
  }
  video_.reset();  // writes the trailer
  WriteFileAtomically(dir_.Path("summary.json"), summary.dump(2) + "\n");
  if (settings_.plots) MakeRunPlots(dir_.Path(""));
  dir_.Commit();
  return dir_.final_dir();
}

}  // namespace daasim::pipeline
