// daasim fit-sensor: the parametric tier's sensor model fitted on image-in-the-loop runs.
// A sweep file names the encounters: its part "train" is fitted, its part "validate"
// (other encounters: never the ones a reported study uses) measures the fit.

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "daasim/app/cli.h"
#include "daasim/app/commands.h"
#include "daasim/core/error.h"
#include "daasim/core/files.h"
#include "daasim/core/interrupt.h"
#include "daasim/core/output_dir.h"
#include "daasim/core/progress.h"
#include "daasim/pipeline/run.h"
#include "daasim/scenarios/sweep.h"
#include "daasim/surrogate/fit.h"
#include "daasim/surrogate/validate.h"

namespace daasim::app {
namespace {

// Every case of one part through the image-in-the-loop run, its frames as training rows
// (run_id = case index), on `workers` threads; rows in case order.
std::vector<surrogate::FrameObservation> Observe(const scenarios::SweepSpec& spec,
                                                 const scenarios::SweepPart& part, int workers,
                                                 ProgressBar* progress, std::atomic<int>* done) {
  const int n = part.NumCases();
  std::vector<std::vector<surrogate::FrameObservation>> per_case(static_cast<size_t>(n));
  std::atomic<int> next{0};
  std::mutex mu;
  std::exception_ptr error;
  auto work = [&] {
    for (int i; (i = next++) < n && !Interrupted();) {
      try {
        const int index = part.first_case + i;
        scenarios::ScenarioConfig config =
            scenarios::CaseScenario(spec, scenarios::ExpandCase(spec, index));
        config.output = {false, false, false, false};
        config.daa.sensor = scenarios::DaaSensor::kImage;
        pipeline::RunOptions options;
        options.quiet = true;
        options.observations = &per_case[static_cast<size_t>(i)];
        options.observation_run_id = index;
        pipeline::RunScenario(config, options);
      } catch (...) {
        std::lock_guard<std::mutex> lock(mu);
        if (!error) error = std::current_exception();
        next = n;
      }
      std::lock_guard<std::mutex> lock(mu);
      progress->Update(++*done);
    }
  };
  std::vector<std::thread> threads;
  for (int w = 0; w < std::min(workers, n); ++w) threads.emplace_back(work);
  for (auto& t : threads) t.join();
  if (error) std::rethrow_exception(error);
  std::vector<surrogate::FrameObservation> rows;
  for (auto& c : per_case) rows.insert(rows.end(), c.begin(), c.end());
  return rows;
}

const scenarios::SweepPart& PartNamed(const scenarios::SweepSpec& spec, const std::string& name,
                                      const std::string& flag) {
  std::string names;
  for (const auto& p : spec.parts) {
    if (p.name == name) return p;
    names += (names.empty() ? "" : ", ") + p.name;
  }
  throw Error("the sweep has no part of this name (its parts: " + names + ")", name, flag);
}

std::vector<surrogate::Feature> ParseFeatures(const std::string& list) {
  std::vector<surrogate::Feature> f;
  for (size_t b = 0; b <= list.size();) {
    const size_t e = std::min(list.find(',', b), list.size());
    f.push_back(surrogate::ParseFeature(list.substr(b, e - b), "--features"));
    b = e + 1;
  }
  return f;
}

// Every training and held-out row, for a user's own fits.
std::string ObservationsCsv(const std::vector<surrogate::FrameObservation>& train,
                            const std::vector<surrogate::FrameObservation>& held_out) {
  std::string s =
      "set,run_id,t_s,range_m,target_size_px,in_view,below_horizon,jitter_px,declared,"
      "false_declaration,bearing_error_u_px,bearing_error_v_px\n";
  char line[256];
  for (const auto* rows : {&train, &held_out}) {
    for (const surrogate::FrameObservation& o : *rows) {
      std::snprintf(line, sizeof(line), "%s,%lld,%.4f,%.3f,%.4f,%d,%d,%.4f,%d,%d,%.4f,%.4f\n",
                    rows == &train ? "train" : "validate", static_cast<long long>(o.run_id), o.t_s,
                    o.range_m, o.target_size_px, o.in_view, o.below_horizon, o.jitter_px,
                    o.declared, o.false_declaration, o.bearing_error_u_px, o.bearing_error_v_px);
      s += line;
    }
  }
  return s;
}

nlohmann::ordered_json ValidationJson(const surrogate::ValidationReport& v) {
  nlohmann::ordered_json j;
  j["runs"] = v.runs.size();
  j["runs_both_detected"] = v.runs_both_detected;
  j["runs_detection_disagree"] = v.runs_detection_disagree;
  j["mean_abs_range_error_pct"] = v.mean_abs_range_error_pct;
  j["coverage_10_90"] = v.coverage_10_90;
  j["frames_scored"] = v.frames_scored;
  j["brier"] = v.brier;
  j["log_loss"] = v.log_loss;
  for (const auto& r : v.runs) {
    j["per_run"].push_back({{"run_id", r.run_id},
                            {"observed_detected", r.observed_detected},
                            {"observed_range_m", r.observed_range_m},
                            {"predicted_detection_probability", r.predicted_detection_probability},
                            {"predicted_median_range_m", r.predicted_median_range_m},
                            {"predicted_p10_range_m", r.predicted_p10_range_m},
                            {"predicted_p90_range_m", r.predicted_p90_range_m},
                            {"inside_10_90", r.inside_10_90}});
  }
  return j;
}

}  // namespace

int FitSensorCommand(const std::vector<std::string>& args) {
  const std::string cmd = "daasim fit-sensor";
  const std::vector<FlagSpec> flags = {
      {"--out", "DIR", "write sensor_model.json and validation.json here (required)"},
      {"--train-part", "NAME", "the sweep part fitted (default train)"},
      {"--validate-part", "NAME", "the held-out part (default validate)"},
      {"--features", "LIST",
       "comma-separated regressors (default: all: log_range, log_size, jitter, below_horizon, "
       "contrast, prev_declared, log_size_sq, prev_declared_log_size)"},
      {"--workers", "N", "cases run at once (default: the cores)"},
      {"--force", "", "replace DIR even if it holds files daasim did not write"},
      {"--quiet", "", "no progress bar"},
      {"--help", "", "show this help"}};
  const ParsedArgs a = ParseArgs(cmd, args, flags, 1, 1);
  if (a.Has("--help")) {
    std::printf("%s", Usage(cmd, "SWEEP.yaml", flags).c_str());
    return 0;
  }
  const scenarios::SweepSpec spec = scenarios::LoadSweepFile(a.positional()[0]);
  const scenarios::SweepPart& train =
      PartNamed(spec, a.GetString("--train-part", "train"), "--train-part");
  const scenarios::SweepPart& validate =
      PartNamed(spec, a.GetString("--validate-part", "validate"), "--validate-part");
  DAASIM_REQUIRE(a.Has("--out"), "--out", "", "give the output folder");
  const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  const int workers = a.GetInt("--workers", cores, 1, 1024);
  // Checked before minutes of runs.
  surrogate::SensorModelConfig fit;
  fit.features.assign(std::begin(surrogate::kKnownFeatures), std::end(surrogate::kKnownFeatures));
  if (a.Has("--features")) fit.features = ParseFeatures(a.GetString("--features", ""));
  fit.Validate();
  StagedOutputDir dir(a.GetString("--out", ""), a.Has("--force"));
  InstallInterruptHandler();
  ProgressBar progress("fit-sensor", train.NumCases() + validate.NumCases(),
                       ProgressBar::ShouldShow(a.Has("--quiet")));
  std::atomic<int> done{0};
  const std::vector<surrogate::FrameObservation> train_rows =
      Observe(spec, train, workers, &progress, &done);
  const std::vector<surrogate::FrameObservation> held_out =
      Observe(spec, validate, workers, &progress, &done);
  progress.Finish();
  if (Interrupted()) return kInterruptedExitCode;
  const surrogate::SensorModel model = surrogate::FitSensorModel(train_rows, fit);
  const surrogate::ValidationReport v =
      surrogate::ValidateSensorModel(model, held_out, 400, spec.seed);
  WriteFileAtomically(dir.Path("sensor_model.json"), surrogate::SensorModelToJson(model) + "\n");
  WriteFileAtomically(dir.Path("observations.csv"), ObservationsCsv(train_rows, held_out));
  nlohmann::ordered_json j;
  j["sweep"] = a.positional()[0];
  j["train_part"] = train.name;
  j["train_runs"] = train.NumCases();
  j["train_frames"] = train_rows.size();
  j["validate_part"] = validate.name;
  j["validation"] = ValidationJson(v);
  WriteFileAtomically(dir.Path("validation.json"), j.dump(2) + "\n");
  dir.Commit();
  const surrogate::FitDiagnostics& d = model.diagnostics;
  std::printf(
      "daasim fit-sensor: %d training runs (%zu frames, %lld in view, %lld declared), "
      "%s in %d iterations\n",
      train.NumCases(), train_rows.size(), static_cast<long long>(d.n),
      static_cast<long long>(d.n_declared), d.converged ? "converged" : "NOT converged",
      d.iterations);
  std::printf(
      "  held out (%s, %zu runs): first-detection range error %.1f %% (mean abs, %d runs "
      "both detected, %d disagree), 10-90 %% coverage %.0f %%, Brier %.4f, log loss %.4f\n",
      validate.name.c_str(), v.runs.size(), v.mean_abs_range_error_pct, v.runs_both_detected,
      v.runs_detection_disagree, 100 * v.coverage_10_90, v.brier, v.log_loss);
  std::printf("  outputs: %s/\n", dir.final_dir().c_str());
  return 0;
}

}  // namespace daasim::app
