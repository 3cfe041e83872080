#pragma once
// The joints between modules that never see each other: sim's truth becomes render's
// View and eval's TruthSample here, and nowhere else.

#include <string>
#include <vector>

#include "daasim/eval/metrics.h"
#include "daasim/render/view.h"
#include "daasim/scenarios/scenario.h"
#include "daasim/sim/simulation.h"

namespace daasim::pipeline {

// render::Intrinsics of a sim camera (its lens distortion included: one model, core/lens.h).
render::Intrinsics ToRenderIntrinsics(const sim::CameraIntrinsics& k);

// The glTF files and sizes of the objects beside the main intruder.
struct ObjectModels {
  std::vector<std::string> traffic_paths;  // by sim.traffic
  std::vector<double> traffic_size_m;      // largest side (span or length)
  std::string bird_port, bird_starboard;   // halves of a 1 m span bird, flapped apart
  double bird_span_m = 0;
};
ObjectModels ObjectModelsOf(const scenarios::ScenarioConfig& config);

// Fills the per-frame parts of `view` (camera pose, intruder instance, motion-blur rate,
// frame index) from the truth; the scene parts stay as the scenario set them.
// `previous` is the truth of frame k-1 (for the camera's angular rate), or null.
// With `objects`, every further object of truth.objects becomes instances after the
// intruder's: one per aircraft, two per bird (one per wing, rotated by the dihedral).
void UpdateView(const sim::FrameTruth& truth, const sim::FrameTruth* previous, double frame_dt_s,
                const std::string& intruder_model_path, const sim::AirframeDims& intruder_dims,
                render::View* view, const ObjectModels* objects = nullptr);

// The scene of a scenario with everything but the per-frame parts filled in.
render::View SceneView(const scenarios::ScenarioConfig& config,
                       const sim::CameraIntrinsics& intrinsics);

eval::TruthSample ToTruthSample(const sim::FrameTruth& truth);
// The same into `out`, whose `others` keeps its capacity: a loop that reuses one sample
// allocates nothing per frame once it has seen its largest object count.
void ToTruthSample(const sim::FrameTruth& truth, eval::TruthSample* out);

// eval::TruthSample::horizon for one rendered frame (known, no homography): with it,
// eval::AboveHorizon says whether the ray through a pixel (lens distortion undone), turned
// into the world by the frame's camera pose (jitter included), points above the visible
// horizon seen from the camera's altitude — the test sim applies to each object's line of
// sight (ObjectTruth::above_horizon).
eval::HorizonGeometry HorizonGeometryOf(const sim::CameraIntrinsics& k,
                                        const sim::CameraPose& camera,
                                        const sim::HorizonConfig& horizon);

}  // namespace daasim::pipeline
