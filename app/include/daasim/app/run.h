#pragma once
// The detector in the loop: one engagement simulated, rendered, detected and scored,
// frame by frame, with two pipelined stages —
//   stage 1 (a worker thread): sim → render → CMO
//   stage 2 (the calling thread): HMM bank, Viterbi filter, eval, writers
// handing frames over through a small ring of reusable buffers, so memory is flat in the
// number of frames.

#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "daasim/detector/likelihood.h"
#include "daasim/eval/metrics.h"
#include "daasim/scenarios/scenario.h"

namespace daasim::app {

struct RunOptions {
  // Final output folder (staged, moved into place at the end); empty: write nothing and
  // only return the RunResult (sweeps).
  std::string out_dir;
  bool force = false;        // replace out_dir even if it holds files daasim did not write
  bool quiet = false;        // no progress bar
  bool profile = false;      // print the per-stage time breakdown
  int detector_threads = 1;  // threads inside each filter
  bool pipelined = true;     // false: every stage on the calling thread (for profiling)
  // Low-jitter baseline ΔDSNR_0 per algorithm (from another run's summary.json), for the
  // rule-of-thumb check.
  std::optional<double> baseline_delta_dsnr_hmm_db, baseline_delta_dsnr_viterbi_db;
};

struct StageTimes {
  double sim_s = 0, render_s = 0, cmo_s = 0, hmm_s = 0, viterbi_s = 0, eval_s = 0, write_s = 0;
  double wall_s = 0;
  int frames = 0;
};

struct AlgorithmResult {
  bool enabled = false;
  double threshold = 0;
  eval::RunSummary summary;
};

struct RunResult {
  AlgorithmResult hmm, viterbi;
  StageTimes times;
  int frames = 0;
  std::string out_dir;
};

// Runs the scenario and writes truth.csv, detections.csv, summary.json (and the optional
// outputs the scenario asks for) into options.out_dir. Throws daasim::Error.
RunResult RunScenario(const scenarios::ScenarioConfig& config, const RunOptions& options);

// The scenario's HMM likelihood table: detector.likelihood_file (relative to the
// scenario's folder), or the shipped trained table.
detector::LikelihoodTable LoadLikelihoodTable(const scenarios::ScenarioConfig& config);

// summary.json: inputs echoed, seed, software version, every per-run figure.
nlohmann::ordered_json RunSummaryJson(const scenarios::ScenarioConfig& config, const RunResult& result,
                                      const RunOptions& options);

// The per-run table printed on stdout.
std::string FormatRunTable(const scenarios::ScenarioConfig& config, const RunResult& result);
std::string FormatProfile(const StageTimes& t);

}  // namespace daasim::app
