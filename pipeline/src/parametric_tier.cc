#include "daasim/pipeline/parametric_tier.h"

#include <chrono>
#include <cmath>
#include <filesystem>
#include <map>
#include <mutex>

#include "daasim/core/files.h"
#include "daasim/core/output_dir.h"
#include "daasim/core/rng.h"
#include "daasim/daa/kinematic_run.h"
#include "daasim/pipeline/daa_loop.h"

namespace daasim::pipeline {

surrogate::FrameFeatures SensorFeatures(const sim::FrameTruth& t) {
  surrogate::FrameFeatures x;
  x.range_m = t.range_m;
  x.target_size_px = std::max(t.bbox_px.u_max - t.bbox_px.u_min, t.bbox_px.v_max - t.bbox_px.v_min);
  if (!std::isfinite(x.target_size_px)) x.target_size_px = 0;
  x.in_view = t.in_view;
  x.below_horizon = !t.above_horizon;
  x.jitter_px = t.motion.valid ? std::hypot(t.motion.dx_px, t.motion.dy_px) : 0;
  return x;
}

std::string SensorModelPath(const scenarios::ScenarioConfig& config) {
  return scenarios::ScenarioDataPath(config, config.daa.sensor_model_file,
                                     scenarios::AssetDir() + "/sensor_models/default.json");
}

const surrogate::SensorModel& LoadSensorModel(const scenarios::ScenarioConfig& config) {
  // A study reads the same file for thousands of encounters: parse it once.
  static std::mutex mu;
  static std::map<std::string, surrogate::SensorModel> cache;
  const std::string path = SensorModelPath(config);
  std::lock_guard<std::mutex> lock(mu);
  auto it = cache.find(path);
  if (it == cache.end())
    it = cache.emplace(path, surrogate::ParseSensorModel(ReadFile(path), path)).first;
  return it->second;
}

RunResult RunParametric(const scenarios::ScenarioConfig& config, const RunOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  config.Validate();
  const surrogate::SensorModel& model = LoadSensorModel(config);
  sim::SimConfig sim = config.sim;
  sim.gyro.simulated = false;  // the sensor model reads no gyro
  if (config.max_frames > 0)
    sim.duration_s = std::min(sim.duration_s, (config.max_frames - 1) / sim.frame_rate_hz);
  scenarios::DaaSettings settings = config.daa;
  settings.sources.clear();  // the sensor model stands for the detectors the tracker listens to
  AlertingChain chain(settings, sim);
  const sim::CameraIntrinsics k = sim.camera.Intrinsics();
  Rng rng(Rng::DeriveSeed(config.seed, 200));
  bool prev = false;
  const daa::AlertCallback sensor = [&](const sim::FrameTruth& t) -> std::optional<daa::Alert> {
    const surrogate::FrameFeatures x = SensorFeatures(t);
    Declaration d[2];
    int n = 0;
    prev = x.in_view && surrogate::SampleDeclaration(model, x, prev, rng);
    if (prev) {
      const Eigen::Vector2d e = surrogate::SampleBearingErrorPx(model, x, rng);
      d[n++] = {"parametric", t.centre_px.u + e.x(), t.centre_px.v + e.y(),
                1.0,          std::nullopt,          true};
    }
    if (surrogate::SampleFalseDeclaration(model, x, rng)) {
      d[n++] = {"parametric",
                rng.Uniform(-0.5, k.width - 0.5),
                rng.Uniform(-0.5, k.height - 0.5),
                1.0,
                std::nullopt,
                false};
    }
    const FrameAlert a = chain.Step(t, std::span<const Declaration>(d, static_cast<size_t>(n)));
    if (a.level < config.daa.trigger) return std::nullopt;
    daa::Alert out;
    out.level = std::string(track::ToString(a.level));
    out.triggers_manoeuvre = config.daa.avoid;
    out.threat_rel_bearing_rad = a.rel_bearing_rad;
    out.threat_elevation_rad = a.elevation_rad;
    return out;
  };
  const uint64_t sim_seed = SimulationSeed(config);
  const daa::ClosedLoopResult equipped =
      daa::ClosedLoopKinematic(sim, sim_seed, config.daa.manoeuvre).Run(sensor);
  RunResult result;
  result.frames = static_cast<int>(equipped.samples.size());
  result.daa = MakeDaaResult(config, "parametric", chain.figures(), equipped.samples,
                             equipped.t_manoeuvre_start_s);
  result.times.frames = result.frames;
  result.times.wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (!options.out_dir.empty()) {
    StagedOutputDir dir(options.out_dir, options.force);
    WriteFileAtomically(dir.Path("summary.json"),
                        RunSummaryJson(config, result, options).dump(2) + "\n");
    dir.Commit();
    result.out_dir = dir.final_dir();
  }
  return result;
}

}  // namespace daasim::pipeline
