#include "daasim/airspace/correlated.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "daasim/core/error.h"
#include "daasim/core/units.h"

namespace daasim::airspace {
namespace {

// The model's units (docs/airspace.md) to SI.
constexpr double kKnot_mps = 1852.0 / 3600.0;
constexpr double kNauticalMile_m = 1852.0;
constexpr double kFootPerMinute_mps = kFoot_m / 60.0;
// Altitude layers of L (the file gives '*'): the correlated model's definition, ft AGL;
// the top layer is closed at 50000 ft.
constexpr double kLayerEdgesFt[] = {1000, 3000, 10000, 18000, 29000, 50000};

std::string Field(std::string_view where, std::string_view name) {
  return std::string(where) + "." + std::string(name);
}

void CheckProposal(const NodeProposal& p, int bins, std::string_view where) {
  if (p.bin_factors.empty()) return;
  DAASIM_REQUIRE(static_cast<int>(p.bin_factors.size()) == bins, Field(where, "bin_factors"),
                 p.bin_factors.size(),
                 "needs one factor per bin of the node (" + std::to_string(bins) + ")");
  for (double f : p.bin_factors) {
    DAASIM_REQUIRE(std::isfinite(f) && f > 0, Field(where, "bin_factors"), f,
                   "factors must be finite and > 0 (else p/q is undefined where q = 0)");
  }
}

}  // namespace

const std::vector<std::string_view>& CorrelatedSampler::Labels() {
  static const std::vector<std::string_view> labels = {
      "A",   "L",         "\\chi",     "\\beta",    "C_1",       "C_2",           "v_1",
      "v_2", "\\dot v_1", "\\dot v_2", "\\dot h_1", "\\dot h_2", "\\dot \\psi_1", "\\dot \\psi_2",
      "hmd", "vmd"};
  return labels;
}

void CorrelatedSamplerOptions::Validate(const BayesNetModel& model, std::string_view where) const {
  DAASIM_REQUIRE(num_steps >= 1 && num_steps <= 100000, Field(where, "num_steps"), num_steps,
                 "must be in [1, 100000]");
  DAASIM_REQUIRE(cpa_step >= 0 && cpa_step < num_steps, Field(where, "cpa_step"), cpa_step,
                 "must be in [0, num_steps)");
  DAASIM_REQUIRE(std::isfinite(dirichlet_alpha) && dirichlet_alpha >= 0,
                 Field(where, "dirichlet_alpha"), dirichlet_alpha, "must be finite and >= 0");
  CheckProposal(hmd, model.initial.sizes[model.initial.Find("hmd")], Field(where, "hmd"));
  CheckProposal(vmd, model.initial.sizes[model.initial.Find("vmd")], Field(where, "vmd"));
}

CorrelatedSampler::CorrelatedSampler(BayesNetModel model, const CorrelatedSamplerOptions& options)
    : model_(std::move(model)), options_(options) {
  const BayesNet& init = model_.initial;
  std::vector<int> at;
  for (std::string_view label : Labels()) {
    const int i = init.Find(label);
    DAASIM_REQUIRE(i >= 0, "CorrelatedSampler", label,
                   "the model lacks this correlated-model variable (expected cor_v1's labels)");
    at.push_back(i);
  }
  idx_ = {at[0],           at[1],          at[2],          at[3],          at[14],
          at[15],          {at[4], at[5]}, {at[6], at[7]}, {at[8], at[9]}, {at[10], at[11]},
          {at[12], at[13]}};
  DAASIM_REQUIRE(init.sizes[idx_.a] == 4, "CorrelatedSampler", init.sizes[idx_.a],
                 "A must have 4 bins");
  DAASIM_REQUIRE(init.sizes[idx_.l] == 5, "CorrelatedSampler", init.sizes[idx_.l],
                 "L must have 5 bins");
  DAASIM_REQUIRE(init.sizes[idx_.chi] == 2, "CorrelatedSampler", init.sizes[idx_.chi],
                 "chi must have 2 bins");
  for (int i : {idx_.beta, idx_.hmd, idx_.vmd, idx_.v[0], idx_.v[1], idx_.vdot[0], idx_.vdot[1],
                idx_.hdot[0], idx_.hdot[1], idx_.psidot[0], idx_.psidot[1]}) {
    DAASIM_REQUIRE(!model_.boundaries[i].empty(), "CorrelatedSampler", init.labels[i],
                   "needs bin edges (not '*')");
  }
  DAASIM_REQUIRE(
      model_.boundaries[idx_.hmd].front() >= 0 && model_.boundaries[idx_.vmd].front() >= 0 &&
          model_.boundaries[idx_.v[0]].front() >= 0 && model_.boundaries[idx_.v[1]].front() >= 0,
      "CorrelatedSampler", "", "hmd, vmd and speeds must have bin edges >= 0");
  DAASIM_REQUIRE(model_.has_transition(), "CorrelatedSampler", "",
                 "the correlated model needs its transition network");
  options_.Validate(model_);
}

int CorrelatedSampler::Draw(const BayesNet& net, int var, const std::vector<int>& bins,
                            const NodeProposal* proposal, double* weight, Rng& rng) const {
  thread_local std::vector<double> p, q;
  net.Probabilities(var, net.ParentConfig(var, bins), options_.dirichlet_alpha, &p);
  const std::vector<double>* draw_from = &p;
  if (proposal && !proposal->bin_factors.empty()) {
    q.resize(p.size());
    double z = 0;
    for (size_t k = 0; k < p.size(); ++k) z += q[k] = p[k] * proposal->bin_factors[k];
    for (double& v : q) v /= z;
    draw_from = &q;
  }
  // Inverse CDF on one uniform: the bin where the running sum first exceeds u.
  const double u = rng.Uniform();
  double sum = 0;
  int bin = static_cast<int>(draw_from->size()) - 1;
  for (size_t k = 0; k < draw_from->size(); ++k) {
    sum += (*draw_from)[k];
    if (u < sum && (*draw_from)[k] > 0) {
      bin = static_cast<int>(k);
      break;
    }
  }
  while ((*draw_from)[bin] == 0 && bin > 0) --bin;  // rounding at the top: last non-empty bin
  if (draw_from != &p) *weight *= p[bin] / q[bin];
  return bin;
}

CorrelatedEncounter CorrelatedSampler::Sample(Rng& rng) const {
  const BayesNet& init = model_.initial;
  const BayesNet& tran = model_.transition;
  const int n = init.size();
  const int steps = options_.num_steps;
  CorrelatedEncounter e;
  e.cpa_step = options_.cpa_step;

  // Initial network, ancestral sampling in topological order.
  std::vector<int> bins(n, 0);
  for (int var : init.order) {
    const NodeProposal* proposal = var == idx_.hmd   ? &options_.hmd
                                   : var == idx_.vmd ? &options_.vmd
                                                     : nullptr;
    bins[var] = Draw(init, var, bins, proposal, &e.weight, rng);
  }
  e.initial_bins = bins;
  std::vector<double> value(n);
  for (int var = 0; var < n; ++var) value[var] = model_.Dediscretize(var, bins[var], rng);

  // Dynamic variables, one step at a time: x(t+1) from the transition network, then
  // x(t) := x(t+1). A value whose bin changed is drawn anew in the new bin; one whose bin
  // stayed is redrawn in it with the variable's resample rate, else held.
  std::vector<std::vector<double>> series(n);
  for (int var = 0; var < n; ++var) series[var].assign(steps, value[var]);
  std::vector<int> x(tran.size(), 0);
  for (int k = 1; k < steps; ++k) {
    std::copy(bins.begin(), bins.end(), x.begin());
    for (int var : tran.order) {
      if (var >= n) x[var] = Draw(tran, var, x, nullptr, nullptr, rng);
    }
    for (const auto& [now, next] : model_.temporal_map) {
      const int old_bin = bins[now];
      bins[now] = x[next];
      if (bins[now] != old_bin || rng.Uniform() < model_.resample_rates[now]) {
        value[now] = model_.Dediscretize(now, bins[now], rng);
      }
      series[now][k] = value[now];
    }
  }

  e.airspace = static_cast<AirspaceClass>(bins[idx_.a] + 1);
  e.altitude_layer = e.initial_bins[idx_.l] + 1;
  e.altitude_m =
      rng.Uniform(kLayerEdgesFt[e.altitude_layer - 1], kLayerEdgesFt[e.altitude_layer]) * kFoot_m;
  e.chi = static_cast<CpaSide>(e.initial_bins[idx_.chi] + 1);
  e.beta_rad = DegToRad(std::fmod(value[idx_.beta], 360.0));
  e.hmd_m = series[idx_.hmd][0] * kNauticalMile_m;
  e.vmd_m = series[idx_.vmd][0] * kFoot_m;
  for (int i = 0; i < 2; ++i) {
    AircraftTrack& a = e.aircraft[i];
    a.category = e.initial_bins[idx_.c[i]] + 1;
    const std::vector<double>& v_edges = model_.boundaries[idx_.v[i]];
    const double v_lo = v_edges.front() * kKnot_mps, v_hi = v_edges.back() * kKnot_mps;
    a.speed_mps.resize(steps);
    a.accel_mps2.resize(steps);
    a.vertical_rate_mps.resize(steps);
    a.turn_rate_radps.resize(steps);
    for (int k = 0; k < steps; ++k) {
      a.accel_mps2[k] = series[idx_.vdot[i]][k] * kKnot_mps;
      a.vertical_rate_mps[k] = series[idx_.hdot[i]][k] * kFootPerMinute_mps;
      a.turn_rate_radps[k] = DegToRad(series[idx_.psidot[i]][k]);
      a.speed_mps[k] = k == 0 ? series[idx_.v[i]][0] * kKnot_mps
                              : std::clamp(a.speed_mps[k - 1] + a.accel_mps2[k - 1], v_lo, v_hi);
    }
  }
  return e;
}

}  // namespace daasim::airspace
