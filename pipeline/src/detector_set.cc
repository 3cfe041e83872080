#include "daasim/pipeline/detector_set.h"

#include <chrono>
#include <exception>
#include <filesystem>

#include "daasim/pipeline/external_detector.h"
#include "daasim/scenarios/scenario.h"

namespace daasim::pipeline {

HmmDetector::HmmDetector(const detector::HmmConfig& config, detector::LikelihoodTable table,
                         double threshold)
    : bank_(config, std::move(table)), threshold_(threshold) {}

eval::Estimate HmmDetector::estimate() const {
  const detector::HmmOutput& h = bank_.output();
  return {h.eta, h.row, h.col};
}

eval::FrameScore HmmDetector::Score(const eval::TruthSample& truth,
                                    const eval::EvalConfig& config) const {
  const int f = bank_.output().dominant;
  const ImageF& alpha = bank_.posterior_unnormalised(f);
  const double mass = bank_.posterior_mass(f);
  // The uniform prior 1/N in α's units (x̂ = α / mass).
  const double uniform = config.hmm_min_value == eval::EvalConfig::HmmMinValue::kUniform
                             ? mass / static_cast<double>(alpha.size())
                             : 0.0;
  return eval::ScoreFrame(eval::ScoredMap<float>{alpha, 1.0 / mass, bank_.posterior_row_sums(f),
                                                 bank_.posterior_row_maxima(f), uniform},
                          truth, estimate(), threshold_, config);
}

ImageF HmmDetector::OutputMap() const { return bank_.posterior(bank_.output().dominant); }

ViterbiDetector::ViterbiDetector(const detector::ViterbiConfig& config, double threshold)
    : filter_(config), threshold_(threshold) {}

eval::Estimate ViterbiDetector::estimate() const {
  const detector::ViterbiOutput& v = filter_.output();
  return {v.statistic, v.row, v.col};
}

eval::FrameScore ViterbiDetector::Score(const eval::TruthSample& truth,
                                        const eval::EvalConfig& config) const {
  if (config.viterbi_map == eval::EvalConfig::ViterbiMap::kNms) {
    return eval::ScoreFrame(filter_.suppressed(), truth, estimate(), threshold_, config);
  }
  return eval::ScoreFrame(
      eval::ScoredMap<uint16_t>{filter_.dmax_state(), detector::kViterbiStateScale,
                                filter_.dmax_row_sums(), filter_.dmax_row_maxima()},
      truth, estimate(), threshold_, config);
}

detector::LikelihoodTable LoadLikelihoodTable(const scenarios::ScenarioConfig& config) {
  return detector::LikelihoodTable::Load(scenarios::ScenarioDataPath(
      config, config.detector.likelihood_file, scenarios::AssetDir() + "/likelihood/default.csv"));
}

std::vector<std::string> ResolveCommand(const std::vector<std::string>& command,
                                        const std::string& dir) {
  std::vector<std::string> out = command;
  for (size_t i = 0; i < out.size(); ++i) {
    const std::filesystem::path p(out[i]);
    if (out[i].empty() || p.is_absolute()) continue;
    const std::filesystem::path there = std::filesystem::path(dir) / p;
    std::error_code ec;
    const bool resolve = i == 0 ? out[i].find('/') != std::string::npos
                                : std::filesystem::is_regular_file(there, ec);
    if (resolve) out[i] = there.string();
  }
  return out;
}

DetectorSetConfig DetectorSetConfigOf(const scenarios::ScenarioConfig& config) {
  DetectorSetConfig c;
  c.hmm = scenarios::RunsHmm(config.detector.algorithms);
  c.viterbi = scenarios::RunsViterbi(config.detector.algorithms);
  if (scenarios::RunsExternal(config.detector.algorithms)) {
    const scenarios::ExternalDetectorSettings& x = config.detector.external;
    ExternalDetectorConfig e;
    e.command = ResolveCommand(x.command, config.source_dir);
    e.input = x.input == scenarios::ExternalDetectorSettings::Input::kCmo
                  ? ExternalDetectorConfig::Input::kCmo
                  : ExternalDetectorConfig::Input::kFrame;
    e.timeout_s = x.timeout_s;
    e.startup_timeout_s = x.startup_timeout_s;
    e.threshold = x.threshold;
    e.name = x.name;
    c.external = e;
  }
  c.hmm_config = config.detector.hmm;
  c.viterbi_config = config.detector.viterbi;
  c.hmm_threshold = config.detector.hmm_threshold;
  c.viterbi_threshold = config.detector.viterbi_threshold;
  return c;
}

DetectorSet::DetectorSet(const DetectorSetConfig& config, const detector::LikelihoodTable& table) {
  if (config.hmm) {
    detector::HmmConfig c = config.hmm_config;
    c.num_threads = config.threads_per_detector;
    detectors_.push_back(std::make_unique<HmmDetector>(c, table, config.hmm_threshold));
  }
  if (config.viterbi) {
    detector::ViterbiConfig c = config.viterbi_config;
    c.num_threads = config.threads_per_detector;
    detectors_.push_back(std::make_unique<ViterbiDetector>(c, config.viterbi_threshold));
  }
  if (config.external) detectors_.push_back(std::make_unique<ExternalDetector>(*config.external));
  last_step_s_.assign(detectors_.size(), 0.0);
  if (config.concurrent && detectors_.size() > 1) {
    pool_ = std::make_unique<WorkerPool>(static_cast<int>(detectors_.size()));
  }
}

const Detector* DetectorSet::Find(const std::string& name) const {
  for (const auto& d : detectors_) {
    if (d->name() == name) return d.get();
  }
  return nullptr;
}

void DetectorSet::Step(const Image8& cmo, const Image8* valid) {
  DetectorInput in{cmo, valid};
  in.index = steps_;
  Step(in);
}

void DetectorSet::StepOne(int i, const DetectorInput& in) {
  const auto t0 = std::chrono::steady_clock::now();
  detectors_[static_cast<size_t>(i)]->Step(in);
  last_step_s_[static_cast<size_t>(i)] =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

void DetectorSet::Step(const DetectorInput& in) {
  ++steps_;
  if (pool_) {
    // A detector's error (the external one's) ends the frame on the calling thread.
    std::vector<std::exception_ptr> errors(detectors_.size());
    pool_->ParallelForEach(size(), [&](int i) {
      try {
        StepOne(i, in);
      } catch (...) {
        errors[static_cast<size_t>(i)] = std::current_exception();
      }
    });
    for (const std::exception_ptr& e : errors) {
      if (e) std::rethrow_exception(e);
    }
  } else {
    for (int i = 0; i < size(); ++i) StepOne(i, in);
  }
}

}  // namespace daasim::pipeline
