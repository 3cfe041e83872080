#include "daasim/surrogate/validate.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <string>

#include "daasim/core/error.h"
#include "daasim/surrogate/fit.h"
#include "observations.h"

namespace daasim::surrogate {

void DetectionRule::Validate() const {
  DAASIM_REQUIRE(m >= 1, "DetectionRule.m", m, "must be >= 1");
  DAASIM_REQUIRE(n >= m, "DetectionRule.n", n, "must be >= m (" + std::to_string(m) + ")");
}

int FirstDetectionIndex(std::span<const bool> declared, const DetectionRule& rule) {
  const int frames = static_cast<int>(declared.size());
  int count = 0;
  for (int k = 0; k < frames; ++k) {
    count += declared[k] ? 1 : 0;
    if (k >= rule.n) count -= declared[k - rule.n] ? 1 : 0;
    if (count >= rule.m) {
      for (int i = std::max(0, k - rule.n + 1);; ++i) {
        if (declared[i]) return i;
      }
    }
  }
  return -1;
}

namespace {

// Index into `sorted` (ascending) of the q-quantile, nearest rank.
size_t QuantileRank(size_t size, double q) {
  const double r = std::ceil(q * static_cast<double>(size)) - 1.0;
  return static_cast<size_t>(std::clamp(r, 0.0, static_cast<double>(size - 1)));
}

}  // namespace

ValidationReport ValidateSensorModel(const SensorModel& model,
                                     std::span<const FrameObservation> held_out,
                                     int simulations_per_run, uint64_t seed,
                                     const DetectionRule& rule) {
  rule.Validate();
  DAASIM_REQUIRE(simulations_per_run >= 1, "simulations_per_run", simulations_per_run,
                 "must be >= 1");
  const auto runs = GroupRuns(held_out);
  CheckObservations(held_out, runs);

  ValidationReport report;
  double error_sum = 0, brier_sum = 0, log_loss_sum = 0;
  int inside = 0;
  std::vector<double> p_cold, p_warm;  // P(declared) per frame after a miss / a declaration
  // bool arrays, not std::vector<bool>: FirstDetectionIndex takes a span.
  std::unique_ptr<bool[]> declared, sim;
  std::vector<int> detections;
  for (size_t r = 0; r < runs.size(); ++r) {
    const auto& rows = runs[r];
    const int frames = static_cast<int>(rows.size());
    RunValidation v;
    v.run_id = held_out[rows[0]].run_id;
    v.frames = frames;

    p_cold.assign(rows.size(), 0.0);
    p_warm.assign(rows.size(), 0.0);
    declared = std::make_unique<bool[]>(rows.size());
    sim = std::make_unique<bool[]>(rows.size());
    bool prev = false;
    for (size_t k = 0; k < rows.size(); ++k) {
      const FrameObservation& o = held_out[rows[k]];
      const FrameFeatures x = FeaturesOf(o);
      p_cold[k] = DeclarationProbability(model, x, false);
      p_warm[k] = DeclarationProbability(model, x, true);
      declared[k] = o.in_view && o.declared;
      if (o.in_view) {
        const double p = prev ? p_warm[k] : p_cold[k];
        const double y = declared[k] ? 1.0 : 0.0;
        brier_sum += (p - y) * (p - y);
        const double pc = std::clamp(p, 1e-12, 1.0 - 1e-12);
        log_loss_sum -= y * std::log(pc) + (1.0 - y) * std::log(1.0 - pc);
        ++report.frames_scored;
      }
      prev = declared[k];
    }
    const int observed = [&] {
      const int i = FirstDetectionIndex({declared.get(), rows.size()}, rule);
      return i < 0 ? frames : i;  // "never" ranks after the last frame
    }();
    v.observed_detected = observed < frames;
    v.observed_range_m = v.observed_detected ? held_out[rows[observed]].range_m : 0.0;

    Rng rng(Rng::DeriveSeed(seed, r));
    detections.clear();
    for (int s = 0; s < simulations_per_run; ++s) {
      bool last = false;
      for (size_t k = 0; k < rows.size(); ++k) {
        const double p = last ? p_warm[k] : p_cold[k];
        last = p > 0 && rng.Uniform() < p;
        sim[k] = last;
      }
      const int i = FirstDetectionIndex({sim.get(), rows.size()}, rule);
      detections.push_back(i < 0 ? frames : i);
    }
    std::sort(detections.begin(), detections.end());
    const size_t sims = detections.size();
    const auto range_at = [&](int i) { return i < frames ? held_out[rows[i]].range_m : 0.0; };
    const auto below = std::lower_bound(detections.begin(), detections.end(), observed);
    const auto upto = std::upper_bound(detections.begin(), detections.end(), observed);
    v.predicted_detection_probability =
        static_cast<double>(std::lower_bound(detections.begin(), detections.end(), frames) -
                            detections.begin()) /
        static_cast<double>(sims);
    const int median = detections[QuantileRank(sims, 0.5)];
    v.predicted_median_detected = median < frames;
    v.predicted_median_range_m = range_at(median);
    v.predicted_p10_range_m = range_at(detections[QuantileRank(sims, 0.1)]);
    v.predicted_p90_range_m = range_at(detections[QuantileRank(sims, 0.9)]);
    v.pit = (static_cast<double>(below - detections.begin()) +
             0.5 * static_cast<double>(upto - below)) /
            static_cast<double>(sims);
    v.inside_10_90 = v.pit >= 0.1 && v.pit <= 0.9;
    inside += v.inside_10_90 ? 1 : 0;
    if (v.observed_detected && v.predicted_median_detected) {
      v.range_error_pct =
          100.0 * std::abs(v.predicted_median_range_m - v.observed_range_m) / v.observed_range_m;
      error_sum += v.range_error_pct;
      ++report.runs_both_detected;
    } else if (v.observed_detected != v.predicted_median_detected) {
      ++report.runs_detection_disagree;
    }
    report.runs.push_back(v);
  }
  if (report.runs_both_detected > 0) {
    report.mean_abs_range_error_pct = error_sum / report.runs_both_detected;
  }
  if (!report.runs.empty()) {
    report.coverage_10_90 = static_cast<double>(inside) / static_cast<double>(report.runs.size());
  }
  if (report.frames_scored > 0) {
    report.brier = brier_sum / static_cast<double>(report.frames_scored);
    report.log_loss = log_loss_sum / static_cast<double>(report.frames_scored);
  }
  return report;
}

}  // namespace daasim::surrogate
