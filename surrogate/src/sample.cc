#include <cmath>

#include "daasim/core/error.h"
#include "daasim/surrogate/sensor_model.h"

namespace daasim::surrogate {

double DeclarationProbability(const SensorModel& m, const FrameFeatures& x, bool prev_declared) {
  if (!x.in_view) return 0.0;
  const DeclarationModel& d = m.declaration;
  double eta = d.intercept;
  for (const DeclarationTerm& t : d.terms) {
    eta += t.coefficient * FeatureValue(t.feature, x, prev_declared, d.min_size_px);
  }
  return 1.0 / (1.0 + std::exp(-eta));
}

bool SampleDeclaration(const SensorModel& m, const FrameFeatures& x, bool prev_declared, Rng& rng) {
  if (!x.in_view) return false;  // no draw: out-of-view frames leave the stream untouched
  return rng.Uniform() < DeclarationProbability(m, x, prev_declared);
}

namespace {

const BearingBin& BinOf(const BearingModel& b, double size_px) {
  size_t i = 0;
  while (i < b.size_bin_edges_px.size() && size_px >= b.size_bin_edges_px[i]) ++i;
  return i < b.bins.size() ? b.bins[i] : b.pooled;
}

}  // namespace

Eigen::Vector2d SampleBearingErrorPx(const SensorModel& m, const FrameFeatures& x, Rng& rng) {
  const BearingBin& b = BinOf(m.bearing, x.target_size_px);
  const double u = rng.Normal(b.bias_u_px, b.sigma_u_px);
  const double v = rng.Normal(b.bias_v_px, b.sigma_v_px);
  return {u, v};
}

bool SampleFalseDeclaration(const SensorModel& m, const FrameFeatures& x, Rng& rng) {
  const FalseDeclarationRate& r =
      x.below_horizon ? m.false_declaration.below_horizon : m.false_declaration.above_horizon;
  return rng.Uniform() < r.rate;
}

void SampleRun(const SensorModel& m, std::span<const FrameFeatures> frames, Rng& rng,
               std::span<SampledFrame> out) {
  DAASIM_CHECK(out.size() == frames.size());
  bool prev = false;
  for (size_t k = 0; k < frames.size(); ++k) {
    SampledFrame& f = out[k];
    f.declared = SampleDeclaration(m, frames[k], prev, rng);
    f.bearing_error_px =
        f.declared ? SampleBearingErrorPx(m, frames[k], rng) : Eigen::Vector2d::Zero();
    f.false_declaration = SampleFalseDeclaration(m, frames[k], rng);
    prev = f.declared;
  }
}

}  // namespace daasim::surrogate
