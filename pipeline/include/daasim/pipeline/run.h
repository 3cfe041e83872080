#pragma once
// The detector in the loop: one engagement simulated, rendered, detected and scored,
// frame by frame. EngagementRun is the step API (a closed loop steers the ownship between
// frames); RunScenario steps it to the end. With pipelining, two stages overlap —
//   stage 1 (a worker thread): step sim → render → CMO
//   stage 2 (the calling thread): detect (DetectorSet), score, write the frame
// handing frames over through a small ring of reusable buffers, so memory is flat in the
// number of frames.

#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "daasim/eval/metrics.h"
#include "daasim/pipeline/daa_loop.h"
#include "daasim/pipeline/stabilization_stats.h"
#include "daasim/scenarios/scenario.h"
#include "daasim/sim/aircraft.h"
#include "daasim/sim/truth.h"
#include "daasim/surrogate/sensor_model.h"

namespace daasim::pipeline {

struct RunOptions {
  // Final output folder (staged, moved into place at the end); empty: write nothing and
  // only return the RunResult (sweeps).
  std::string out_dir;
  bool force = false;        // replace out_dir even if it holds files daasim did not write
  bool quiet = false;        // no progress bar
  bool profile = false;      // print the per-stage time breakdown
  int detector_threads = 1;  // threads inside each filter
  // Render frame k+1 while frame k is detected. A closed loop (CommandOwnship) needs
  // false: a pipelined run has simulated frames ahead of the command.
  bool pipelined = true;
  // When set, one training row per frame for the parametric tier's sensor model
  // (`daasim fit-sensor`): the union of the detectors daa.sources names (all when empty).
  std::vector<surrogate::FrameObservation>* observations = nullptr;
  int64_t observation_run_id = 0;
  // Low-jitter baseline ΔDSNR_0 per algorithm (from another run's summary.json), for the
  // rule-of-thumb check.
  std::optional<double> baseline_delta_dsnr_hmm_db, baseline_delta_dsnr_viterbi_db;
};

struct StageTimes {
  double sim_s = 0, render_s = 0, stabilize_s = 0, cmo_s = 0, hmm_s = 0, viterbi_s = 0, eval_s = 0,
         write_s = 0;
  double external_s = 0;  // the external detector: its frames' round trips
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
  // Detectors besides these two (the external one), by name, in DetectorSet order.
  std::vector<std::pair<std::string, AlgorithmResult>> others;
  StabilizationSummary stabilization;
  DaaResult daa;  // enabled when the scenario flies the closed loop (daa.enabled)
  StageTimes times;
  int frames = 0;
  std::string out_dir;
};

// What one frame gave: the truth, the stabilisation stage and, per detector (in
// DetectorSet order), its estimate and score. Estimates are in the rendered frame's
// pixels (what truth.csv and the video use); scores are taken in the frame the detectors
// saw (the stabilised one, with the truth carried through the same warp).
struct FrameRecord {
  struct Detection {
    std::string algorithm;  // "hmm", "viterbi", the external detector's name
    eval::Estimate estimate;
    eval::FrameScore score;
  };
  // The closed loop's frame (daa.enabled): the highest alert and where each live track
  // points in the rendered frame (through the camera pose the platform knows).
  struct TrackMark {
    int id = 0;
    bool confirmed = false;
    PixelPos px;
  };
  sim::FrameTruth truth;
  StabilizationRecord stabilization;
  std::vector<Detection> detections;
  FrameAlert alert;
  std::vector<TrackMark> tracks;
};

class EngagementRun {
 public:
  // Validates the scenario (and keeps a copy of it) and opens every input (likelihood table, model)
  // before the output folder exists; then opens the outputs. Throws daasim::Error.
  EngagementRun(const scenarios::ScenarioConfig& config, const RunOptions& options);
  ~EngagementRun();  // an unfinished run leaves no output folder
  EngagementRun(const EngagementRun&) = delete;
  EngagementRun& operator=(const EngagementRun&) = delete;

  int frames() const;       // the engagement's frame count
  int frames_done() const;  // frames stepped so far

  // One frame: step sim, render, detect, score, write. False (and nothing done) when the
  // engagement is over or the process was interrupted.
  bool Step();
  // The frame the last Step() gave.
  const FrameRecord& last_frame() const;

  // From the next frame on, the ownship flies this command (sim::Simulation::
  // CommandOwnship). Needs options.pipelined == false.
  void CommandOwnship(const sim::FlightCommand& command, double max_accel_mps2);

  // Writes summary.json and the plots, moves the output folder into place and returns
  // the figures. Throws if the run was interrupted (no output is left then).
  RunResult Finish();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Runs the scenario to the end and writes truth.csv, detections.csv, summary.json (and
// the optional outputs the scenario asks for) into options.out_dir. Throws daasim::Error.
RunResult RunScenario(const scenarios::ScenarioConfig& config, const RunOptions& options);

// summary.json: inputs echoed, seed, software version, every per-run figure.
nlohmann::ordered_json RunSummaryJson(const scenarios::ScenarioConfig& config,
                                      const RunResult& result, const RunOptions& options);

}  // namespace daasim::pipeline
