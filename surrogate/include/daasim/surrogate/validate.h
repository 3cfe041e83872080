#pragma once
// Validating a SensorModel against held-out image-in-the-loop runs: does the model predict
// each run's first-detection range, and how well does it predict each frame?

#include <cstdint>
#include <span>
#include <vector>

#include "daasim/surrogate/sensor_model.h"

namespace daasim::surrogate {

// A run's first detection: the first frame k at which at least m of the frames
// k-n+1..k are declared; the detection is the earliest declared frame of that window
// (m = n: the first frame of the first m consecutive declarations).
struct DetectionRule {
  int m = 3;
  int n = 3;
  void Validate() const;  // 1 <= m <= n; throws daasim::Error "DetectionRule.m" / ".n"
};
// Index of the detection frame in `declared`, or -1 when the rule never fires.
int FirstDetectionIndex(std::span<const bool> declared, const DetectionRule& rule);

struct RunValidation {
  int64_t run_id = 0;
  int frames = 0;
  bool observed_detected = false;
  double observed_range_m = 0;  // 0 when not detected
  // The model's distribution of the first detection, from simulating the declaration
  // chain along the run's features. Quantiles are taken in frame order (a never-detected
  // simulation ranks after the last frame), then read as that frame's range; a quantile
  // that falls on "never" reads 0 with the matching *_detected false.
  double predicted_detection_probability = 0;
  bool predicted_median_detected = false;
  double predicted_median_range_m = 0;
  double predicted_p10_range_m = 0;  // the 10 % quantile in time: the earliest, longest range
  double predicted_p90_range_m = 0;
  // Mid-PIT of the observation in the predicted distribution (P(X < obs) + P(X = obs) / 2,
  // in frame order): uniform on [0, 1] when the model is right.
  double pit = 0;
  bool inside_10_90 = false;  // 0.1 <= pit <= 0.9
  // |median predicted - observed| / observed * 100, when both detected; else 0.
  double range_error_pct = 0;
};

struct ValidationReport {
  std::vector<RunValidation> runs;
  int runs_both_detected = 0;           // observed and predicted-median both detected
  int runs_detection_disagree = 0;      // one detected, the other not
  double mean_abs_range_error_pct = 0;  // over runs_both_detected
  double coverage_10_90 = 0;            // fraction of runs inside the predicted 10-90 % interval
  // One-step-ahead per-frame scores on in-view frames, conditioned on the observed
  // previous declaration: Brier score and log loss (nats, probabilities clamped to 1e-12).
  int64_t frames_scored = 0;
  double brier = 0;
  double log_loss = 0;
};

// Validates `model` on held-out rows (grouped as in FitSensorModel): per run,
// simulations_per_run >= 1 simulated chains with Rng streams derived from `seed`.
ValidationReport ValidateSensorModel(const SensorModel& model,
                                     std::span<const FrameObservation> held_out,
                                     int simulations_per_run, uint64_t seed,
                                     const DetectionRule& rule = {});

}  // namespace daasim::surrogate
