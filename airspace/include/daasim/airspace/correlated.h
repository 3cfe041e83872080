#pragma once
// Encounters sampled from the correlated extended model (cor_v1.txt): the initial
// network by ancestral sampling, then the transition network one step (1 s) at a time,
// bins de-discretised into SI values. Importance sampling of the miss distances.
// Variables, units and conversions: docs/airspace.md.
#include <array>
#include <string_view>
#include <vector>

#include "daasim/airspace/model.h"
#include "daasim/core/rng.h"

namespace daasim::airspace {

enum class AirspaceClass { kB = 1, kC = 2, kD = 3, kOther = 4 };  // A (A, E, F, G: other)
// chi: where aircraft 2 is at the CPA seen along aircraft 1's heading.
enum class CpaSide { kFront = 1, kBehind = 2 };

// One aircraft's part of a sample. Series hold one value per model step (1 s), index k at
// model time k s; index 0 is the initial network's sample.
struct AircraftTrack {
  int category = 1;  // C_i: the model's two-valued aircraft variable, 1 or 2 (as in file)
  std::vector<double> speed_mps;          // v_i (model: kt); v += vdot per step, held
                                          // inside the model's v range [50, 600] kt
  std::vector<double> accel_mps2;         // \dot v_i (kt/s); static in cor_v1
  std::vector<double> vertical_rate_mps;  // \dot h_i (ft/min), positive up
  std::vector<double> turn_rate_radps;    // \dot \psi_i (deg/s), positive = right turn
};

struct CorrelatedEncounter {
  AirspaceClass airspace = AirspaceClass::kOther;
  int altitude_layer = 1;  // L, 1..5: [1000, 3000), [3000, 10000), [10000, 18000),
                           // [18000, 29000), [29000, 50000] ft AGL
  double altitude_m = 0;   // aircraft 1 at the CPA: uniform in the layer (AGL)
  CpaSide chi = CpaSide::kFront;
  // beta: aircraft 2's heading minus aircraft 1's at the CPA, clockwise, in [0, 2 pi)
  // (model: deg, 12 bins of 30 deg; 180 deg is head-on).
  double beta_rad = 0;
  double hmd_m = 0;  // horizontal miss distance at the CPA (model: nmi)
  double vmd_m = 0;  // vertical miss distance at the CPA, >= 0 (model: ft)
  std::array<AircraftTrack, 2> aircraft;
  int cpa_step = 40;              // the CPA is at model time cpa_step s
  double weight = 1;              // p(x) / q(x): 1 unless the sampler's proposal changed hmd/vmd
  std::vector<int> initial_bins;  // the initial network's bins (0-based, file order)
  int num_steps() const { return static_cast<int>(aircraft[0].speed_mps.size()); }
};

// A proposal for one node (hmd or vmd): empty bin_factors = the model's own distribution;
// otherwise one factor f_b > 0 per bin and q(b | parents) = p(b | parents) f_b / Z with
// Z = sum_b p(b | parents) f_b. Values inside a bin stay uniform, so a sample's weight
// p/q = Z / f_b is finite and > 0 and the weighted mean of any g(x) is unbiased for its
// expectation under the model.
struct NodeProposal {
  std::vector<double> bin_factors;
};

struct CorrelatedSamplerOptions {
  int num_steps = 50;          // the series' length (s); the model was built from 50 s encounters
  int cpa_step = 40;           // the CPA's model time (s), < num_steps
  double dirichlet_alpha = 0;  // constant prior added to every count (the reference's 0)
  NodeProposal hmd, vmd;
  void Validate(const BayesNetModel& model,
                std::string_view where = "CorrelatedSamplerOptions") const;
};

class CorrelatedSampler {
 public:
  // Checks that the model is the correlated one (the labels below, a transition network
  // for the dynamic variables) and validates the options; throws daasim::Error.
  CorrelatedSampler(BayesNetModel model, const CorrelatedSamplerOptions& options = {});
  // One encounter; the same Rng state gives the same encounter on any compiler.
  CorrelatedEncounter Sample(Rng& rng) const;
  const BayesNetModel& model() const { return model_; }
  const CorrelatedSamplerOptions& options() const { return options_; }

  // Labels of cor_v1's initial network, in file order.
  static const std::vector<std::string_view>& Labels();

 private:
  int Draw(const BayesNet& net, int var, const std::vector<int>& bins, const NodeProposal* proposal,
           double* weight, Rng& rng) const;
  BayesNetModel model_;
  CorrelatedSamplerOptions options_;
  struct Index {
    int a, l, chi, beta, hmd, vmd;
    std::array<int, 2> c, v, vdot, hdot, psidot;
  } idx_;
};

}  // namespace daasim::airspace
