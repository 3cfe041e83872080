#include "daasim/pipeline/run.h"

#include <Eigen/LU>
#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <exception>
#include <limits>
#include <mutex>
#include <thread>

#include "daasim/core/interrupt.h"
#include "daasim/core/progress.h"
#include "daasim/core/version.h"
#include "daasim/pipeline/detector_set.h"
#include "daasim/pipeline/engagement_view.h"
#include "daasim/pipeline/frame_maker.h"
#include "daasim/pipeline/parametric_tier.h"
#include "daasim/render/model.h"
#include "daasim/track/extent.h"
#include "run_outputs.h"

namespace daasim::pipeline {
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
  StabilizedStage stage;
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

constexpr int kPipelineDepth = 4;  // frames stage 1 may run ahead of stage 2

// The scenario, once its intruder model has been read (a bad model file fails here,
// before any output exists).
const scenarios::ScenarioConfig& WithModelLoaded(const scenarios::ScenarioConfig& config) {
  render::LoadModel(scenarios::IntruderModelPath(config));
  return config;
}

nlohmann::ordered_json AlgorithmJson(const AlgorithmResult& a, std::optional<double> baseline,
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
  if (!s.aircraft.empty()) {
    // Only with further objects, so a one-intruder run's summary is what it was.
    j["bird_false_alarms"] = s.bird_false_alarms;
    nlohmann::ordered_json objects = nlohmann::ordered_json::array();
    for (const eval::RunSummary::ObjectDetections& d : s.aircraft) {
      objects.push_back({{"id", d.id},
                         {"frames_in_view", d.frames_in_view},
                         {"declared_frames", d.declared_frames},
                         {"first_detection_frame", d.first_detection_frame},
                         {"first_detection_range_m", d.first_detection_range_m}});
    }
    j["aircraft"] = objects;
  }
  const double hours = s.frames / frame_rate_hz / 3600.0;
  j["false_alarms_per_hour"] = hours > 0 ? s.false_alarms / hours : 0.0;
  // What clutter costs (docs/metrics.md): the false alarms off birds by the side of the
  // visible horizon the declaration looks at, over the time observed.
  j["observed_s"] = s.observed_s;
  j["false_alarms_above_horizon"] = s.false_alarms_above_horizon;
  j["false_alarms_below_horizon"] = s.false_alarms_below_horizon;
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

nlohmann::ordered_json MagnitudeJson(const MagnitudeStats& m) {
  nlohmann::ordered_json j;
  j["frames"] = m.count;
  j["rms"] = m.rms;
  j["p95"] = m.p95;
  j["max"] = m.max;
  j["fraction_over_1px"] = m.over_1px;
  j["fraction_over_3px"] = m.over_3px;
  return j;
}

nlohmann::ordered_json StabilizationJson(const StabilizationSummary& s) {
  nlohmann::ordered_json j;
  j["method"] = s.method;
  j["frames"] = s.frames;
  j["frames_without_estimate"] = s.frames_without_estimate;
  j["no_estimate_fraction"] = s.no_estimate_fraction;
  j["estimate_error_px"] = MagnitudeJson(s.estimate_error_px);
  j["residual_motion_px"] = MagnitudeJson(s.residual_motion_px);
  j["raw_motion_px"] = MagnitudeJson(s.raw_motion_px);
  return j;
}

// A closed loop steers the ownship from each frame's detections, so stage 1 must not run
// ahead of stage 2.
RunOptions EffectiveOptions(const RunOptions& o, const scenarios::ScenarioConfig& config) {
  RunOptions e = o;
  if (config.daa.enabled) e.pipelined = false;
  return e;
}

}  // namespace

struct EngagementRun::Impl {
  // A copy: the run outlives the caller's expression (FrameMaker and RunOutputs refer to
  // this one).
  const scenarios::ScenarioConfig config;
  RunOptions options;
  DetectorSet detectors;
  FrameMaker maker;
  std::vector<eval::RunScorer> scorers;  // one per detector
  StabilizationScorer stabilization_scorer;
  std::unique_ptr<RunOutputs> outputs;  // null: nothing written
  // The closed loop (daa.enabled): the alerting chain, the manoeuvre, the equipped
  // trajectory.
  std::optional<AlertingChain> alerting;
  std::optional<daa::AvoidanceManoeuvre> manoeuvre;
  std::vector<daa::TrajectorySample> daa_samples;
  std::vector<Declaration> daa_declarations;  // per-frame buffers, reused
  std::string daa_rows;
  eval::TruthSample truth_sample;  // the frame's truth for scoring, reused
  RunResult result;
  FrameRecord record;
  int done = 0;
  bool finished = false;
  Clock::time_point wall0;
  ProgressBar progress;

