#pragma once
// Fitting a SensorModel from image-in-the-loop training rows (FrameObservation).

#include <span>
#include <vector>

#include "daasim/surrogate/sensor_model.h"

namespace daasim::surrogate {

struct SensorModelConfig {
  // Regressors of the declaration model, each at most once; an intercept is always there.
  std::vector<Feature> features{std::begin(kAllFeatures), std::end(kAllFeatures)};
  // L2 penalty 0.5 * l2 * |beta|^2 on the slopes of the standardised regressors (so its
  // strength does not depend on units), and l2_intercept on the intercept. Both > 0 keep
  // the Newton iteration finite on degenerate data (all declared, none, separable).
  double l2 = 1.0;
  double l2_intercept = 1e-3;
  int max_iterations = 100;
  double tolerance = 1e-9;   // converged when the largest Newton step is below it
  double min_size_px = 0.1;  // log(size) floor
  // Bearing-noise bins by target size: [0, e0), [e0, e1), ..., [e_last, inf).
  std::vector<double> size_bin_edges_px{2.0, 5.0, 15.0};
  int min_bin_count = 30;  // a bin with fewer on-target declarations takes the pooled figures

  // Throws daasim::Error naming "SensorModelConfig.<field>".
  void Validate() const;
};

// Fits all three parts. Rows are grouped by run_id and ordered by t_s inside each run
// (any input order); the first frame of a run has prev_declared = false. Only in-view rows
// train the declaration model and the bearing noise (on-target declarations); all rows
// train the false-declaration rate. Bad rows (non-finite or non-positive range in view,
// negative size or jitter, duplicate time in a run, no in-view row at all) throw
// daasim::Error naming "observations[i].<field>".
SensorModel FitSensorModel(std::span<const FrameObservation> observations,
                           const SensorModelConfig& config);

// The rows of each run in time order (indices into `observations`), runs by first
// appearance. Shared by the fit and the validation.
std::vector<std::vector<size_t>> GroupRuns(std::span<const FrameObservation> observations);

}  // namespace daasim::surrogate
