#pragma once
// Training rows drawn from a known SensorModel along synthetic approach kinematics, for
// tests (the fit must recover the truth) and the benchmark. Shared by tests/surrogate and
// bench/surrogate.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "daasim/core/rng.h"
#include "daasim/surrogate/sensor_model.h"

namespace daasim::surrogate::testing {

// A detector whose declaration probability grows with size, falls with range and jitter
// and against terrain, and persists (prev_declared); noisier bearings on small targets.
inline SensorModel TrueModel() {
  SensorModel m;
  m.declaration.intercept = 1.6;
  m.declaration.min_size_px = 0.1;
  m.declaration.terms = {
      {Feature::kLogRange, -0.8, 0, true}, {Feature::kLogSize, 1.2, 0, true},
      {Feature::kJitter, -0.6, 0, true},   {Feature::kBelowHorizon, -0.7, 0, true},
      {Feature::kContrast, 0.04, 0, true}, {Feature::kPrevDeclared, 3.0, 0, true}};
  m.bearing.size_bin_edges_px = {4.0, 8.0, 16.0};
  const double sigma[] = {1.0, 0.6, 0.4, 0.3};
  for (const double s : sigma) m.bearing.bins.push_back({0, 0.1, -0.05, s, 1.2 * s, false});
  m.bearing.pooled = m.bearing.bins[1];
  m.false_declaration.above_horizon.rate = 0.002;
  m.false_declaration.below_horizon.rate = 0.02;
  return m;
}

struct SyntheticOptions {
  int runs = 200;
  int frames = 300;  // 20 s at 15 Hz
  double fps = 15;
  double outlier_fraction = 0;  // declarations whose bearing error is uniform +-15 px
  int64_t first_run_id = 0;
};

// Per run: an intruder of span 5-30 m closing at 60-150 m/s from 2-5 km, seen by a
// 1200 px focal-length camera (size = span * f / range), jitter 0.1-2 px, terrain behind
// in 40 % of runs, contrast 5-40 grey levels, and in 30 % of runs a stretch out of view.
inline std::vector<FrameObservation> SyntheticRuns(const SensorModel& truth,
                                                   const SyntheticOptions& opt, uint64_t seed) {
  std::vector<FrameObservation> rows;
  rows.reserve(static_cast<size_t>(opt.runs) * static_cast<size_t>(opt.frames));
  std::vector<FrameFeatures> x(static_cast<size_t>(opt.frames));
  std::vector<SampledFrame> out(x.size());
  for (int r = 0; r < opt.runs; ++r) {
    Rng rng(Rng::DeriveSeed(seed, static_cast<uint64_t>(r)));
    const double span = rng.Uniform(5, 30), speed = rng.Uniform(60, 150);
    const double r0 = rng.Uniform(2000, 5000), jitter = rng.Uniform(0.1, 2.0);
    const bool below = rng.Uniform() < 0.4;
    const double contrast = rng.Uniform(5, 40);
    int gap_begin = opt.frames, gap_end = opt.frames;
    if (rng.Uniform() < 0.3) {
      gap_begin = rng.UniformInt(0, opt.frames - 1);
      gap_end = std::min(opt.frames, gap_begin + rng.UniformInt(5, 40));
    }
    for (int k = 0; k < opt.frames; ++k) {
      const double range = std::max(100.0, r0 - speed * k / opt.fps);
      x[static_cast<size_t>(k)] = {
          range, span * 1200.0 / range, !(k >= gap_begin && k < gap_end), below, jitter, contrast};
    }
    SampleRun(truth, x, rng, out);
    for (int k = 0; k < opt.frames; ++k) {
      const FrameFeatures& f = x[static_cast<size_t>(k)];
      const SampledFrame& s = out[static_cast<size_t>(k)];
      FrameObservation o{
          opt.first_run_id + r, k / opt.fps, f.range_m,  f.target_size_px, f.in_view,
          f.below_horizon,      f.jitter_px, f.contrast, s.declared,       s.false_declaration};
      if (s.declared) {
        Eigen::Vector2d e = s.bearing_error_px;
        if (rng.Uniform() < opt.outlier_fraction) e = {rng.Uniform(-15, 15), rng.Uniform(-15, 15)};
        o.bearing_error_u_px = e.x();
        o.bearing_error_v_px = e.y();
      }
      rows.push_back(o);
    }
  }
  return rows;
}

}  // namespace daasim::surrogate::testing
