#pragma once
// The detectors in the loop behind one interface: the paper's HMM filter bank and
// Viterbi filter today, a user's own detector later. DetectorSet is the only place they
// are configured, stepped and written, for `daasim run`, `detect`, `calibrate` and sweeps.

#include <functional>
#include <memory>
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

// One detector: fed the CMO output of each frame in order.
class Detector {
 public:
  virtual ~Detector() = default;
  // The name outputs use: detections.csv's algorithm column, maps/<name>_NNNNNN.tiff.
  virtual const std::string& name() const = 0;
  // Declare a target when the statistic exceeds this.
  virtual double threshold() const = 0;
  // One frame; `valid` (detector/valid_mask.h), when not null, marks the pixels with
  // source data: the others are never the estimate nor a false alarm and feed nothing
  // into the filter. Null: every pixel valid.
  virtual void Step(const Image8& cmo, const Image8* valid) = 0;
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
  void Step(const Image8& cmo, const Image8* valid) override { bank_.Step(cmo, valid); }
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
  void Step(const Image8& cmo, const Image8* valid) override { filter_.Step(cmo, valid); }
  eval::Estimate estimate() const override;
  eval::FrameScore Score(const eval::TruthSample& truth,
                         const eval::EvalConfig& config) const override;
  ImageF OutputMap() const override { return filter_.dmax(); }

 private:
  std::string name_ = "viterbi";
  detector::ViterbiFilter filter_;
  double threshold_;
};

struct DetectorSetConfig {
  bool hmm = true, viterbi = true;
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
detector::LikelihoodTable LoadLikelihoodTable(const scenarios::ScenarioConfig& config);

// The detectors a scenario names (detector.algorithms), with its thresholds.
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

  // Steps every detector on this frame's CMO output; returns when all are done. `valid`:
  // the frame's mask of valid pixels (Detector::Step), null when all are valid.
  void Step(const Image8& cmo, const Image8* valid = nullptr);
  // Seconds detector i took on the last Step.
  double last_step_s(int i) const { return last_step_s_[static_cast<size_t>(i)]; }

 private:
  std::vector<std::unique_ptr<Detector>> detectors_;
  std::vector<double> last_step_s_;
  std::unique_ptr<WorkerPool> pool_;  // one thread per detector when concurrent
};

}  // namespace daasim::pipeline
