#pragma once
// MIT Lincoln Laboratory's Bayesian-network encounter model files (em-model-manned-bayes
// model/*.txt): the reader, the networks it gives and the shipped correlated model.
// Format, sampling and units: docs/airspace.md.
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "daasim/core/rng.h"

namespace daasim::airspace {

// One discrete Bayesian network over variables 0..size()-1 (bins 0-based here; the file
// and the model's documentation count from 1).
struct BayesNet {
  std::vector<std::string> labels;        // as in the file, quotes stripped
  std::vector<int> sizes;                 // r_i: number of bins of variable i
  std::vector<std::vector<int>> parents;  // of each variable, increasing index
  // counts[i]: the r_i x q_i table of variable i (q_i = product of its parents' sizes),
  // bin index fastest: entry (k, j) at k + r_i * j, where j = ParentConfig(i, bins) (the
  // first parent varies fastest). Empty for a variable the net does not sample (the
  // transition net's time-t variables).
  std::vector<std::vector<double>> counts;
  std::vector<int> order;  // a topological order: parents before children

  int size() const { return static_cast<int>(labels.size()); }
  int NumParentConfigs(int var) const;
  // The column j of var's table for the parents' bins in `bins` (indexed by variable).
  int ParentConfig(int var, const std::vector<int>& bins) const;
  // P(var = k | parents in column j) = (N_kj + alpha) / sum_k (N_kj + alpha): the counts
  // under a constant Dirichlet prior alpha >= 0. A column with no weight (a parent
  // combination the data never showed, alpha = 0) is uniform: the limit of a vanishing
  // prior.
  void Probabilities(int var, int column, double alpha, std::vector<double>* p) const;
  // Index of the variable labelled `label`, or -1.
  int Find(std::string_view label) const;
};

// A model file: the initial network and, for dynamic models, the transition network whose
// first n_initial variables are the initial ones at time t (same sizes) and whose others
// are the dynamic variables at t+1.
struct BayesNetModel {
  BayesNet initial;
  BayesNet transition;  // size() == 0: no transition network in the file
  // Per initial variable: the bin edges (sizes[i] + 1 of them, increasing), or empty when
  // the file gives "*" (a categorical variable: its value is the 1-based bin index).
  std::vector<std::vector<double>> boundaries;
  // Per initial variable: the probability per time step that a dynamic variable whose bin
  // did not change draws a new value inside that bin (0 for static variables).
  std::vector<double> resample_rates;
  // Pairs (transition index of x(t), transition index of x(t+1)): "\dot h_1(t)" with
  // "\dot h_1(t+1)". x(t) is always one of the first n_initial variables.
  std::vector<std::pair<int, int>> temporal_map;
  // Per initial variable: the bin that straddles zero (edges a < 0 < b; its values are
  // exactly 0), or -1.
  std::vector<int> zero_bins;

  bool has_transition() const { return transition.size() > 0; }
  // A continuous value for bin `bin` of initial variable `var`: uniform in the bin, 0 in
  // its zero bin, the 1-based index for a categorical variable.
  double Dediscretize(int var, int bin, Rng& rng) const;
};

// Parses a model file's text. Sections "# labels_initial", "# G_initial", "# r_initial",
// "# N_initial", "# boundaries", "# resample_rates" are required; "# labels_transition",
// "# G_transition", "# r_transition", "# N_transition" come all together or not at all.
// Bad input (unknown, repeated or missing sections, malformed or non-finite numbers,
// wrong counts, a cyclic graph, boundaries that do not match the sizes, ...) throws
// daasim::Error whose where is "<where>:<line>". Any text is safe to pass.
BayesNetModel ReadEncounterModel(std::string_view text, std::string_view where);
// The same for a file (core ReadFile's errors name the path).
BayesNetModel ReadEncounterModelFile(const std::string& path);

// The shipped correlated extended model v1.1 (assets/encounter_models/cor_v1.txt; under
// $DAASIM_ASSETS when set, else the source tree's assets/).
std::string ShippedCorrelatedModelPath();
BayesNetModel ReadShippedCorrelatedModel();

}  // namespace daasim::airspace
