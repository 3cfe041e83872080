// daasim export: a scenario's camera frames (lossless PNG) and its ground truth in two
// documented formats (docs/formats.md) — our truth CSV and an Airborne-Object-Tracking-
// style groundtruth.json — so that other people's detectors can be tested on generated
// data and scored with `daasim score`.

#include <cstdio>
#include <fstream>

#include "daasim/app/cli.h"
#include "daasim/app/commands.h"
#include "daasim/core/error.h"
#include "daasim/core/files.h"
#include "daasim/core/interrupt.h"
#include "daasim/core/output_dir.h"
#include "daasim/core/progress.h"
#include "daasim/detector/cv_interop.h"
#include "daasim/media/codecs.h"
#include "daasim/pipeline/frame_maker.h"
#include "daasim/pipeline/groundtruth.h"
#include "daasim/render/model.h"
#include "daasim/scenarios/scenario.h"
#include "daasim/sim/truth.h"

namespace daasim::app {
namespace {

const std::vector<FlagSpec>& ExportFlags() {
  static const std::vector<FlagSpec> flags = {
      {"--out", "DIR", "output folder (required; written atomically)"},
      {"--force", "", "replace --out even if it holds files daasim did not write"},
      {"--max-frames", "N", "stop after N frames of the engagement"},
      {"--every", "K", "export every K-th frame only (frames 0, K, 2K, ...; default 1)"},
      {"--seed", "N", "override the scenario's seed"},
      {"--quiet", "", "no progress bar"},
      {"--help", "", "show this help"},
  };
  return flags;
}

// AOT names objects by class and number ("Airplane1", "Drone1").
std::string ObjectId(const scenarios::ScenarioConfig& config) {
  return config.intruder.airframe == "quadcopter" ? "Drone1" : "Airplane1";
}

}  // namespace

int ExportCommand(const std::vector<std::string>& args) {
  const std::string cmd = "daasim export";
  const ParsedArgs a = ParseArgs(cmd, args, ExportFlags(), 0, 1);
  if (a.Has("--help")) {
    std::printf("%s", Usage(cmd, "[SCENARIO.yaml]", ExportFlags()).c_str());
    std::printf("Without SCENARIO.yaml: the embedded default. Formats: docs/formats.md.\n");
    return 0;
  }
  if (!a.Has("--out")) throw Error("is required: the output folder", "", "--out");
  scenarios::ScenarioConfig config = a.positional().empty()
                                         ? scenarios::DefaultScenario()
                                         : scenarios::LoadScenarioFile(a.positional()[0]);
  config.max_frames = a.GetInt("--max-frames", config.max_frames, 1, 100000000);
  if (a.Has("--seed")) config.seed = static_cast<uint64_t>(a.GetDouble("--seed", 0, 0, 9e15));
  const int every = a.GetInt("--every", 1, 1, 1000000);
  const bool quiet = a.Has("--quiet");
  config.Validate();

  // Inputs that can fail are opened before the output folder exists.
  render::LoadModel(scenarios::IntruderModelPath(config));
  pipeline::FrameMaker maker(config);
  const int frames = maker.frames();
  const sim::CameraIntrinsics& k = maker.intrinsics();
  const double fps = config.sim.frame_rate_hz;
  pipeline::GroundTruth gt;
  gt.flight_id = config.name + "_seed" + std::to_string(config.seed);
  pipeline::GroundTruthMetadata& meta = gt.metadata;
  meta.scenario = config.name;
  meta.description = config.description;
  meta.seed = config.seed;
  meta.engagement_frames = frames;
  meta.every = every;
  meta.engagement_frame_rate_hz = fps;
  meta.frame_rate_hz = fps / every;
  meta.width = k.width;
  meta.height = k.height;
  meta.fx_px = k.fx;
  meta.fy_px = k.fy;
  meta.cx_px = k.cx;
  meta.cy_px = k.cy;
  meta.k1 = k.k1;
  meta.k2 = k.k2;
  meta.fov_h_deg = config.sim.camera.fov_h_deg;
  meta.fov_v_deg = config.sim.camera.fov_v_deg;
  meta.object_id = ObjectId(config);
  meta.intruder_airframe = config.intruder.airframe;

  InstallInterruptHandler();
  StagedOutputDir out(a.GetString("--out", ""), a.Has("--force"));
  std::ofstream truth_file(out.Path("truth.csv"), std::ios::binary);
  sim::TruthCsvWriter truth_writer(truth_file);
  truth_writer.WriteHeader();

  ProgressBar progress("export " + config.name, frames, ProgressBar::ShouldShow(quiet));
  sim::FrameTruth t;
  Image8 image;
  int exported = 0, in_view = 0;
  for (int f = 0; f < frames && !Interrupted(); ++f) {
    const bool keep = f % every == 0;
    maker.Make(f, &t, keep ? &image : nullptr, nullptr);
    if (keep) {
      pipeline::GroundTruthEntry entry = pipeline::EntryFromTruth(t);
      entry.frame = f;
      const std::string path = out.Path("frames/" + pipeline::FrameImageName(f));
      // The same call as `daasim run --frames-png`: the same bytes.
      if (!media::WriteImage(path, detector::AsMat(image)))
        throw Error("cannot write PNG frame", "", path);
      truth_writer.WriteRow(t);
      gt.entries.push_back(entry);
      ++exported;
      in_view += t.in_view;
    }
    progress.Update(f + 1);
  }
  maker.ReleaseRenderer();
  progress.Finish();
  if (Interrupted()) throw Error("interrupted; no output written", "", out.final_dir());
  truth_file.close();
  if (!truth_file) throw Error("write failed (disk full?)", "", out.Path("truth.csv"));

  WriteFileAtomically(out.Path("groundtruth.json"), pipeline::GroundTruthJson(gt));
  WriteFileAtomically(out.Path("scenario.yaml"), scenarios::EmitScenario(config));
  out.Commit();
  std::printf("daasim export %s: %d frames (every %d of %d, %d with the intruder in view) -> %s/\n",
              config.name.c_str(), exported, every, frames, in_view, out.final_dir().c_str());
  return 0;
}

}  // namespace daasim::app