  // Stage 1 and its hand-over.
  PacketRing ring;
  FramePacket* current = nullptr;  // the packet of the frame last stepped (stage 2 holds it)
  std::thread worker;
  std::exception_ptr stage1_error;

  static DetectorSet MakeDetectors(const scenarios::ScenarioConfig& config,
                                   const RunOptions& options) {
    config.Validate();
    DetectorSetConfig c = DetectorSetConfigOf(config);
    c.threads_per_detector = options.detector_threads;
    return DetectorSet(c, c.hmm ? LoadLikelihoodTable(config) : detector::LikelihoodTable());
  }

  Impl(const scenarios::ScenarioConfig& c, const RunOptions& o)
      : config(c),
        options(EffectiveOptions(o, c)),
        detectors(MakeDetectors(config, o)),
        maker(WithModelLoaded(config)),
        stabilization_scorer(stabilize::MethodName(config.stabilization.method),
                             maker.intrinsics()),
        progress("run " + c.name, maker.frames(), ProgressBar::ShouldShow(o.quiet)),
        ring(options.pipelined ? kPipelineDepth : 1) {
    for (int i = 0; i < detectors.size(); ++i)
      scorers.emplace_back(config.eval, config.sim.frame_rate_hz);
    result.hmm.enabled = detectors.Find("hmm") != nullptr;
    result.hmm.threshold = config.detector.hmm_threshold;
    result.viterbi.enabled = detectors.Find("viterbi") != nullptr;
    result.viterbi.threshold = config.detector.viterbi_threshold;
    for (int i = 0; i < detectors.size(); ++i) {
      const Detector& d = detectors.at(i);
      if (d.name() == "hmm" || d.name() == "viterbi") continue;
      result.others.push_back({d.name(), {true, d.threshold(), {}}});
    }
    if (config.daa.enabled) OpenClosedLoop();
    InstallInterruptHandler();
    // Inputs are open; now the outputs.
    if (!options.out_dir.empty()) {
      outputs =
          std::make_unique<RunOutputs>(config, options.out_dir, options.force, maker.intrinsics());
    }
    wall0 = Clock::now();
    if (options.pipelined) worker = std::thread([this] { RunStage1(); });
  }

  ~Impl() {
    ring.Cancel();
    if (worker.joinable()) worker.join();
  }

  void OpenClosedLoop() {
    DAASIM_REQUIRE(config.daa.sensor == scenarios::DaaSensor::kImage, "daa.sensor", "parametric",
                   "an EngagementRun renders frames: the parametric tier is RunScenario's");
    alerting.emplace(config.daa, config.sim);
    manoeuvre.emplace(config.daa.manoeuvre);
    daa_samples.reserve(static_cast<size_t>(maker.frames()));
  }

