#include "daasim/pipeline/synthetic_sequence.h"

#include <algorithm>
#include <cmath>

#include "daasim/core/error.h"

namespace daasim::pipeline {

void SyntheticSequenceConfig::Validate() const {
  const std::string w = "SyntheticSequenceConfig.";
  DAASIM_REQUIRE(width >= kMinFrameSide_px && width <= 8192, w + "width", width,
                 "must be in [8, 8192]");
  DAASIM_REQUIRE(height >= kMinFrameSide_px && height <= 8192, w + "height", height,
                 "must be in [8, 8192]");
  DAASIM_REQUIRE(frames >= 1, w + "frames", frames, "must be >= 1");
  DAASIM_REQUIRE(noise_sigma_dn >= 0, w + "noise_sigma_dn", noise_sigma_dn, "must be >= 0");
  DAASIM_REQUIRE(target_sigma_px > 0, w + "target_sigma_px", target_sigma_px, "must be > 0");
}

SyntheticSequence::SyntheticSequence(const SyntheticSequenceConfig& config)
    : config_(config), rng_(config.seed) {
  config_.Validate();
}

PixelPos SyntheticSequence::TargetAt(int k) const {
  return {config_.start.u + config_.velocity_u_px * k, config_.start.v + config_.velocity_v_px * k};
}

std::string SyntheticSequence::CurrentName() const {
  return "synthetic frame " + ToText(next_ - 1);
}

bool SyntheticSequence::Next(Image8* frame) {
  if (next_ >= config_.frames) return false;
  const SyntheticSequenceConfig& c = config_;
  if (!frame->SameSize(c.width, c.height)) frame->Resize(c.width, c.height);
  const PixelPos t = TargetAt(next_);
  const double inv2s2 = 1.0 / (2.0 * c.target_sigma_px * c.target_sigma_px);
  const int reach = static_cast<int>(std::ceil(4 * c.target_sigma_px));
  for (int r = 0; r < c.height; ++r) {
    const double sky = c.background_dn + c.gradient_dn * (static_cast<double>(r) / c.height - 0.5);
    uint8_t* row = frame->row(r);
    const bool near_row = std::abs(r - t.v) <= reach;
    for (int col = 0; col < c.width; ++col) {
      double value = sky + c.noise_sigma_dn * rng_.Normal();
      if (near_row && std::abs(col - t.u) <= reach) {
        const double du = col - t.u, dv = r - t.v;
        value += c.target_peak_dn * std::exp(-(du * du + dv * dv) * inv2s2);
      }
      row[col] = static_cast<uint8_t>(std::clamp(std::lround(value), 0L, 255L));
    }
  }
  ++next_;
  return true;
}

}  // namespace daasim::pipeline
