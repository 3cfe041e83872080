#pragma once
// The closed loop's sensor chain after the detectors: each frame's declarations become
// world-frame bearings (the platform knows its camera's mounting and attitude, not the
// jitter), a tracker follows them, and threat assessment raises alerts. The same chain
// serves both tiers: the image-in-the-loop run (EngagementRun) and the parametric tier,
// whose declarations come from a fitted sensor model. docs/daa.md.

#include <nlohmann/json.hpp>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "daasim/daa/outcome.h"
#include "daasim/daa/risk_ratio.h"
#include "daasim/scenarios/scenario.h"
#include "daasim/sim/truth.h"
#include "daasim/track/stats.h"
#include "daasim/track/threat.h"
#include "daasim/track/tracker.h"

namespace daasim::pipeline {

// One declaration of one detector in one frame, in the rendered frame's pixels.
struct Declaration {
  std::string source;  // the detector ("hmm", "viterbi", ...)
  double u_px = 0, v_px = 0;
  double statistic = 0;
  std::optional<double> extent_px;  // the target's apparent diameter where resolved
  bool on_target = false;           // scoring only: the chain never reads it
};

// The highest alert of a frame and the track behind it.
struct FrameAlert {
  track::AlertLevel level = track::AlertLevel::kNone;
  int track_id = 0;
  double rel_bearing_rad = 0;  // the track's bearing relative to the ownship's heading, + right
  double elevation_rad = 0;
  std::optional<double> tau_s;
};

// The chain's figures over one run, against the truth (docs/daa.md).
struct AlertingFigures {
  int confirmed_tracks = 0, false_tracks = 0;
  double false_tracks_per_hour = 0;
  std::vector<daa::AlertTime> alerts;  // the first alert of each level, in order raised
  std::optional<double> first_declaration_range_m, first_declaration_t_s;
  std::optional<double> confirm_range_m, confirm_t_s, time_to_confirm_s;
  std::optional<double> bearing_rms_mrad, bearing_rate_rms_mradps;
};

// What the closed loop did over one run: the encounter flown equipped (this run) and
// unequipped (the same encounter and seed, no manoeuvre), scored with this run's alerts,
// and the chain's own figures.
struct DaaResult {
  bool enabled = false;
  std::string tier;            // "image" or "parametric"
  daa::PairedOutcome outcome;  // weight: the encounter's importance weight
  AlertingFigures figures;
  std::string trigger_level;          // the alert level that starts the manoeuvre
  std::optional<double> t_trigger_s;  // the first alert of that level
  std::optional<double> t_manoeuvre_start_s;
  // Both trajectories as scored (for daa_trajectories.csv and its plot).
  std::vector<daa::TrajectorySample> equipped_samples, unequipped_samples;
};

// The simulation's seed in a run of this scenario (FrameMaker's), which the unequipped
// twin and the parametric tier must share for the pairing to hold.
uint64_t SimulationSeed(const scenarios::ScenarioConfig& config);

// The paired result from the equipped run's trajectory (one sample per frame) and alerts:
// flies the unequipped twin to the same end time and scores both.
DaaResult MakeDaaResult(const scenarios::ScenarioConfig& config, std::string tier,
                        const AlertingFigures& figures,
                        std::span<const daa::TrajectorySample> equipped,
                        std::optional<double> t_manoeuvre_start_s);

// summary.json's "daa" block.
nlohmann::ordered_json DaaJson(const DaaResult& r);

class AlertingChain {
 public:
  // Validates the settings (throws daasim::Error).
  AlertingChain(const scenarios::DaaSettings& settings, const sim::SimConfig& sim);

  // One frame (in order). Declarations from detectors the settings do not list are ignored.
  FrameAlert Step(const sim::FrameTruth& truth, std::span<const Declaration> declarations);

  std::span<const track::Track> tracks() const { return tracker_.tracks(); }
  // The camera orientation the platform knows at this frame: its attitude and the camera
  // mounting (not the jitter). Declarations become bearings through it.
  Eigen::Matrix3d PlatformR_WC(const sim::FrameTruth& truth) const {
    return truth.ownship.R_WB() * R_BC_;
  }
  // The last frame's assessment of each live track (same order as tracks()).
  std::span<const track::ThreatAssessment> assessments() const { return assessments_; }
  const AlertingFigures& figures() const { return figures_; }
  // tracks.csv: the header and the last frame's rows (one per live track).
  static std::string TracksCsvHeader();
  void AppendTracksCsvRows(const sim::FrameTruth& truth, std::string* csv) const;

 private:
  scenarios::DaaSettings settings_;
  sim::CameraIntrinsics intrinsics_;
  Eigen::Matrix3d R_BC_;
  double sigma_rad_;
  track::Tracker tracker_;
  std::vector<track::BearingMeasurement> measurements_;  // this frame's, reused
  std::vector<track::ThreatAssessment> assessments_;
  track::TrackErrorStats error_stats_;
  track::FalseTrackCounter false_tracks_;
  std::optional<int> true_track_id_;
  std::optional<track::TruthBearing> last_truth_;
  double last_t_s_ = 0;
  AlertingFigures figures_;
};

}  // namespace daasim::pipeline
