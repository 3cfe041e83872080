#pragma once
// Paired study statistics over encounters flown equipped and unequipped: the weighted
// risk ratio P(NMAC | equipped) / P(NMAC | unequipped), the loss-of-well-clear ratio per
// volume, induced NMACs, percentile-bootstrap confidence intervals (paired resampling of
// encounters), and the alert lead-time distribution. Undefined figures (no unequipped
// event) are nullopt, never NaN. docs/daa_metrics.md.

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "daasim/daa/outcome.h"

namespace daasim::daa {

// One encounter flown both ways with the same seeds. weight: the encounter's importance
// weight (finite, > 0). Compute `unequipped` with the equipped run's alerts, so its lead
// times say how long before the unmitigated event the alerts came.
struct PairedOutcome {
  double weight = 1;
  EncounterOutcome equipped, unequipped;
};

struct BootstrapConfig {
  int resamples = 2000;
  uint64_t seed = 1;
  double confidence = 0.95;

  void Validate(std::string_view where = "BootstrapConfig") const;
};

struct ConfidenceInterval {
  double low = 0, high = 0;
};

// numerator / denominator over encounters, weighted.
struct RatioEstimate {
  double numerator_weight = 0, denominator_weight = 0;  // sum of w over the events
  int numerator_count = 0, denominator_count = 0;       // encounters with the event
  std::optional<double> value;                          // nullopt when denominator_weight is 0
  // Percentile bootstrap; nullopt when value is, or when more than (1 - confidence) / 2
  // of the resamples had no denominator event (the interval's tail would be unknown).
  std::optional<ConfidenceInterval> ci;
  int undefined_resamples = 0;  // resamples without a denominator event (left out)
};

struct RiskRatioSummary {
  int encounters = 0;
  double total_weight = 0;
  double effective_sample_size = 0;  // (sum w)^2 / sum w^2
  int resamples = 0;
  double confidence = 0;
  // Equipped NMAC weight over unequipped NMAC weight.
  RatioEstimate nmac;
  // Per volume (the outcomes' order): equipped LoWC over unequipped LoWC.
  std::vector<std::string> volume_names;
  std::vector<RatioEstimate> loss_of_well_clear;
  // Induced: equipped NMAC where the unequipped run had none. The risk ratio splits into
  // induced_risk_ratio + unresolved_risk_ratio (equipped NMAC where the unequipped run had
  // one too), both over the unequipped NMAC weight.
  int induced_nmac_count = 0;
  double induced_nmac_weight = 0;
  std::optional<double> induced_share;  // induced / equipped NMAC weight; nullopt: none
  RatioEstimate induced_risk_ratio, unresolved_risk_ratio;
};

// pairs: at least one; every outcome with the same volume names in the same order.
// Else daasim::Error. The same pairs and seed give the same intervals.
RiskRatioSummary SummarizeRiskRatio(std::span<const PairedOutcome> pairs,
                                    const BootstrapConfig& bootstrap);

// The distribution of one alert level's lead time before one event (the unequipped
// outcome's, see PairedOutcome), weighted: quantile p is the smallest lead whose
// cumulative weight reaches p of the total (with equal weights, the lower empirical
// quantile).
struct LeadTimeSummary {
  std::string level, event;  // event: "nmac" or a volume's name
  int count = 0;             // encounters with the event and an alert of this level
  int missed = 0;            // encounters with the event and no alert of this level
  double weight = 0;         // sum of w over the `count` encounters
  std::vector<double> probabilities;
  std::vector<double> lead_s;  // one per probability; empty when count is 0
};

inline constexpr double kDefaultLeadQuantiles[] = {0.05, 0.25, 0.5, 0.75, 0.95};

// One summary per (level, event): levels in order of first appearance across the pairs,
// events "nmac" then the volumes. probabilities in [0, 1] (else daasim::Error).
std::vector<LeadTimeSummary> SummarizeLeadTimes(
    std::span<const PairedOutcome> pairs,
    std::span<const double> probabilities = std::span<const double>(kDefaultLeadQuantiles));

}  // namespace daasim::daa
