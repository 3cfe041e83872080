#include "daasim/daa/risk_ratio.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <numeric>

#include "daasim/core/error.h"
#include "daasim/core/rng.h"

namespace daasim::daa {
namespace {

constexpr const char* kWhere = "SummarizeRiskRatio";

std::string PairWhere(const char* where, size_t i) {
  return std::string(where) + ".pairs[" + std::to_string(i) + "]";
}

// Checks weights and that every outcome names the same volumes; returns the names.
std::vector<std::string> CheckPairs(std::span<const PairedOutcome> pairs, const char* where) {
  DAASIM_REQUIRE(!pairs.empty(), where, 0, "needs at least one encounter");
  std::vector<std::string> names;
  for (const EventOutcome& e : pairs[0].equipped.loss_of_well_clear) names.push_back(e.name);
  for (size_t i = 0; i < pairs.size(); ++i) {
    const PairedOutcome& p = pairs[i];
    DAASIM_REQUIRE(std::isfinite(p.weight) && p.weight > 0, PairWhere(where, i) + ".weight",
                   p.weight, "must be finite and > 0");
    for (const EncounterOutcome* o : {&p.equipped, &p.unequipped}) {
      bool same = o->loss_of_well_clear.size() == names.size();
      for (size_t v = 0; same && v < names.size(); ++v) {
        same = o->loss_of_well_clear[v].name == names[v];
      }
      DAASIM_REQUIRE(same, PairWhere(where, i), o->loss_of_well_clear.size(),
                     "names other well-clear volumes than pairs[0] (same volumes, same order)");
    }
  }
  return names;
}

// The sums a resample needs, one slot each: 0 equipped NMAC, 1 unequipped NMAC,
// 2 induced, 3 unresolved, then per volume v: 4 + 2v equipped LoWC, 5 + 2v unequipped.
constexpr int kEqNmac = 0, kUneqNmac = 1, kInduced = 2, kUnresolved = 3, kFirstVolume = 4;

uint64_t Flags(const PairedOutcome& p) {
  uint64_t f = 0;
  const bool eq = p.equipped.Nmac(), uneq = p.unequipped.Nmac();
  if (eq) f |= uint64_t{1} << kEqNmac;
  if (uneq) f |= uint64_t{1} << kUneqNmac;
  if (eq && !uneq) f |= uint64_t{1} << kInduced;
  if (eq && uneq) f |= uint64_t{1} << kUnresolved;
  for (size_t v = 0; v < p.equipped.loss_of_well_clear.size(); ++v) {
    if (p.equipped.loss_of_well_clear[v].occurred()) f |= uint64_t{1} << (kFirstVolume + 2 * v);
    if (p.unequipped.loss_of_well_clear[v].occurred()) {
      f |= uint64_t{1} << (kFirstVolume + 2 * v + 1);
    }
  }
  return f;
}

// Linear interpolation between order statistics of sorted values.
double Percentile(const std::vector<double>& sorted, double p) {
  const double x = p * static_cast<double>(sorted.size() - 1);
  const size_t i = static_cast<size_t>(std::floor(x));
  if (i + 1 >= sorted.size()) return sorted.back();
  return sorted[i] + (x - static_cast<double>(i)) * (sorted[i + 1] - sorted[i]);
}

}  // namespace

void BootstrapConfig::Validate(std::string_view where) const {
  const std::string w(where);
  DAASIM_REQUIRE(resamples >= 100, w + ".resamples", resamples,
                 "must be >= 100 (a percentile interval needs its tails)");
  DAASIM_REQUIRE(std::isfinite(confidence) && confidence > 0 && confidence < 1, w + ".confidence",
                 confidence, "must be in (0, 1)");
}

RiskRatioSummary SummarizeRiskRatio(std::span<const PairedOutcome> pairs,
                                    const BootstrapConfig& bootstrap) {
  bootstrap.Validate(std::string(kWhere) + ".bootstrap");
  const std::vector<std::string> names = CheckPairs(pairs, kWhere);
  DAASIM_REQUIRE(names.size() <= 30, kWhere, names.size(), "handles at most 30 well-clear volumes");
  const int slots = kFirstVolume + 2 * static_cast<int>(names.size());
  const size_t n = pairs.size();

  RiskRatioSummary s;
  s.encounters = static_cast<int>(n);
  s.resamples = bootstrap.resamples;
  s.confidence = bootstrap.confidence;
  s.volume_names = names;
  std::vector<uint64_t> flags(n);
  std::vector<double> w(n), sums(slots, 0.0);
  std::vector<int> counts(slots, 0);
  double sum_w2 = 0;
  for (size_t i = 0; i < n; ++i) {
    flags[i] = Flags(pairs[i]);
    w[i] = pairs[i].weight;
    s.total_weight += w[i];
    sum_w2 += w[i] * w[i];
    for (uint64_t f = flags[i]; f; f &= f - 1) {
      const int k = std::countr_zero(f);
      sums[k] += w[i];
      ++counts[k];
    }
  }
  s.effective_sample_size = s.total_weight * s.total_weight / sum_w2;

  // The ratios as (numerator slot, denominator slot).
  struct Ratio {
    int num, den;
    RatioEstimate* out;
    std::vector<double> resampled;
  };
  s.loss_of_well_clear.resize(names.size());
  std::vector<Ratio> ratios = {{kEqNmac, kUneqNmac, &s.nmac, {}},
                               {kInduced, kUneqNmac, &s.induced_risk_ratio, {}},
                               {kUnresolved, kUneqNmac, &s.unresolved_risk_ratio, {}}};
  for (size_t v = 0; v < names.size(); ++v) {
    const int num = kFirstVolume + 2 * static_cast<int>(v);
    ratios.push_back({num, num + 1, &s.loss_of_well_clear[v], {}});
  }
  for (Ratio& r : ratios) {
    r.out->numerator_weight = sums[r.num];
    r.out->denominator_weight = sums[r.den];
    r.out->numerator_count = counts[r.num];
    r.out->denominator_count = counts[r.den];
    if (sums[r.den] > 0) r.out->value = sums[r.num] / sums[r.den];
    r.resampled.reserve(bootstrap.resamples);
  }
  s.induced_nmac_count = counts[kInduced];
  s.induced_nmac_weight = sums[kInduced];
  if (sums[kEqNmac] > 0) s.induced_share = sums[kInduced] / sums[kEqNmac];

  // Paired bootstrap: draw n encounters with replacement, each with both its outcomes and
  // its weight. Only encounters with some event (m of n) add to a sum, so the draws are
  // made among those alone: the number of draws between two that hit one is geometric
  // with p = m / n, and each hit is uniform among the m. Same distribution as n uniform
  // draws, at O(m) instead of O(n) per resample.
  std::vector<size_t> eventful;
  for (size_t i = 0; i < n; ++i) {
    if (flags[i]) eventful.push_back(i);
  }
  const double p_hit = static_cast<double>(eventful.size()) / static_cast<double>(n);
  const double log_miss = std::log1p(-p_hit);  // -inf when every encounter has an event
  const int last = static_cast<int>(eventful.size()) - 1;
  Rng rng(bootstrap.seed);
  std::vector<double> rs(slots);
  for (int b = 0; b < bootstrap.resamples; ++b) {
    std::fill(rs.begin(), rs.end(), 0.0);
    if (!eventful.empty()) {
      double drawn = 0;  // draws made so far, out of n
      while (true) {
        if (p_hit < 1) drawn += std::floor(std::log(1 - rng.Uniform()) / log_miss);  // misses
        if (drawn >= static_cast<double>(n)) break;
        drawn += 1;
        const size_t i = eventful[static_cast<size_t>(rng.UniformInt(0, last))];
        for (uint64_t f = flags[i]; f; f &= f - 1) rs[std::countr_zero(f)] += w[i];
      }
    }
    for (Ratio& r : ratios) {
      if (rs[r.den] > 0) {
        r.resampled.push_back(rs[r.num] / rs[r.den]);
      } else {
        ++r.out->undefined_resamples;
      }
    }
  }
  const double tail = (1 - bootstrap.confidence) / 2;
  for (Ratio& r : ratios) {
    if (!r.out->value || r.resampled.empty() ||
        r.out->undefined_resamples > tail * bootstrap.resamples) {
      continue;
    }
    std::sort(r.resampled.begin(), r.resampled.end());
    r.out->ci =
        ConfidenceInterval{Percentile(r.resampled, tail), Percentile(r.resampled, 1 - tail)};
  }
  return s;
}

std::vector<LeadTimeSummary> SummarizeLeadTimes(std::span<const PairedOutcome> pairs,
                                                std::span<const double> probabilities) {
  constexpr const char* kLeadWhere = "SummarizeLeadTimes";
  const std::vector<std::string> volumes = CheckPairs(pairs, kLeadWhere);
  for (double p : probabilities) {
    DAASIM_REQUIRE(std::isfinite(p) && p >= 0 && p <= 1, std::string(kLeadWhere) + ".probabilities",
                   p, "must be in [0, 1]");
  }
  std::vector<std::string> levels;
  for (const PairedOutcome& p : pairs) {
    for (const std::string& l : p.unequipped.alert_levels) {
      if (std::find(levels.begin(), levels.end(), l) == levels.end()) levels.push_back(l);
    }
  }
  // Event e of an outcome: -1 the NMAC, else volume e.
  auto event = [](const EncounterOutcome& o, int e) -> const EventOutcome& {
    return e < 0 ? o.nmac : o.loss_of_well_clear[static_cast<size_t>(e)];
  };
  std::vector<LeadTimeSummary> out;
  for (const std::string& level : levels) {
    for (int e = -1; e < static_cast<int>(volumes.size()); ++e) {
      LeadTimeSummary t;
      t.level = level;
      t.event = e < 0 ? std::string("nmac") : volumes[static_cast<size_t>(e)];
      t.probabilities.assign(probabilities.begin(), probabilities.end());
      std::vector<std::pair<double, double>> leads;  // (lead, weight)
      for (const PairedOutcome& p : pairs) {
        const EventOutcome& ev = event(p.unequipped, e);
        if (!ev.occurred()) continue;
        const std::optional<size_t> a = p.unequipped.AlertIndex(level);
        if (!a) {
          ++t.missed;
          continue;
        }
        leads.emplace_back(*ev.alert_lead_s.at(*a), p.weight);
        t.weight += p.weight;
      }
      t.count = static_cast<int>(leads.size());
      if (!leads.empty()) {
        std::sort(leads.begin(), leads.end());
        for (double q : probabilities) {
          // The smallest lead whose cumulative weight reaches q of the total.
          double cum = 0;
          double value = leads.back().first;
          for (const auto& [lead, weight] : leads) {
            cum += weight;
            if (cum >= q * t.weight * (1 - 1e-12)) {
              value = lead;
              break;
            }
          }
          t.lead_s.push_back(value);
        }
      }
      out.push_back(std::move(t));
    }
  }
  return out;
}

}  // namespace daasim::daa
