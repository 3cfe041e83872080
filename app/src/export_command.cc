// daasim export: a scenario's camera frames (lossless PNG) and its ground truth in two
// documented formats (docs/formats.md) — our truth CSV and an Airborne-Object-Tracking-
// style groundtruth.json — so that other people's detectors can be tested on generated
// data and scored with `daasim score`.

#include <cmath>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "daasim/app/cli.h"
#include "daasim/app/commands.h"
#include "daasim/app/frame_maker.h"
#include "daasim/core/error.h"
#include "daasim/core/files.h"
#include "daasim/core/interrupt.h"
#include "daasim/core/output_dir.h"
#include "daasim/core/progress.h"
#include "daasim/core/version.h"
#include "daasim/detector/cv_interop.h"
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

bool FiniteBox(const sim::PixelBox& b) {
  return std::isfinite(b.u_min) && std::isfinite(b.v_min) && std::isfinite(b.u_max) &&
         std::isfinite(b.v_max);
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
  FrameMaker maker(config);
  const int frames = maker.frames();
  const sim::CameraIntrinsics& k = maker.intrinsics();
  const double fps = config.sim.frame_rate_hz;
  const std::string flight_id = config.name + "_seed" + std::to_string(config.seed);
  const std::string object_id = ObjectId(config);

  InstallInterruptHandler();
  StagedOutputDir out(a.GetString("--out", ""), a.Has("--force"));
  std::ofstream truth_file(out.Path("truth.csv"), std::ios::binary);
  sim::TruthCsvWriter truth_writer(truth_file);
  truth_writer.WriteHeader();

  nlohmann::ordered_json entities = nlohmann::ordered_json::array();
  ProgressBar progress("export " + config.name, frames, ProgressBar::ShouldShow(quiet));
  sim::FrameTruth t;
  Image8 image;
  int exported = 0, in_view = 0;
  for (int f = 0; f < frames && !Interrupted(); ++f) {
    const bool keep = f % every == 0;
    maker.Make(f, &t, keep ? &image : nullptr, nullptr);
    if (keep) {
      char name[48];
      std::snprintf(name, sizeof(name), "frame_%06d.png", f);
      const std::string path = out.Path(std::string("frames/") + name);
      // The same call as `daasim run --frames-png`: the same bytes.
      if (!cv::imwrite(path, detector::AsMat(image)))
        throw Error("cannot write PNG frame", "", path);
      truth_writer.WriteRow(t);

      nlohmann::ordered_json e;
      e["time"] = static_cast<int64_t>(std::llround(t.t_s * 1e9));
      e["blob"] = {{"frame", f}};
      if (t.in_view) {
        e["blob"]["range_distance_m"] = t.range_m;
        e["id"] = object_id;
        if (FiniteBox(t.bbox_px)) {
          e["bb"] = {t.bbox_px.u_min, t.bbox_px.v_min, t.bbox_px.u_max - t.bbox_px.u_min,
                     t.bbox_px.v_max - t.bbox_px.v_min};
        }
        e["labels"] = {{"is_above_horizon", t.above_horizon ? 1 : -1}};
      }
      e["flight_id"] = flight_id;
      e["img_name"] = name;
      nlohmann::ordered_json d;
      d["t_s"] = t.t_s;
      d["in_view"] = t.in_view;
      d["center"] = {t.centre_px.u, t.centre_px.v};
      if (!t.in_front) d["center"] = nullptr;
      d["range_m"] = t.range_m;
      d["tti_s"] = t.tti_s;
      d["area_px2"] = t.area_px2;
      e["daasim"] = d;
      entities.push_back(std::move(e));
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

  nlohmann::ordered_json flight_meta;
  flight_meta["flight_id"] = flight_id;
  flight_meta["data_path"] = "frames/";
  flight_meta["scenario"] = config.name;
  flight_meta["description"] = config.description;
  flight_meta["seed"] = config.seed;
  flight_meta["frames"] = exported;
  flight_meta["engagement_frames"] = frames;
  flight_meta["every"] = every;
  flight_meta["engagement_frame_rate_hz"] = fps;
  flight_meta["frame_rate_hz"] = fps / every;
  flight_meta["resolution"] = {{"width", k.width}, {"height", k.height}};
  flight_meta["camera"] = {{"fx_px", k.fx},
                           {"fy_px", k.fy},
                           {"cx_px", k.cx},
                           {"cy_px", k.cy},
                           {"k1", k.k1},
                           {"k2", k.k2},
                           {"fov_h_deg", config.sim.camera.fov_h_deg},
                           {"fov_v_deg", config.sim.camera.fov_v_deg}};
  flight_meta["object_id"] = object_id;
  flight_meta["intruder_airframe"] = config.intruder.airframe;
  flight_meta["time_unit"] = "ns since the engagement start (frame 0)";
  flight_meta["pixel_convention"] =
      "pixel (row r, col c) has its centre at (x, y) = (c, r); image corner at (-0.5, -0.5)";
  nlohmann::ordered_json gt;
  gt["metadata"] = {{"format", "daasim-aot-groundtruth"},
                    {"format_version", 1},
                    {"software", std::string("daasim ") + Version()},
                    {"documentation", "docs/formats.md"}};
  gt["samples"] = nlohmann::ordered_json::object();
  gt["samples"][flight_id] = {{"metadata", flight_meta}, {"entities", std::move(entities)}};
  WriteFileAtomically(out.Path("groundtruth.json"), gt.dump(1) + "\n");
  WriteFileAtomically(out.Path("scenario.yaml"), scenarios::EmitScenario(config));
  out.Commit();
  std::printf("daasim export %s: %d frames (every %d of %d, %d with the intruder in view) -> %s/\n",
              config.name.c_str(), exported, every, frames, in_view, out.final_dir().c_str());
  return 0;
}

}  // namespace daasim::app
