#pragma once
// The HMM measurement model (Lai, Mejias & Ford 2011, eq. 7): a 256-bin table of the
// likelihood ratio B(y) = P(y | target at this pixel) / P(y | no target), indexed by the
// CMO value y. Built from a stated closed-form model (Default), trained from CMO frames
// plus target masks (LikelihoodTrainer), or loaded from a small CSV file
// (`cmo_value,ratio`, 256 rows). Every ratio is finite and > 0. See docs/detector_hmm.md.

#include <array>
#include <cstdint>
#include <iosfwd>
#include <string>
#include <vector>

#include "daasim/core/image.h"

namespace daasim::detector {

// The parameters of the closed-form model that LikelihoodTable::FromModel discretises:
//   P(y | no target) = (1 - background_clutter) * Gamma(shape, scale)   (CMO of sensor noise)
//                      + background_clutter * Uniform{0..255}          (rare clutter tail)
//   P(y | target)    = (1 - target_miss) * Ramp(y; target_onset_dn, target_ramp_dn)
//                      + target_miss * P(y | no target)                 (target lost in noise)
// Ramp is the logistic 1 / (1 + exp(-(y - onset) / ramp)) normalised over 0..255: target
// CMO values spread evenly above the onset. Defaults: white Gaussian sensor noise of
// sigma = 2 DN gives CMO values with mean 2.3 and variance 1.8 (measured), i.e. Gamma with
// shape 3 and scale 0.8 DN; the onset is 3 sigma of the sensor noise.
struct LikelihoodModel {
  double background_shape = 3.0;     // Gamma shape k, > 0
  double background_scale_dn = 0.8;  // Gamma scale theta in CMO grey levels, > 0
  double background_clutter = 1e-3;  // uniform tail weight, in (0, 1)
  double target_onset_dn = 6.0;      // centre of the logistic ramp, in [0, 255]
  double target_ramp_dn = 1.5;       // ramp width, > 0
  double target_miss = 0.05;         // weight of background-like target values, in [0, 1)
  void Validate() const;
};

class LikelihoodTable {
 public:
  static constexpr int kBins = 256;

  // All ratios 1: the measurement carries no information.
  LikelihoodTable();
  // Throws daasim::Error unless every ratio is finite and > 0.
  explicit LikelihoodTable(const std::array<double, kBins>& ratios);

  // The documented default: FromModel(LikelihoodModel{}).
  static LikelihoodTable Default();
  static LikelihoodTable FromModel(const LikelihoodModel& model);

  // CSV: a header line `cmo_value,ratio`, then exactly one row `y,ratio` per y in 0..255
  // (any order). Blank lines and lines starting with '#' are skipped. Load throws one
  // daasim::Error naming `file:line` and the bad value (missing or repeated bin, bin out of
  // range, non-numeric, NaN/Inf, ratio <= 0, wrong header or column count).
  static LikelihoodTable Load(const std::string& path);
  static LikelihoodTable Load(std::istream& in, const std::string& name);
  void Save(const std::string& path) const;
  void Save(std::ostream& out) const;

  double ratio(int cmo_value) const { return ratios_[static_cast<size_t>(cmo_value)]; }
  const std::array<double, kBins>& ratios() const { return ratios_; }

  friend bool operator==(const LikelihoodTable&, const LikelihoodTable&) = default;

 private:
  std::array<double, kBins> ratios_;
};

struct LikelihoodTrainingConfig {
  // Add-alpha (Laplace) pseudo-count per bin before smoothing, > 0: every bin > 0.
  double laplace_alpha = 1.0;
  // Half-width of the triangular kernel (weights 1..r+1..1) that smooths each histogram
  // over neighbouring CMO values, 0..16; truncated and renormalised at 0 and 255.
  int smoothing_radius = 2;
  void Validate() const;
};

// Accumulates the two histograms of the paper: CMO values at target pixels and at
// non-target pixels. Masks: nonzero = target pixel.
class LikelihoodTrainer {
 public:
  explicit LikelihoodTrainer(const LikelihoodTrainingConfig& config = {});

  // Throws daasim::Error if `cmo` and `target_mask` differ in size.
  void Add(const Image8& cmo, const Image8& target_mask);
  // Adds one sample directly (for models and tests).
  void AddSample(uint8_t cmo_value, bool is_target);

  const std::array<double, LikelihoodTable::kBins>& target_counts() const { return target_; }
  const std::array<double, LikelihoodTable::kBins>& background_counts() const {
    return background_;
  }

  // The smoothed probability estimates (each sums to 1) and their ratio.
  std::array<double, LikelihoodTable::kBins> TargetProbabilities() const;
  std::array<double, LikelihoodTable::kBins> BackgroundProbabilities() const;
  LikelihoodTable Build() const;

 private:
  std::array<double, LikelihoodTable::kBins> Smoothed(
      const std::array<double, LikelihoodTable::kBins>& counts) const;

  LikelihoodTrainingConfig config_;
  std::array<double, LikelihoodTable::kBins> target_{}, background_{};
};

// One-call training over matching lists of CMO frames and target masks.
LikelihoodTable TrainLikelihood(const std::vector<Image8>& cmo_frames,
                                const std::vector<Image8>& target_masks,
                                const LikelihoodTrainingConfig& config = {});

}  // namespace daasim::detector
