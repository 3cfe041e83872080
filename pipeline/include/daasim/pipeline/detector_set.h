#pragma once
// The detectors in the loop behind one interface: the paper's HMM filter bank and
// Viterbi filter, and a user's own program (external_detector.h). DetectorSet is the only place
// they are configured, stepped and written, for `daasim run`, `detect`, `calibrate` and sweeps.

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "daasim/core/image.h"
#include "daasim/core/parallel.h"
#include "daasim/detector/hmm_bank.h"
#include "daasim/detector/likelihood.h"
#include "daasim/detector/viterbi.h"
#include "daasim/eval/metrics.h"

namespace daasim::scenarios {
struct ScenarioConfig;
}

namespace daasim::pipeline {

// One frame as the detectors get it.
struct DetectorInput {
  const Image8& cmo;  // the CMO output
  // The mask of valid pixels (Detector::Step); null: every pixel valid.
  const Image8* valid = nullptr;
  // The grey frame the CMO was taken of (the stabilised one when stabilisation ran); null
  // where the caller has none (the built-in filters do not read it).
  const Image8* frame = nullptr;
  int index = 0;   // the frame's index in the engagement or footage
  double t_s = 0;  // its time
};

// One detector: fed each frame in order.
class Detector {
 public:
  virtual ~Detector() = default;
  // The name outputs use: detections.csv's algorithm column, maps/<name>_NNNNNN.tiff.
  virtual const std::string& name() const = 0;
  // Declare a target when the statistic exceeds this.
  virtual double threshold() const = 0;
  // One frame; `in.valid` (detector/valid_mask.h), when not null, marks the pixels with
  // source data: the others are never the estimate nor a false alarm and feed nothing
  // into the filter. Null: every pixel valid.
  virtual void Step(const DetectorInput& in) = 0;
  // The last frame's statistic and position.
  virtual eval::Estimate estimate() const = 0;
  // The last frame's output map scored against the truth (the map the statistic reads).
  virtual eval::FrameScore Score(const eval::TruthSample& truth,
                                 const eval::EvalConfig& config) const = 0;
  // The last frame's output map as float (for maps/*.tiff).
  virtual ImageF OutputMap() const = 0;
};

// The HMM bank's output is the dominant filter's posterior (what η and the position
// are read from).
class HmmDetector : public Detector {
 public:
  HmmDetector(const detector::HmmConfig& config, detector::LikelihoodTable table, double threshold);
  const std::string& name() const override { return name_; }
  double threshold() const override { return threshold_; }
  void Step(const DetectorInput& in) override { bank_.Step(in.cmo, in.valid); }
  eval::Estimate estimate() const override;
  eval::FrameScore Score(const eval::TruthSample& truth,
                         const eval::EvalConfig& config) const override;
  ImageF OutputMap() const override;

 private:
  std::string name_ = "hmm";
  detector::HmmBank bank_;
  double threshold_;
};

// The Viterbi filter's output is D_max, the maximum over its velocity cells.
class ViterbiDetector : public Detector {
 public:
  ViterbiDetector(const detector::ViterbiConfig& config, double threshold);
  const std::string& name() const override { return name_; }
  double threshold() const override { return threshold_; }
  void Step(const DetectorInput& in) override { filter_.Step(in.cmo, in.valid); }
  eval::Estimate estimate() const override;
  eval::FrameScore Score(const eval::TruthSample& truth,
                         const eval::EvalConfig& config) const override;
  ImageF OutputMap() const override { return filter_.dmax(); }

 private:
  std::string name_ = "viterbi";
  detector::ViterbiFilter filter_;
  double threshold_;
};

// A user's detector program (external_detector.h; protocol in docs/external_detector.md).
struct ExternalDetectorConfig {
  enum class Input { kFrame, kCmo };
  // The program and its arguments, run without a shell; argv[0] is looked up on PATH
  // unless it holds a '/'.
  std::vector<std::string> command;
  Input input = Input::kFrame;    // what it is sent: DetectorInput::frame, or the CMO output
  double timeout_s = 5;           // per frame: from the frame's first byte to its answer
  double startup_timeout_s = 30;  // added to the first frame's timeout (the program's start)
  double threshold = 0.5;         // declare when the best score exceeds this
  std::string name = "external";  // detections.csv's algorithm column, maps/<name>_*.tiff
};

struct DetectorSetConfig {
  bool hmm = true, viterbi = true;
  std::optional<ExternalDetectorConfig> external;  // run after the built-in ones
  detector::HmmConfig hmm_config;
  detector::ViterbiConfig viterbi_config;
  double hmm_threshold = 1.0, viterbi_threshold = 12.0;
  // Threads inside each filter (row strips).
  int threads_per_detector = 1;
  // Step the detectors at the same time, one thread each, when there are several: for a
  // caller with a core to spare (`daasim detect`); a sweep runs one case per core instead.
  bool concurrent = false;
};

// The HMM likelihood table of a scenario: detector.likelihood_file (relative to the
// scenario's folder), or the shipped trained table.
// An external command as run from the scenario folder `dir`: argv[0] when it holds a '/'
// and is relative, and each later argument that is a relative path of an existing file
// in `dir`, become `dir`/that path; everything else is passed as given.
std::vector<std::string> ResolveCommand(const std::vector<std::string>& command,
                                        const std::string& dir);

detector::LikelihoodTable LoadLikelihoodTable(const scenarios::ScenarioConfig& config);

// The detectors a scenario names (detector.algorithms), with its thresholds; the external
// command's relative paths resolved against the scenario's folder (ResolveCommand).
DetectorSetConfig DetectorSetConfigOf(const scenarios::ScenarioConfig& config);

class DetectorSet {
 public:
  // Makes the configured detectors (the table is read only when the HMM runs).
  DetectorSet(const DetectorSetConfig& config, const detector::LikelihoodTable& table);
  DetectorSet(const DetectorSet&) = delete;
  DetectorSet& operator=(const DetectorSet&) = delete;

  int size() const { return static_cast<int>(detectors_.size()); }
  const Detector& at(int i) const { return *detectors_[static_cast<size_t>(i)]; }
  // The detector of this name, or null.
  const Detector* Find(const std::string& name) const;

  // Steps every detector on this frame; returns when all are done.
  void Step(const DetectorInput& in);
  // The same with the CMO output alone, frame index = the Step calls before this one.
  // `valid`: the frame's mask of valid pixels (Detector::Step), null when all are valid.
  void Step(const Image8& cmo, const Image8* valid = nullptr);
  // Steps detector i alone. A caller that gives each detector a thread of its own (the
  // detect pipeline) steps every detector from one thread, in frame order.
  void StepOne(int i, const DetectorInput& in);
  // Seconds detector i took on its last step.
  double last_step_s(int i) const { return last_step_s_[static_cast<size_t>(i)]; }

 private:
  std::vector<std::unique_ptr<Detector>> detectors_;
  std::vector<double> last_step_s_;
  int steps_ = 0;
  std::unique_ptr<WorkerPool> pool_;  // one thread per detector when concurrent
};

}  // namespace daasim::pipeline
