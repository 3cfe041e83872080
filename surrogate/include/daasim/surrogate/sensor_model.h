#pragma once
// The parametric sensor tier (issue 15 item 6): a per-frame model of one detector, fitted
// from daasim's own image-in-the-loop runs (fit.h) and sampled per frame instead of
// rendering. Declarations follow a logistic model with a Markov term (the previous frame's
// declaration), bearing errors a Gaussian per target-size bin, false declarations a
// per-frame rate by background. docs/surrogate.md explains the choices and the limits.

// gcc 12 flags AVX-512 intrinsics' internal "undefined" operands inside Eigen as
// maybe-uninitialized once inlined at -O3 (false positives located in the headers, so
// the state here is the one that counts for every file including this first).
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#pragma GCC diagnostic ignored "-Wuninitialized"
#include <Eigen/Core>
#pragma GCC diagnostic pop
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "daasim/core/rng.h"

namespace daasim::surrogate {

// One frame of one run, for one detector: the training row the pipeline writes.
struct FrameObservation {
  int64_t run_id = 0;
  double t_s = 0;
  double range_m = 0;
  double target_size_px = 0;  // projected span; may be < 1 (sub-pixel target)
  bool in_view = true;
  bool below_horizon = false;      // terrain behind the target
  double jitter_px = 0;            // the run's jitter / residual-motion RMS, px per frame
  double contrast = 0;             // target minus background grey level (or any scalar); may be 0
  bool declared = false;           // a declaration on the target this frame
  bool false_declaration = false;  // a declaration off the target this frame
  double bearing_error_u_px = 0;   // estimate minus truth, meaningful when declared
  double bearing_error_v_px = 0;
  bool operator==(const FrameObservation&) const = default;
};

// What the model conditions on in one frame (FrameObservation without the outcome).
struct FrameFeatures {
  double range_m = 0;
  double target_size_px = 0;
  bool in_view = true;
  bool below_horizon = false;
  double jitter_px = 0;
  double contrast = 0;
};
FrameFeatures FeaturesOf(const FrameObservation& o);

// Regressors of the declaration model. kPrevDeclared is the Markov term: the filters
// integrate over frames, so a declaration persists and this term carries the detector's
// latency and persistence.
enum class Feature {
  kLogRange,
  kLogSize,
  kJitter,
  kBelowHorizon,
  kContrast,
  kPrevDeclared,
  // log(size)^2: the paper's detector finds a 4-8 px target more readily than a smaller or
  // a larger one (CMO's structuring element removes what outgrows it), which a term
  // monotone in size cannot follow.
  kLogSizeSquared,
  // prev_declared * log(size): persistence that depends on the size (a large target's
  // declarations break up for the same reason).
  kPrevDeclaredLogSize,
};
// The default regressors (SensorModelConfig).
inline constexpr Feature kAllFeatures[] = {Feature::kLogRange, Feature::kLogSize,
                                           Feature::kJitter,   Feature::kBelowHorizon,
                                           Feature::kContrast, Feature::kPrevDeclared};
// Every regressor a model may name.
inline constexpr Feature kKnownFeatures[] = {
    Feature::kLogRange,       Feature::kLogSize,
    Feature::kJitter,         Feature::kBelowHorizon,
    Feature::kContrast,       Feature::kPrevDeclared,
    Feature::kLogSizeSquared, Feature::kPrevDeclaredLogSize};
// "log_range", "log_size", "jitter", "below_horizon", "contrast", "prev_declared",
// "log_size_sq", "prev_declared_log_size".
std::string_view FeatureName(Feature f);
// The inverse of FeatureName; throws daasim::Error naming `where` for an unknown name.
Feature ParseFeature(std::string_view name, const std::string& where);
// The regressor's value: log(range_m), log(max(size, min_size_px)), jitter_px, 0/1, ...
double FeatureValue(Feature f, const FrameFeatures& x, bool prev_declared, double min_size_px);

struct DeclarationTerm {
  Feature feature = Feature::kLogRange;
  double coefficient = 0;  // per unit of FeatureValue
  double standard_error = 0;
  // False where the feature was constant in the training rows (e.g. contrast all 0):
  // coefficient 0, not estimated.
  bool fitted = true;
  bool operator==(const DeclarationTerm&) const = default;
};

// P(declared_k | x_k, declared_{k-1}) = logistic(intercept + sum coefficient * value).
struct DeclarationModel {
  double intercept = 0;
  double intercept_standard_error = 0;
  std::vector<DeclarationTerm> terms;
  double min_size_px = 0.1;  // log(size) floor: sizes below it read as this
  bool operator==(const DeclarationModel&) const = default;
};

// Bearing error (estimate minus truth) of an on-target declaration, px.
struct BearingBin {
  int64_t n = 0;                          // on-target declarations in this bin
  double bias_u_px = 0, bias_v_px = 0;    // medians
  double sigma_u_px = 0, sigma_v_px = 0;  // 1.4826 * MAD
  bool pooled = false;  // fewer than the config's min_bin_count: the pooled figures
  bool operator==(const BearingBin&) const = default;
};
struct BearingModel {
  // Bins by target size: [0, e0), [e0, e1), ..., [e_last, inf); bins.size() = edges + 1.
  std::vector<double> size_bin_edges_px;
  std::vector<BearingBin> bins;
  BearingBin pooled;  // all on-target declarations together
  bool operator==(const BearingModel&) const = default;
};

struct FalseDeclarationRate {
  int64_t frames = 0;
  int64_t declarations = 0;  // frames with a declaration off the target
  double rate = 0;           // declarations / frames (0 when no frames)
  bool operator==(const FalseDeclarationRate&) const = default;
};
struct FalseDeclarationModel {
  FalseDeclarationRate above_horizon, below_horizon;  // sky behind / terrain behind
  bool operator==(const FalseDeclarationModel&) const = default;
};

struct CalibrationBin {  // one decile of the fitted frames by predicted probability
  int64_t n = 0;
  double mean_predicted = 0;
  double observed_rate = 0;
  bool operator==(const CalibrationBin&) const = default;
};
struct FitDiagnostics {
  int64_t n = 0;                   // in-view frames the declaration model was fitted on
  int64_t n_declared = 0;          // of which declared
  double log_likelihood = 0;       // unpenalised, at the estimate
  double null_log_likelihood = 0;  // intercept-only model (the base rate)
  int iterations = 0;
  bool converged = false;
  std::vector<CalibrationBin> calibration;  // up to 10 bins, low to high prediction
  bool operator==(const FitDiagnostics&) const = default;
};

struct SensorModel {
  static constexpr int kVersion = 1;
  int version = kVersion;
  DeclarationModel declaration;
  BearingModel bearing;
  FalseDeclarationModel false_declaration;
  FitDiagnostics diagnostics;
  bool operator==(const SensorModel&) const = default;
};

// JSON text with "format": "daasim.surrogate.sensor_model" and "version". Doubles are
// written to round-trip exactly, so ParseSensorModel(SensorModelToJson(m)) == m.
std::string SensorModelToJson(const SensorModel& m);
// Bad text -> daasim::Error whose where names the key ("sensor_model.bearing.bins[2].n")
// and whose value is the offending value; `where` prefixes it (a file name, may be empty).
SensorModel ParseSensorModel(std::string_view json, const std::string& where = "");

// P(declared | x, prev_declared): 0 out of view.
double DeclarationProbability(const SensorModel& m, const FrameFeatures& x, bool prev_declared);
bool SampleDeclaration(const SensorModel& m, const FrameFeatures& x, bool prev_declared, Rng& rng);
// Bearing error (u, v) px of an on-target declaration at this target size.
Eigen::Vector2d SampleBearingErrorPx(const SensorModel& m, const FrameFeatures& x, Rng& rng);
// A declaration off the target this frame, at the rate of x's background.
bool SampleFalseDeclaration(const SensorModel& m, const FrameFeatures& x, Rng& rng);

// One frame of a sampled run.
struct SampledFrame {
  bool declared = false;
  Eigen::Vector2d bearing_error_px = Eigen::Vector2d::Zero();  // zero when not declared
  bool false_declaration = false;
};
// Samples one run: the declaration chain along `frames` (starting from "not declared"),
// the bearing error of each declaration and the false declarations. out.size() must equal
// frames.size().
void SampleRun(const SensorModel& m, std::span<const FrameFeatures> frames, Rng& rng,
               std::span<SampledFrame> out);

}  // namespace daasim::surrogate