  // The closed loop's stage: declarations to tracks and alerts, the manoeuvre flown from
  // the next frame on.
  void StepClosedLoop(const FramePacket& p) {
    std::vector<Declaration>& declarations = daa_declarations;
    declarations.clear();
    for (int i = 0; i < detectors.size(); ++i) {
      const FrameRecord::Detection& d = record.detections[static_cast<size_t>(i)];
      if (!d.score.declared) continue;
      Declaration x;
      x.source = d.algorithm;
      x.u_px = d.estimate.col;
      x.v_px = d.estimate.row;
      x.statistic = d.estimate.statistic;
      // The size is read where the detector saw the target: in the CMO of its frame.
      const eval::Estimate seen = detectors.at(i).estimate();
      x.extent_px = track::MeasureExtentPx(p.cmo, seen.row, seen.col, config.daa.extent);
      x.on_target = d.score.on_target;
      declarations.push_back(x);
    }
    const sim::FrameTruth& t = record.truth;
    record.alert = alerting->Step(t, declarations);
    if (config.daa.avoid && record.alert.level >= config.daa.trigger)
      manoeuvre->OnAlert(t.t_s, record.alert.rel_bearing_rad, record.alert.elevation_rad);
    if (const std::optional<sim::FlightCommand> cmd = manoeuvre->Command(t.t_s, t.ownship))
      maker.CommandOwnship(*cmd, manoeuvre->max_accel_mps2());
    daa_samples.push_back({t.t_s, t.ownship.p_W, t.intruder.p_W});
    record.tracks.clear();
    const Eigen::Matrix3d R_CW = alerting->PlatformR_WC(t).transpose();
    for (const track::Track& tr : alerting->tracks()) {
      if (const auto px = sim::Project(maker.intrinsics(), R_CW * tr.los_W())) {
        record.tracks.push_back({tr.id, tr.status != track::TrackStatus::kTentative, *px});
      }
    }
    if (outputs) {
      daa_rows.clear();
      alerting->AppendTracksCsvRows(t, &daa_rows);
      outputs->WriteTracks(daa_rows);
    }
  }

  // The frame as a training row of the sensor model: did the detectors the tracker
  // listens to declare the target (the strongest such declaration gives the bearing
  // error), or declare something else.
  void Observe() {
    const sim::FrameTruth& t = record.truth;
    const surrogate::FrameFeatures x = SensorFeatures(t);
    surrogate::FrameObservation o;
    o.run_id = options.observation_run_id;
    o.t_s = t.t_s;
    o.range_m = x.range_m;
    o.target_size_px = x.target_size_px;
    o.in_view = x.in_view;
    o.below_horizon = x.below_horizon;
    o.jitter_px = x.jitter_px;
    o.contrast = x.contrast;
    double best = -std::numeric_limits<double>::infinity();
    for (const FrameRecord::Detection& d : record.detections) {
      if (!config.daa.Listens(d.algorithm)) continue;
      if (!d.score.declared) continue;
      if (!d.score.on_target) {
        o.false_declaration = true;
      } else if (d.estimate.statistic > best) {
        best = d.estimate.statistic;
        o.declared = true;
        o.bearing_error_u_px = d.estimate.col - t.centre_px.u;
        o.bearing_error_v_px = d.estimate.row - t.centre_px.v;
      }
    }
    options.observations->push_back(o);
  }

  // Stage 1: step sim, render, CMO.
  void MakeFrame(int k, FramePacket* p) {
    maker.Make(k, &p->truth, &p->image, &p->cmo, &p->sim_s, &p->render_s, &p->cmo_s, &p->stage);
    p->last = false;
  }

