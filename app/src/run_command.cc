// daasim run / schema / render: the scenario-driven commands.

#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "daasim/app/cli.h"
#include "daasim/app/commands.h"
#include "daasim/core/error.h"
#include "daasim/core/files.h"
#include "daasim/detector/cv_interop.h"
#include "daasim/eval/metrics.h"
#include "daasim/media/codecs.h"
#include "daasim/pipeline/frame_maker.h"
#include "daasim/pipeline/json_file.h"
#include "daasim/pipeline/run.h"
#include "daasim/scenarios/scenario.h"

namespace daasim::app {
namespace {

const std::vector<FlagSpec>& RunFlags() {
  static const std::vector<FlagSpec> flags = {
      {"--out", "DIR", "output folder (default out/<scenario name>)"},
      {"--force", "", "replace --out even if it holds files daasim did not write"},
      {"--video", "", "write video.mp4 with overlays"},
      {"--frames-png", "", "write every camera frame as PNG"},
      {"--maps", "", "write 32-bit float TIFF maps of the filter outputs"},
      {"--no-plots", "", "skip the PNG plots"},
      {"--max-frames", "N", "stop after N frames"},
      {"--seed", "N", "override the scenario's seed"},
      {"--baseline", "SUMMARY.json", "low-jitter run for the rule-of-thumb check"},
      {"--calibration", "FILE.json", "operational thresholds from daasim calibrate"},
      {"--threads", "N", "threads inside each filter (default 1)"},
      {"--serial", "", "run all stages on one thread (no pipelining)"},
      {"--profile", "", "print the per-stage time breakdown"},
      {"--print-defaults", "", "print the complete default scenario and exit"},
      {"--quiet", "", "no progress bar"},
      {"--help", "", "show this help"},
  };
  return flags;
}

scenarios::ScenarioConfig LoadOrDefault(const ParsedArgs& a) {
  if (a.positional().empty()) return scenarios::DefaultScenario();
  return scenarios::LoadScenarioFile(a.positional()[0]);
}

// The P_T definition a summary's ΔDSNR used: recorded since 0.2.0; before, the inputs
// echo names it if it was set, and otherwise it was the mean.
std::string SummaryTargetValue(const nlohmann::json& j) {
  if (j.contains("eval") && j["eval"].contains("target_value") &&
      j["eval"]["target_value"].is_string())
    return j["eval"]["target_value"].get<std::string>();
  const std::string inputs = j.value("inputs_yaml", std::string());
  return inputs.find("target_value: peak") != std::string::npos ? "peak" : "mean";
}

std::optional<double> BaselineDelta(const nlohmann::json& j, const char* algo,
                                    const std::string& path) {
  if (!j.contains("algorithms") || !j["algorithms"].contains(algo)) return std::nullopt;
  const auto& a = j["algorithms"][algo];
  if (!a.contains("mean_delta_dsnr_db") || !a["mean_delta_dsnr_db"].is_number()) {
    throw Error("summary has no numeric algorithms." + std::string(algo) + ".mean_delta_dsnr_db",
                "", path);
  }
  return a["mean_delta_dsnr_db"].get<double>();
}

// The closed loop's lines: the alert, the manoeuvre and the paired outcome.
std::string FormatDaaLines(const pipeline::DaaResult& d) {
  std::string s;
  char buf[400];
  auto opt = [](const std::optional<double>& v, const char* fmt) {
    char b[32] = "-";
    if (v) std::snprintf(b, sizeof(b), fmt, *v);
    return std::string(b);
  };
  const pipeline::AlertingFigures& f = d.figures;
  std::snprintf(buf, sizeof(buf),
                "  daa (%s tier): first declaration at %s m, confirmed track at %s m; %d confirmed "
                "track(s), %d false; bearing RMS %s mrad, rate RMS %s mrad/s\n",
                d.tier.c_str(), opt(f.first_declaration_range_m, "%.0f").c_str(),
                opt(f.confirm_range_m, "%.0f").c_str(), f.confirmed_tracks, f.false_tracks,
                opt(f.bearing_rms_mrad, "%.2f").c_str(),
                opt(f.bearing_rate_rms_mradps, "%.2f").c_str());
  s += buf;
  std::snprintf(buf, sizeof(buf), "  daa: %s alert at t = %s s, manoeuvre from t = %s s\n",
                d.trigger_level.c_str(), opt(d.t_trigger_s, "%.2f").c_str(),
                opt(d.t_manoeuvre_start_s, "%.2f").c_str());
  s += buf;
  auto outcome = [&](const char* name, const daa::EncounterOutcome& o) {
    std::string lowc;
    for (const daa::EventOutcome& e : o.loss_of_well_clear)
      lowc += std::string(", ") + e.name + (e.occurred() ? " lost" : " kept");
    std::snprintf(buf, sizeof(buf),
                  "  daa %-10s closest %.0f m (horizontal %.0f m, vertical %.0f m) at t = %.1f s: "
                  "%s%s\n",
                  name, o.min_3d_m, o.horizontal_at_min_3d_m, std::abs(o.vertical_at_min_3d_m),
                  o.t_min_3d_s, o.Nmac() ? "NMAC" : "no NMAC", lowc.c_str());
    s += buf;
  };
  outcome("equipped", d.outcome.equipped);
  outcome("unequipped", d.outcome.unequipped);
  return s;
}

// The per-run table printed on stdout.
std::string FormatRunTable(const scenarios::ScenarioConfig& config, const pipeline::RunResult& r) {
  std::string s;
  char buf[400];
  std::snprintf(buf, sizeof(buf), "daasim run %s: %d frames (%.1f s at %.0f Hz)\n",
                config.name.c_str(), r.frames, r.frames / config.sim.frame_rate_hz,
                config.sim.frame_rate_hz);
  s += buf;
  std::snprintf(buf, sizeof(buf), "  %-8s %10s %12s %10s %10s %10s %8s %9s\n", "algo", "detected",
                "range [m]", "TTI [s]", "dDSNR[dB]", "12.5 s", "tracked", "false al.");
  s += buf;
  auto row = [&](const char* name, const pipeline::AlgorithmResult& a) {
    if (!a.enabled) return;
    const eval::RunSummary& m = a.summary;
    if (m.consistent_detection) {
      std::snprintf(buf, sizeof(buf), "  %-8s %10s %12.0f %10.1f %10.2f %10s %7.0f%% %9d\n", name,
                    "yes", m.detection_range_m, m.detection_tti_s, m.detection_delta_dsnr_db,
                    m.meets_12_5s_rule ? "met" : "NOT met", 100 * m.tracking_fraction,
                    m.false_alarms);
    } else {
      std::snprintf(buf, sizeof(buf), "  %-8s %10s %12s %10s %10s %10s %7.0f%% %9d\n", name, "no",
                    "-", "-", "-", "-", 100 * m.tracking_fraction, m.false_alarms);
    }
    s += buf;
  };
  row("hmm", r.hmm);
  row("viterbi", r.viterbi);
  const pipeline::StabilizationSummary& st = r.stabilization;
  if (st.method != "none") {
    std::snprintf(buf, sizeof(buf),
                  "  stabilize %s: estimate error RMS %.2f px (p95 %.2f, max %.2f), no estimate on "
                  "%.0f%% of frames; motion left %.2f px RMS (raw %.2f)\n",
                  st.method.c_str(), st.estimate_error_px.rms, st.estimate_error_px.p95,
                  st.estimate_error_px.max, 100 * st.no_estimate_fraction,
                  st.residual_motion_px.rms, st.raw_motion_px.rms);
    s += buf;
  }
  if (r.daa.enabled) s += FormatDaaLines(r.daa);
  if (!r.out_dir.empty()) s += "  outputs: " + r.out_dir + "/\n";
  return s;
}

std::string FormatProfile(const pipeline::StageTimes& t) {
  const int n = std::max(t.frames, 1);
  char buf[800];
  std::snprintf(buf, sizeof(buf),
                "profile (%d frames, ms/frame): sim %.3f | render %.3f | stabilize %.3f | "
                "cmo %.3f || hmm %.3f | viterbi %.3f | eval %.3f | write %.3f\n"
                "  stage 1 (sim+render+stabilize+cmo) %.3f ms, stage 2 (detect+eval+write) "
                "%.3f ms; wall %.3f ms/frame = %.1f frames/s\n",
                t.frames, 1e3 * t.sim_s / n, 1e3 * t.render_s / n, 1e3 * t.stabilize_s / n,
                1e3 * t.cmo_s / n, 1e3 * t.hmm_s / n, 1e3 * t.viterbi_s / n, 1e3 * t.eval_s / n,
                1e3 * t.write_s / n, 1e3 * (t.sim_s + t.render_s + t.stabilize_s + t.cmo_s) / n,
                1e3 * (t.hmm_s + t.viterbi_s + t.eval_s + t.write_s) / n, 1e3 * t.wall_s / n,
                n / std::max(t.wall_s, 1e-9));
  return buf;
}

}  // namespace

int RunCommand(const std::vector<std::string>& args) {
  const std::string cmd = "daasim run";
  const ParsedArgs a = ParseArgs(cmd, args, RunFlags(), 0, 1);
  if (a.Has("--help")) {
    std::printf("%s", Usage(cmd, "[SCENARIO.yaml]", RunFlags()).c_str());
    std::printf("Without SCENARIO.yaml: the embedded default (%s).\n",
                scenarios::DefaultScenario().description.c_str());
    return 0;
  }
  scenarios::ScenarioConfig config = LoadOrDefault(a);
  if (a.Has("--print-defaults")) {
    std::printf("%s", scenarios::EmitScenario(config).c_str());
    return 0;
  }
  if (a.Has("--video")) config.output.video = true;
  if (a.Has("--frames-png")) config.output.frames_png = true;
  if (a.Has("--maps")) config.output.maps = true;
  if (a.Has("--no-plots")) config.output.plots = false;
  config.max_frames = a.GetInt("--max-frames", config.max_frames, 1, 100000000);
  if (a.Has("--seed")) config.seed = static_cast<uint64_t>(a.GetDouble("--seed", 0, 0, 9e15));
  pipeline::RunOptions options;
  options.out_dir = a.GetString("--out", "out/" + config.name);
  options.force = a.Has("--force");
  options.quiet = a.Has("--quiet");
  options.profile = a.Has("--profile");
  options.pipelined = !a.Has("--serial");
  options.detector_threads = a.GetInt("--threads", 1, 1, 64);
  if (auto path = a.Get("--calibration")) {
    const nlohmann::json j = pipeline::ReadJsonFile(*path);
    for (const char* algo : {"hmm", "viterbi"}) {
      if (!j.contains("thresholds") || !j["thresholds"].contains(algo) ||
          !j["thresholds"][algo].is_number()) {
        throw Error("calibration file has no numeric thresholds." + std::string(algo), "", *path);
      }
    }
    config.detector.hmm_threshold = j["thresholds"]["hmm"].get<double>();
    config.detector.viterbi_threshold = j["thresholds"]["viterbi"].get<double>();
  }
  if (auto path = a.Get("--baseline")) {
    const nlohmann::json j = pipeline::ReadJsonFile(*path);
    const std::string baseline_pt = SummaryTargetValue(j);
    const std::string run_pt = eval::TargetValueName(config.eval.target_value);
    if (baseline_pt != run_pt) {
      throw Error(
          "the baseline's ΔDSNR takes P_T as the target pixels' " + baseline_pt +
              ", this run's as their " + run_pt +
              "; rerun the baseline with this daasim or set eval.target_value: " + baseline_pt,
          "eval.target_value " + baseline_pt, *path);
    }
    // Recorded since issue 13; a summary without it used the posterior floor.
    const std::string baseline_min = j.contains("eval") && j["eval"].contains("hmm_min_value") &&
                                             j["eval"]["hmm_min_value"].is_string()
                                         ? j["eval"]["hmm_min_value"].get<std::string>()
                                         : "floor";
    const std::string run_min = eval::HmmMinValueName(config.eval.hmm_min_value);
    if (baseline_min != run_min) {
      throw Error(
          "the baseline's HMM ΔDSNR clips the posterior at the " + baseline_min +
              ", this run's at the " + run_min +
              "; rerun the baseline with this daasim or set eval.hmm_min_value: " + baseline_min,
          "eval.hmm_min_value " + baseline_min, *path);
    }
    options.baseline_delta_dsnr_hmm_db = BaselineDelta(j, "hmm", *path);
    options.baseline_delta_dsnr_viterbi_db = BaselineDelta(j, "viterbi", *path);
  }
  const pipeline::RunResult result = pipeline::RunScenario(config, options);
  std::printf("%s", FormatRunTable(config, result).c_str());
  if (options.profile) std::printf("%s", FormatProfile(result.times).c_str());
  return 0;
}

int SchemaCommand(const std::vector<std::string>& args) {
  const std::vector<FlagSpec> flags = {
      {"--markdown", "", "print the key reference table (docs/scenarios.md) instead"},
      {"--help", "", "show this help"}};
  const ParsedArgs a = ParseArgs("daasim schema", args, flags, 0, 0);
  if (a.Has("--help")) {
    std::printf("%s", Usage("daasim schema", "", flags).c_str());
    return 0;
  }
  if (a.Has("--markdown")) {
    std::printf("%s", scenarios::ScenarioDocMarkdown().c_str());
  } else {
    std::printf("%s", scenarios::EmitScenario(scenarios::DefaultScenario()).c_str());
  }
  return 0;
}

int RenderCommand(const std::vector<std::string>& args) {
  const std::string cmd = "daasim render";
  const std::vector<FlagSpec> flags = {
      {"--out", "FILE.png", "output image (default frame.png)"},
      {"--frame", "K", "which frame of the engagement (default 0)"},
      {"--help", "", "show this help"}};
  const ParsedArgs a = ParseArgs(cmd, args, flags, 0, 1);
  if (a.Has("--help")) {
    std::printf("%s", Usage(cmd, "[SCENARIO.yaml]", flags).c_str());
    return 0;
  }
  const scenarios::ScenarioConfig config = LoadOrDefault(a);
  const int frame = a.GetInt("--frame", 0, 0, config.NumFrames() - 1);
  const std::string out = a.GetString("--out", "frame.png");
  pipeline::FrameMaker maker(config);
  sim::FrameTruth truth;
  Image8 image;
  for (int k = 0; k <= frame; ++k) maker.Make(k, &truth, k == frame ? &image : nullptr, nullptr);
  std::vector<uint8_t> png;
  if (!media::EncodePng(detector::AsMat(image), &png)) throw Error("cannot encode PNG", "", out);
  WriteFileAtomically(out, std::string(png.begin(), png.end()));
  std::printf(
      "daasim render: frame %d (t = %.2f s, range %.0f m, intruder at u %.1f v %.1f px) -> %s\n",
      frame, truth.t_s, truth.range_m, truth.centre_px.u, truth.centre_px.v, out.c_str());
  return 0;
}

}  // namespace daasim::app
