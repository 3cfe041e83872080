#pragma once
// The built-in test sequence for `daasim detect --synthetic`: a dim Gaussian point
// moving at constant velocity over a smooth sky gradient, with Gaussian sensor noise.
// It needs no input, so the detector can be tried (and tested) anywhere.

#include <cstdint>
#include <memory>

#include "daasim/core/image.h"
#include "daasim/core/rng.h"
#include "daasim/pipeline/frame_source.h"

namespace daasim::pipeline {

struct SyntheticSequenceConfig {
  int width = 640;
  int height = 480;
  int frames = 150;
  double background_dn = 110;    // sky level at mid-height
  double gradient_dn = 40;       // top-to-bottom brightening of the sky
  double noise_sigma_dn = 2.0;   // additive Gaussian sensor noise
  double target_peak_dn = 12;    // peak of the target blob above the sky (dark if < 0)
  double target_sigma_px = 0.8;  // blob radius (optics PSF)
  PixelPos start{200.0, 300.0};  // target centre at frame 0
  double velocity_u_px = 0.7;    // px per frame
  double velocity_v_px = -0.4;
  uint64_t seed = 1;
  void Validate() const;
};

class SyntheticSequence : public FrameSource {
 public:
  explicit SyntheticSequence(const SyntheticSequenceConfig& config);
  bool Next(Image8* frame) override;
  int FrameCount() const override { return config_.frames; }
  std::string CurrentName() const override;
  // True target centre of frame k (0-based).
  PixelPos TargetAt(int k) const;
  const SyntheticSequenceConfig& config() const { return config_; }

 private:
  SyntheticSequenceConfig config_;
  Rng rng_;
  int next_ = 0;
};

}  // namespace daasim::pipeline
