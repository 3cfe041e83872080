#include "daasim/pipeline/frame_maker.h"

#include <chrono>

#include "daasim/core/rng.h"
#include "daasim/detector/cmo.h"
#include "daasim/pipeline/engagement_view.h"

namespace daasim::pipeline {
namespace {
using Clock = std::chrono::steady_clock;
double Seconds(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}
}  // namespace

FrameMaker::FrameMaker(const scenarios::ScenarioConfig& config, bool with_intruder)
    : config_(config),
      simulation_(config.sim, Rng::DeriveSeed(config.seed, 100)),
      intruder_dims_(sim::PresetAirframe(config.intruder.airframe)),
      model_path_(scenarios::IntruderModelPath(config)),
      with_intruder_(with_intruder),
      frames_(config.NumFrames()) {
  view_ = SceneView(config, simulation_.intrinsics());
}

FrameMaker::~FrameMaker() = default;

void FrameMaker::Make(int k, sim::FrameTruth* truth, Image8* image, Image8* cmo, double* sim_s,
                      double* render_s, double* cmo_s) {
  DAASIM_CHECK(k == next_);
  ++next_;
  auto t0 = Clock::now();
  sim::FrameTruth t;
  DAASIM_CHECK(simulation_.Step(&t));
  DAASIM_CHECK(t.frame == k);
  UpdateView(t, k > 0 ? &previous_ : nullptr, 1.0 / config_.sim.frame_rate_hz, model_path_,
             intruder_dims_, &view_);
  if (!with_intruder_) view_.instances.clear();
  previous_ = t;
  auto t1 = Clock::now();
  if (image) {
    if (!renderer_) renderer_ = std::make_unique<render::Renderer>();
    renderer_->Render(view_, image);
  }
  auto t2 = Clock::now();
  if (cmo && image) detector::Cmo(*image, cmo, config_.detector.cmo);
  auto t3 = Clock::now();
  if (truth) *truth = t;
  if (sim_s) *sim_s = Seconds(t0, t1);
  if (render_s) *render_s = Seconds(t1, t2);
  if (cmo_s) *cmo_s = Seconds(t2, t3);
}

}  // namespace daasim::pipeline