  void RunStage1() {
    try {
      for (int i = 0; i < maker.frames() && !Interrupted(); ++i) {
        FramePacket* p = ring.AcquireFree();
        if (!p) return;
        MakeFrame(i, p);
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
  }

  // The next frame from stage 1 (made here when not pipelined); null at the end.
  FramePacket* NextPacket() {
    if (!options.pipelined) {
      if (done == maker.frames() || Interrupted()) return nullptr;
      FramePacket* p = ring.AcquireFree();
      MakeFrame(done, p);
      return p;
    }
    FramePacket* p = ring.AcquireReady();
    if (!p || p->last) {
      if (stage1_error) std::rethrow_exception(stage1_error);
      return nullptr;
    }
    return p;
  }

  void Detect(const FramePacket& p) {
    DetectorInput in{p.cmo, p.stage.applied ? &p.stage.detect_mask : nullptr};
    in.frame = p.stage.applied ? &p.stage.frame : &p.image;
    in.index = p.truth.frame;
    in.t_s = p.truth.t_s;
    detectors.Step(in);
    for (int i = 0; i < detectors.size(); ++i) {
      const std::string& name = detectors.at(i).name();
      StageTimes& t = result.times;
      (name == "hmm"       ? t.hmm_s
       : name == "viterbi" ? t.viterbi_s
                           : t.external_s) += detectors.last_step_s(i);
    }
  }

  // The result slot of detector i.
  AlgorithmResult& ResultOf(int i) {
    const std::string& name = detectors.at(i).name();
    if (name == "hmm") return result.hmm;
    if (name == "viterbi") return result.viterbi;
    for (auto& [n, a] : result.others) {
      if (n == name) return a;
    }
    DAASIM_CHECK(false);
    return result.viterbi;
  }

  void Score(const FramePacket& p) {
    record.truth = p.truth;
    record.stabilization =
        stabilization_scorer.Score(p.truth, p.stage.applied ? &p.stage.result : nullptr);
    record.detections.resize(static_cast<size_t>(detectors.size()));
    DetectorFrameTruth(p, &truth_sample);
    const eval::TruthSample& ts = truth_sample;
    for (int i = 0; i < detectors.size(); ++i) {
      const Detector& d = detectors.at(i);
      FrameRecord::Detection& out = record.detections[static_cast<size_t>(i)];
      out.algorithm = d.name();
      out.estimate = ToRenderedFrame(d.estimate(), p);
      out.score = d.Score(ts, config.eval);
      scorers[static_cast<size_t>(i)].Add(ts, out.score);
    }
  }

  // The truth in the frame the detectors see: carried through the stabiliser's warp, and
  // out of view where the warp left no data. The horizon test looks at the rendered
  // frame's pixel a detector-frame position came from.
  void DetectorFrameTruth(const FramePacket& p, eval::TruthSample* out) const {
    eval::TruthSample& ts = *out;
    ToTruthSample(p.truth, &ts);
    ts.horizon = HorizonGeometryOf(maker.intrinsics(), p.truth.camera, config.sim.horizon);
    if (!p.stage.applied) return;
    ts.horizon.H_rendered_from_scored = p.stage.result.H_out_from_raw.inverse();
    const Image8& mask = p.stage.detect_mask;
    const auto warp = [&](PixelPos* centre, bool* in_view) {
      if (!*in_view) return;
      *centre = ApplyHomography(p.stage.result.H_out_from_raw, *centre);
      const int col = static_cast<int>(std::lround(centre->u));
      const int row = static_cast<int>(std::lround(centre->v));
      *in_view = row >= 0 && col >= 0 && row < mask.height() && col < mask.width() &&
                 mask.at(row, col) != 0;
    };
    warp(&ts.centre, &ts.in_view);
    for (eval::ObjectSample& o : ts.others) warp(&o.centre, &o.in_view);
  }

  // A detector's estimate, from the stabilised frame back to the rendered one.
  static eval::Estimate ToRenderedFrame(eval::Estimate e, const FramePacket& p) {
    if (p.stage.applied) ToRawFrame(p.stage.result.H_out_from_raw, &e.row, &e.col);
    return e;
  }

  bool Step() {
    DAASIM_REQUIRE(!finished, "EngagementRun::Step", done, "the run is finished");
    if (current) {
      ring.Release(current);
      current = nullptr;
    }
    FramePacket* p = NextPacket();
    if (!p) return false;
    current = p;
    StageTimes& times = result.times;
    times.sim_s += p->sim_s;
    times.render_s += p->render_s;
    times.stabilize_s += p->stage.seconds;
    times.cmo_s += p->cmo_s;
    Detect(*p);
    const auto t0 = Clock::now();
    Score(*p);
    if (alerting) StepClosedLoop(*p);
    if (options.observations) Observe();
    const auto t1 = Clock::now();
    times.eval_s += std::chrono::duration<double>(t1 - t0).count();
    if (outputs) outputs->WriteFrame(record, p->image, p->cmo, detectors);
    times.write_s += Since(t1);
    progress.Update(++done);
    return true;
  }

  RunResult Finish() {
    DAASIM_REQUIRE(!finished, "EngagementRun::Finish", done, "the run is finished");
    finished = true;
    if (current) ring.Release(current);
    current = nullptr;
    ring.Cancel();
    if (worker.joinable()) worker.join();
    progress.Finish();
    if (stage1_error) std::rethrow_exception(stage1_error);
    if (Interrupted()) throw Error("interrupted; no output written", "", options.out_dir);
    result.times.frames = done;
    result.times.wall_s = Since(wall0);
    result.frames = done;
    result.stabilization = stabilization_scorer.summary();
    for (int i = 0; i < detectors.size(); ++i) {
      ResultOf(i).summary = scorers[static_cast<size_t>(i)].summary();
    }
    if (alerting && !daa_samples.empty()) {
      std::optional<double> start;
      if (manoeuvre->active()) start = manoeuvre->t_start_s();
      result.daa = MakeDaaResult(config, "image", alerting->figures(), daa_samples, start);
      if (outputs) outputs->WriteDaaTrajectories(result.daa);
    }
    if (outputs) {
      result.out_dir = outputs->Commit(RunSummaryJson(config, result, options));
      outputs.reset();
    }
    return result;
  }
};

EngagementRun::EngagementRun(const scenarios::ScenarioConfig& config, const RunOptions& options)
    : impl_(std::make_unique<Impl>(config, options)) {}
EngagementRun::~EngagementRun() = default;
int EngagementRun::frames() const { return impl_->maker.frames(); }
int EngagementRun::frames_done() const { return impl_->done; }
bool EngagementRun::Step() { return impl_->Step(); }
const FrameRecord& EngagementRun::last_frame() const { return impl_->record; }
RunResult EngagementRun::Finish() { return impl_->Finish(); }

void EngagementRun::CommandOwnship(const sim::FlightCommand& command, double max_accel_mps2) {
  DAASIM_REQUIRE(!impl_->options.pipelined, "EngagementRun::CommandOwnship", "pipelined",
                 "a closed loop needs RunOptions::pipelined = false (stage 1 runs ahead)");
  impl_->maker.CommandOwnship(command, max_accel_mps2);
}

RunResult RunScenario(const scenarios::ScenarioConfig& config, const RunOptions& options) {
  if (config.daa.enabled && config.daa.sensor == scenarios::DaaSensor::kParametric)
    return RunParametric(config, options);
  EngagementRun run(config, options);
  while (run.Step()) {
  }
  return run.Finish();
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
  j["eval"] = {{"target_value", eval::TargetValueName(config.eval.target_value)},
               {"hmm_min_value", eval::HmmMinValueName(config.eval.hmm_min_value)}};
  j["stabilization"] = StabilizationJson(result.stabilization);
  j["algorithms"] = nlohmann::ordered_json::object();
  if (result.hmm.enabled) {
    j["algorithms"]["hmm"] =
        AlgorithmJson(result.hmm, options.baseline_delta_dsnr_hmm_db, config.sim.frame_rate_hz);
  }
  if (result.viterbi.enabled) {
    j["algorithms"]["viterbi"] = AlgorithmJson(
        result.viterbi, options.baseline_delta_dsnr_viterbi_db, config.sim.frame_rate_hz);
  }
  for (const auto& [name, a] : result.others) {
    j["algorithms"][name] = AlgorithmJson(a, std::nullopt, config.sim.frame_rate_hz);
  }
  if (result.daa.enabled) j["daa"] = DaaJson(result.daa);
  const StageTimes& times = result.times;
  j["timing"] = {{"wall_s", times.wall_s},
                 {"frames_per_second", result.frames / std::max(times.wall_s, 1e-9)}};
  j["inputs_yaml"] = scenarios::EmitScenario(config);
  return j;
}

}  // namespace daasim::pipeline
